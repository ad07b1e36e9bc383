#!/usr/bin/python3
"""The web view in a real browser: Debian's chromium, chromium-driver and python3-selenium
(installed by the test), headless, on the page the gateway serves during a real fleet run
(`tools/flotilla run --view`), then on the finished run (`tools/flotilla view RUN_DIR`).

The run: the paper's fleet in real time for 16 s, vessel 2 partitioned from the other vessels
from 6 s to 9 s. Asserted, on what the page draws:
- four vessels, each drawn (its anchor's centre, in CSS pixels) within 2 px of where the page's
  own map puts its state's position, and that position within 0.05 m of the truth (trajectory.csv,
  interpolated between its 0.5 s rows), at three moments;
- the modes shown: every vessel nominal before the partition, some degraded while it lasts with
  the partition's bar active on the fault timeline, all nominal again after it;
- the plots growing (points of vessel 1's error plot) between two looks;
- no error in the browser's console; screenshots in the run folder (view_live_*.png).
Then the finished run with the slider at the partition: its mode shown degraded again, and a
screenshot (view_finished_slider.png). FLOTILLA_VIEW_SHOTS=DIR copies the screenshots there.
DDS domain 179; view ports 8193, 8194.
"""
import csv
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import FLOTILLA, PAPER  # noqa: E402

WORK = tempfile.mkdtemp(prefix="flotilla-view-test-")
LIVE_PORT, FINISHED_PORT = 8193, 8194
PARTITION = (6.0, 9.0)
DURATION_S = 16
PACKAGES = ["chromium", "chromium-driver", "python3-selenium"]


def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    options = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1500,1000"):
        options.add_argument(a)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def wait_for_http(url, deadline_s):
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        try:
            with urllib.request.urlopen(url, timeout=1) as r:
                if r.status == 200:
                    return True
        except OSError:
            time.sleep(0.2)
    return False


def drawn(driver):
    """The page's state and, per vessel, its drawn centre and where the map puts its position."""
    return driver.execute_script("""
        const s = window.flotilla.state();
        if (!s || s.t_s === null) return null;
        const out = {t_s: s.t_s, vessels: []};
        for (const v of s.vessels) {
          const r = document.querySelector(`#map g.vessel[data-vessel="${v.id}"] circle.anchor`).getBoundingClientRect();
          const [px, py] = window.flotilla.toPage(v.x, v.y);
          out.vessels.push({id: v.id, x: v.x, y: v.y, mode: v.mode, cx: r.left + r.width / 2, cy: r.top + r.height / 2,
                            px, py});
        }
        return out;""")


def shown_modes(driver):
    return driver.execute_script(
        "return [...document.querySelectorAll('#modes td.mode')].map(td => td.dataset.mode);")


def wait_until(driver, predicate, deadline_s):
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        value = predicate(driver)
        if value:
            return value
        time.sleep(0.1)
    return None


