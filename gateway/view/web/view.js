// Flotilla's fleet view: draws the gateway's header and states (gateway/view/view_state.hpp), live
// over the WebSocket /ws, or from a finished run's view.jsonl with a time slider (?run).
// Read-only: it sends nothing. window.flotilla exposes what it draws, for tests and the console.
"use strict";

const COLOURS = ["#1565c0", "#c62828", "#2e7d32", "#6a1b9a", "#ef6c00", "#00838f", "#ad1457", "#4e342e"];
const REASONS = [[1, "no mission"], [2, "own sensor stale"], [4, "neighbour lost"], [8, "controller fault"], [16, "recovering"]];
const SVG = "http://www.w3.org/2000/svg";
const view = { header: null, states: [], index: -1, live: true, bounds: null, socket: null };

const $ = (id) => document.getElementById(id);
const colour = (id) => COLOURS[(id - 1) % COLOURS.length];
const fmt = (v, d = 2) => (v === null || v === undefined ? "-" : Number(v).toFixed(d));
const reasonText = (bits) => REASONS.filter(([b]) => bits & b).map(([, t]) => t).join(", ") || "-";
const modeClass = (mode) => "mode-" + (mode || "unknown");

function el(tag, attrs, text) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

// ---- the map: x north (up), y east (right), metres; one scale for both axes
function growBounds(state) {
  for (const v of state.vessels) {
    for (const [n, e] of [[v.x, v.y], [v.x_d, v.y_d]]) {
      if (n === null || e === null) continue;
      const b = view.bounds || (view.bounds = { n0: n, n1: n, e0: e, e1: e });
      b.n0 = Math.min(b.n0, n); b.n1 = Math.max(b.n1, n); b.e0 = Math.min(b.e0, e); b.e1 = Math.max(b.e1, e);
    }
  }
}

function mapTransform() {
  const b = view.bounds || { n0: -10, n1: 10, e0: -10, e1: 10 };
  const span = Math.max(b.n1 - b.n0, b.e1 - b.e0, 4) + 6;
  const scale = 600 / span;
  const cn = (b.n0 + b.n1) / 2, ce = (b.e0 + b.e1) / 2;
  return { scale, toSvg: (n, e) => [320 + (e - ce) * scale, 320 - (n - cn) * scale], cn, ce, span };
}

function geodetic(n, e) {
  const o = view.header && view.header.origin;
  if (!o) return null;
  const a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f), phi = o.latitude_deg * Math.PI / 180;
  const w = Math.sqrt(1 - e2 * Math.sin(phi) ** 2);
  return [o.latitude_deg + (n / (a * (1 - e2) / w ** 3)) * 180 / Math.PI,
          o.longitude_deg + (e / ((a / w) * Math.cos(phi))) * 180 / Math.PI];
}

function drawGrid(svg, t) {
  const g = el("g", { class: "grid" });
  const step = t.span > 60 ? 10 : t.span > 25 ? 5 : 2;
  const half = t.span / 2 + step;
  // Metres from the origin; with a geodetic origin also latitude (north lines) and longitude (east lines).
  for (let k = Math.ceil((t.cn - half) / step) * step; k <= t.cn + half; k += step) {
    const [, y] = t.toSvg(k, t.ce), geo = geodetic(k, 0);
    g.append(el("line", { x1: 0, x2: 640, y1: y, y2: y }),
             el("text", { x: 2, y: y - 2 }, `${k} m N` + (geo ? `  ${geo[0].toFixed(5)}\u00b0` : "")));
  }
  for (let k = Math.ceil((t.ce - half) / step) * step, n = 0; k <= t.ce + half; k += step, ++n) {
    const [x] = t.toSvg(t.cn, k), geo = geodetic(0, k);
    g.append(el("line", { x1: x, x2: x, y1: 0, y2: 640 }), el("text", { x: x + 2, y: 636 }, `${k} m E`));
    if (geo && n % 2 === 0) g.append(el("text", { x: x + 2, y: 624 }, `${geo[1].toFixed(5)}\u00b0`));
  }
  svg.append(g);
}