class WebView(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        why = support.install_debian_packages(PACKAGES, "the web view's browser test")
        if why:
            raise RuntimeError(why)
        scenario = os.path.join(WORK, "partition.yaml")
        with open(PAPER) as src, open(scenario, "w") as dst:
            dst.write(src.read() + f"faults:\n  - {{kind: partition, start_s: {PARTITION[0]}, end_s: {PARTITION[1]}, "
                                   "isolate: vessel_2}\n")
        cls.out = os.path.join(WORK, "run")
        cls.fleet = subprocess.Popen([FLOTILLA, "run", scenario, "--out", cls.out, "--duration", str(DURATION_S),
                                      "--no-plots", "--view", "--domain", "179", "--set", f"shore.view_port={LIVE_PORT}"],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        cls.looks, cls.modes, cls.points, cls.active_fault = [], {}, [], False
        cls.driver = browser()
        try:
            cls.watch_live()
        finally:
            cls.console = cls.driver.get_log("browser")
            cls.output, _ = cls.fleet.communicate(timeout=300)

    @classmethod
    def watch_live(cls):
        d = cls.driver
        if not wait_for_http(f"http://127.0.0.1:{LIVE_PORT}/", 60):
            return
        d.get(f"http://127.0.0.1:{LIVE_PORT}/")
        points = "return Number(document.querySelector('#plot-error polyline[data-series=\"vessel 1\"]').dataset.points)"
        for label, t_from, t_to in (("before", 3.0, PARTITION[0] - 0.5), ("partition", PARTITION[0] + 1.0, PARTITION[1]),
                                    ("after", PARTITION[1] + 2.0, DURATION_S)):
            look = wait_until(d, lambda d: (lambda s: s if s and t_from <= s["t_s"] < t_to else None)(drawn(d)), 40)
            if look is None:
                continue
            if label == "partition":  # the other vessels lose vessel 2 within the link timeout
                wait_until(d, lambda d: "degraded" in shown_modes(d), 2.0)
                cls.active_fault = d.execute_script("return document.querySelectorAll('#faults rect.fault.active').length") > 0
            cls.looks.append((label, look))
            cls.modes[label] = shown_modes(d)
            cls.points.append(d.execute_script(points))
            d.save_screenshot(os.path.join(cls.out, f"view_live_{label}.png"))

    @classmethod
    def tearDownClass(cls):
        cls.driver.quit()
        target = os.environ.get("FLOTILLA_VIEW_SHOTS")
        if target:
            os.makedirs(target, exist_ok=True)
            for name in os.listdir(cls.out):
                if name.startswith("view_") and name.endswith(".png"):
                    shutil.copy(os.path.join(cls.out, name), target)

    def test_a_the_run_completes(self):
        self.assertEqual(self.fleet.returncode, 0, self.output[-4000:])
        self.assertIn(f"view: http://127.0.0.1:{LIVE_PORT}/", self.output)

    def test_b_four_vessels_drawn_where_the_truth_is(self):
        self.assertEqual([label for label, _ in self.looks], ["before", "partition", "after"])
        with open(os.path.join(self.out, "trajectory.csv")) as f:
            rows = list(csv.DictReader(f))
        for label, look in self.looks:
            self.assertEqual(sorted(v["id"] for v in look["vessels"]), [1, 2, 3, 4])
            for v in look["vessels"]:
                with self.subTest(look=label, vessel=v["id"]):
                    self.assertLessEqual(abs(v["cx"] - v["px"]), 2.0)
                    self.assertLessEqual(abs(v["cy"] - v["py"]), 2.0)
                    mine = [r for r in rows if int(r["vessel"]) == v["id"]]
                    k = max(i for i, r in enumerate(mine) if float(r["t_s"]) <= look["t_s"])
                    a, b = mine[k], mine[min(k + 1, len(mine) - 1)]
                    w = 0.0 if a is b else (look["t_s"] - float(a["t_s"])) / (float(b["t_s"]) - float(a["t_s"]))
                    x = float(a["x_m"]) + w * (float(b["x_m"]) - float(a["x_m"]))
                    y = float(a["y_m"]) + w * (float(b["y_m"]) - float(a["y_m"]))
                    self.assertLessEqual(abs(v["x"] - x), 0.05)
                    self.assertLessEqual(abs(v["y"] - y), 0.05)

    def test_c_the_modes_shown_follow_the_partition(self):
        self.assertEqual(self.modes.get("before"), ["nominal"] * 4)
        self.assertIn("degraded", self.modes.get("partition", []))
        self.assertTrue(self.active_fault, "no active fault bar during the partition")
        self.assertEqual(self.modes.get("after"), ["nominal"] * 4)

    def test_d_the_plots_grow(self):
        self.assertEqual(len(self.points), 3)
        self.assertLess(self.points[0], self.points[1])
        self.assertLess(self.points[1], self.points[2])

    def test_e_no_console_errors(self):
        self.assertEqual([e for e in self.console if e.get("level") == "SEVERE"], [])

    def test_f_the_finished_run_with_its_slider(self):
        server = subprocess.Popen([FLOTILLA, "view", self.out, "--port", str(FINISHED_PORT)],
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            self.assertTrue(wait_for_http(f"http://127.0.0.1:{FINISHED_PORT}/", 20))
            d = self.driver
            d.get(f"http://127.0.0.1:{FINISHED_PORT}/?run")
            self.assertTrue(wait_until(d, lambda d: d.execute_script("return window.flotilla.view.states.length") > 20, 20))
            t_mid = (PARTITION[0] + PARTITION[1]) / 2 + 0.5
            t = d.execute_script("""
                const states = window.flotilla.view.states, slider = document.getElementById('slider');
                const k = states.findIndex(s => s.t_s !== null && s.t_s >= arguments[0]);
                slider.value = String(k);
                slider.dispatchEvent(new Event('input'));
                return window.flotilla.state().t_s;""", t_mid)
            self.assertGreaterEqual(t, t_mid)
            self.assertLess(t, t_mid + 0.5)
            self.assertIn("degraded", shown_modes(d))
            self.assertEqual(len(d.find_elements("css selector", "#map g.vessel")), 4)
            d.save_screenshot(os.path.join(self.out, "view_finished_slider.png"))
            self.assertEqual([e for e in d.get_log("browser") if e.get("level") == "SEVERE"], [])
        finally:
            server.terminate()
            server.wait(timeout=10)


if __name__ == "__main__":
    support.main(WORK)