function convexOrder(points) {
  const c = points.reduce((s, p) => [s[0] + p[0] / points.length, s[1] + p[1] / points.length], [0, 0]);
  return points.slice().sort((p, q) => Math.atan2(p[1] - c[1], p[0] - c[0]) - Math.atan2(q[1] - c[1], q[0] - c[0]));
}

function drawMap(state) {
  const svg = $("map");
  svg.replaceChildren();
  const t = mapTransform();
  drawGrid(svg, t);
  const ok = state.vessels.filter((v) => v.x !== null && v.y !== null);
  const desired = convexOrder(ok.map((v) => t.toSvg(v.x_d, v.y_d)));
  if (desired.length > 2) svg.append(el("polygon", { class: "formation", points: desired.map((p) => p.join(",")).join(" ") }));
  const byId = new Map(ok.map((v) => [v.id, v]));
  const heard = new Set();
  for (const v of ok) {
    for (const n of v.neighbours || []) {
      const w = byId.get(n);
      const key = Math.min(v.id, n) + "-" + Math.max(v.id, n);
      if (!w || heard.has(key)) continue;
      heard.add(key);
      const [x1, y1] = t.toSvg(v.x, v.y), [x2, y2] = t.toSvg(w.x, w.y);
      svg.append(el("line", { class: "link", x1, y1, x2, y2, "data-link": key }));
    }
    if (v.obstacles > 0) {  // the neighbours it no longer hears, held as obstacles
      for (const w of ok) {
        if (w.id === v.id || (v.neighbours || []).includes(w.id)) continue;
        const [cx, cy] = t.toSvg(w.x, w.y);
        svg.append(el("circle", { class: "obstacle", cx, cy, r: 14, "data-obstacle-of": v.id, "data-vessel": w.id }));
      }
    }
  }
  for (const v of ok) {
    const trail = view.states.slice(Math.max(0, view.index - 600), view.index + 1)
      .map((s) => s.vessels.find((w) => w.id === v.id)).filter((w) => w && w.x !== null)
      .map((w) => t.toSvg(w.x, w.y).join(",")).join(" ");
    svg.append(el("polyline", { class: "trail", stroke: colour(v.id), points: trail }));
    const [dx, dy] = t.toSvg(v.x_d, v.y_d);
    svg.append(el("circle", { class: "desired", cx: dx, cy: dy, r: 5, stroke: colour(v.id), "data-desired": v.id }));
    const [x, y] = t.toSvg(v.x, v.y);
    const size = Math.max(6, Math.min(14, 0.6 * t.scale));
    const g = el("g", { class: "vessel", "data-vessel": v.id, "data-x": v.x, "data-y": v.y,
                        transform: `translate(${x},${y}) rotate(${(v.psi * 180) / Math.PI})` });
    g.append(el("polygon", { points: `0,${-size} ${size * 0.55},${size * 0.7} ${-size * 0.55},${size * 0.7}`,
                             fill: colour(v.id), class: modeClass(v.mode) + "-outline", stroke: "#000", "stroke-width": 0.5 }));
    g.append(el("circle", { class: "anchor", r: 1, cx: 0, cy: 0, fill: "#000" }));  // the position itself
    svg.append(g, el("text", { class: "vessel-label", x: x + size, y: y - size }, String(v.id)));
  }
}

// ---- the side panel
function drawModes(state) {
  const rows = state.vessels.map((v) => {
    const name = (view.header.vessels[v.id - 1] || {}).name || "";
    return `<tr data-vessel="${v.id}"><td><span style="color:${colour(v.id)}">&#9650;</span> ${v.id} ${name}</td>` +
      `<td class="mode ${modeClass(v.mode)}" data-mode="${v.mode}">${v.mode || "not heard"}</td>` +
      `<td>${reasonText(v.reasons || 0)}</td><td>${v.heard ?? "-"}</td><td>${fmt(v.error_m, 3)} m</td></tr>`;
  });
  $("modes").tBodies[0].innerHTML = rows.join("");
}

function timeAxis() {
  const d = view.header.duration_s;
  return (t) => (480 * Math.max(0, Math.min(t, d))) / d;
}

function drawTimeline(upto) {
  const svg = $("timeline"), x = timeAxis(), n = view.header.vessels.length, h = 88 / n;
  svg.replaceChildren();
  for (let i = 0; i < n; ++i) {
    let start = null, mode = null;
    const flush = (end) => {
      if (mode !== null && start !== null && end > start)
        svg.append(el("rect", { class: modeClass(mode), x: x(start), width: Math.max(0.5, x(end) - x(start)), y: 1 + i * h, height: h - 1,
                                "data-vessel": i + 1, "data-mode": mode }));
    };
    for (const s of view.states.slice(0, upto + 1)) {
      const v = s.vessels[i];
      if (!v || s.t_s === null) continue;
      if (v.mode !== mode) { flush(s.t_s); mode = v.mode; start = s.t_s; }
    }
    const last = view.states[upto];
    if (last && last.t_s !== null) flush(last.t_s);
  }
}

function drawFaults(t) {
  const svg = $("faults"), x = timeAxis();
  svg.replaceChildren();
  const faults = view.header.faults;
  const h = faults.length ? 48 / faults.length : 48;
  faults.forEach((f, k) => {
    const active = t !== null && t >= f.start_s && t < f.end_s;
    svg.append(el("rect", { class: "fault" + (active ? " active" : ""), x: x(f.start_s), width: Math.max(1, x(f.end_s) - x(f.start_s)),
                            y: 1 + k * h, height: h - 1, "data-fault": f.kind }),
               el("text", { class: "fault-label", x: x(f.start_s) + 2, y: k * h + Math.min(h, 12) }, `${f.kind} ${f.target}`));
  });
  if (t !== null) svg.append(el("line", { class: "now", x1: x(t), x2: x(t), y1: 0, y2: 50 }));
}

function drawPlot(id, series, dashed) {
  const svg = $(id), x = timeAxis();
  svg.replaceChildren();
  const values = series.flatMap((s) => s.points.map((p) => p[1])).filter((v) => v !== null && isFinite(v));
  const hi = values.length ? Math.max(...values) : 1, lo = values.length ? Math.min(0, ...values) : 0;
  const y = (v) => 115 - (110 * (v - lo)) / (hi - lo || 1);
  svg.append(el("text", { class: "axis", x: 2, y: 10 }, fmt(hi, hi < 10 ? 3 : 1)));
  for (const s of series) {
    const pts = s.points.filter((p) => p[1] !== null && isFinite(p[1])).map((p) => `${x(p[0]).toFixed(1)},${y(p[1]).toFixed(1)}`);
    svg.append(el("polyline", { fill: "none", stroke: s.colour, "stroke-width": 1, "stroke-dasharray": s.dashed ? "2 2" : "none",
                                points: pts.join(" "), "data-series": s.name, "data-points": pts.length }));
  }
}

function drawPlots(upto) {
  const states = view.states.slice(0, upto + 1).filter((s) => s.t_s !== null);
  const per = (f) => view.header.vessels.map((vh) => ({ name: `vessel ${vh.id}`, colour: colour(vh.id),
    points: states.map((s) => { const v = s.vessels[vh.id - 1]; return [s.t_s, v ? f(v) : null]; }) }));
  drawPlot("plot-error", per((v) => v.error_m));
  drawPlot("plot-distance", [{ name: "min distance", colour: "#1d2733", points: states.map((s) => [s.t_s, s.min_distance_m]) }]);
  drawPlot("plot-thrust", per((v) => (v.tau ? Math.hypot(v.tau[0], v.tau[1]) : null)));
  drawPlot("plot-theta", per((v) => v.theta_hat_norm ?? null));
  drawPlot("plot-timing", [...per((v) => v.wakeup_us ?? null),
                           ...per((v) => v.compute_max_us ?? null).map((s) => ({ ...s, name: s.name + " compute", dashed: true }))]);
}

function render(index) {
  const state = view.states[index];
  if (!view.header || !state) return;
  view.index = index;
  $("phase").textContent = state.phase;
  $("phase").className = "phase " + state.phase;
  $("time").textContent = state.t_s === null ? "t -" : `t ${fmt(state.t_s, 1)} / ${fmt(view.header.duration_s, 0)} s`;
  $("summary").textContent = `min dist ${fmt(state.min_distance_m)} m | max pos err ${fmt(state.max_pos_error_m, 3)} m | rejected ${state.rejected_total}`;
  drawMap(state);
  drawModes(state);
  drawTimeline(index);
  drawFaults(state.t_s);
  drawPlots(index);
  if (!view.live) $("slider-time").textContent = `t ${fmt(state.t_s, 1)} s`;
}

// ---- data in
function onHeader(h) {
  view.header = h;
  $("scenario").textContent = `${h.scenario} (${h.vessels.length} vessels)`;
  $("case").textContent = h.case ? `case ${h.case}` : "";
  $("clock").textContent = `${h.clock} clock`;
}

function addState(s) {
  view.states.push(s);
  growBounds(s);
}

function connectLive() {
  const socket = new WebSocket(`ws://${location.host}/ws`);
  view.socket = socket;
  socket.onopen = () => { $("connection").textContent = "live"; $("connection").className = "connection"; };
  socket.onclose = () => { $("connection").textContent = "disconnected (the run ended?)"; $("connection").className = "connection lost"; };
  socket.onmessage = (event) => {
    const m = JSON.parse(event.data);
    if (m.type === "header") onHeader(m);
    else if (m.type === "history") { m.states.forEach(addState); render(view.states.length - 1); }
    else if (m.type === "state") { addState(m); render(view.states.length - 1); }
  };
}

async function openFinishedRun() {
  view.live = false;
  const text = await (await fetch("view.jsonl", { cache: "no-store" })).text();
  for (const line of text.split("\n")) {
    if (!line.trim()) continue;
    const m = JSON.parse(line);
    if (m.type === "header") onHeader(m); else if (m.type === "state") addState(m);
  }
  $("connection").textContent = "finished run";
  const slider = $("slider");
  $("replay").hidden = false;
  slider.max = String(Math.max(0, view.states.length - 1));
  slider.value = slider.max;
  slider.oninput = () => render(Number(slider.value));
  render(view.states.length - 1);
}

$("map").addEventListener("mousemove", (event) => {
  const svg = $("map"), t = mapTransform(), box = svg.getBoundingClientRect();
  const k = Math.min(box.width, box.height) / 640;
  const sx = (event.clientX - box.left - (box.width - 640 * k) / 2) / k, sy = (event.clientY - box.top - (box.height - 640 * k) / 2) / k;
  const n = t.cn - (sy - 320) / t.scale, e = t.ce + (sx - 320) / t.scale;
  const g = geodetic(n, e);
  $("cursor").textContent = `${fmt(n, 1)} m N, ${fmt(e, 1)} m E` + (g ? ` | ${g[0].toFixed(6)}, ${g[1].toFixed(6)}` : "");
});

window.flotilla = {
  view,
  state: () => view.states[view.index] || null,
  // Where the map draws a point of the local frame, in the page's CSS pixels.
  toPage(north, east) {
    const svg = $("map"), box = svg.getBoundingClientRect(), k = Math.min(box.width, box.height) / 640;
    const [sx, sy] = mapTransform().toSvg(north, east);
    return [box.left + (box.width - 640 * k) / 2 + sx * k, box.top + (box.height - 640 * k) / 2 + sy * k];
  },
  geodetic,
};

if (new URLSearchParams(location.search).has("run")) openFinishedRun(); else connectLive();
