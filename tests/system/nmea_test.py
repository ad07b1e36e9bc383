#!/usr/bin/python3
"""NMEA 0183 and AIS for chart plotters (`tools/flotilla run --nmea`, gateway/README.md), decoded by
an independent decoder: Debian's gpsd (installed by the test with gpsd-clients) reading the UDP
stream, its JSON taken with `gpspipe -w`; and a TCP client of the gateway's TCP server.

A 20 s run of the paper's fleet (DDS Security on, real time). Asserted, against trajectory.csv
(the plant's truth; every report falls on a sampled tick) converted to latitude and longitude here
(the radii of curvature of WGS84 at the origin: off by under 1e-4 m within 100 m of it, far below
the formats' resolution), each within its format's resolution:
- every vessel's AIS message 1, in order every 2 s of mission time: MMSI, latitude and longitude
  (1/10000 minute), speed (0.1 kn), course (0.1 deg), heading (1 deg), UTC second;
- every vessel's AIS message 5: MMSI and name as the scenario gives them;
- the own ship's fixes (gpsd's TPV from GGA and RMC) once a second: time, latitude and longitude
  (1/100000 minute), speed (0.001 kn, and gpsd's JSON's 0.001 m/s), track (0.01 deg);
- gpsd's counts equal the gateway's logged counts; on TCP every sentence's checksum is right and
  each HEHDT is the own ship's heading (0.01 deg).
The largest differences are printed (metres, knots, degrees). DDS domain 197.
"""
import csv
import json
import math
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest
from datetime import datetime, timezone

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import FLOTILLA, PAPER, describe  # noqa: E402

WORK = tempfile.mkdtemp(prefix="flotilla-nmea-test-")
UDP_PORT, TCP_PORT, GPSD_PORT = 10131, 10132, 29478
DURATION_S = 20
ORIGIN = (63.4400, 10.4000)  # configs/paper.yaml shore.geodetic_origin
IDENTITIES = {257999001: "CS2 ALPHA", 257999002: "CS2 BRAVO", 257999003: "CS2 CHARLIE", 257999004: "CS2 DELTA"}
KNOTS_PER_MPS = 3600.0 / 1852.0


def geodetic(north_m, east_m):
    """Latitude and longitude (deg) of a point of the local frame (x north, y east) on WGS84."""
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    phi = math.radians(ORIGIN[0])
    w = math.sqrt(1 - e2 * math.sin(phi) ** 2)
    meridian = a * (1 - e2) / w ** 3
    normal = a / w
    return ORIGIN[0] + math.degrees(north_m / meridian), ORIGIN[1] + math.degrees(east_m / (normal * math.cos(phi)))


def over_ground(row):
    """(speed m/s, course deg) from the body velocity and heading of a trajectory.csv row."""
    psi, u, v = float(row["psi_rad"]), float(row["u_mps"]), float(row["v_mps"])
    north, east = u * math.cos(psi) - v * math.sin(psi), u * math.sin(psi) + v * math.cos(psi)
    return math.hypot(north, east), math.degrees(math.atan2(east, north)) % 360.0


def angle_diff(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def checksum_ok(line):
    m = re.fullmatch(r"[$!]([^*]*)\*([0-9A-F]{2})", line)
    if not m:
        return False
    x = 0
    for c in m.group(1):
        x ^= ord(c)
    return x == int(m.group(2), 16)


def read_tcp(lines, stop):
    """Connects to the gateway's TCP server (retrying until it exists) and keeps every line."""
    while not stop.is_set():
        try:
            conn = socket.create_connection(("127.0.0.1", TCP_PORT), timeout=0.5)
        except OSError:
            time.sleep(0.05)
            continue
        conn.settimeout(0.5)
        buffer = b""
        while not stop.is_set():
            try:
                chunk = conn.recv(65536)
            except socket.timeout:
                continue
            if not chunk:
                break
            buffer += chunk
        conn.close()
        lines.extend(buffer.decode(errors="replace").split("\r\n"))
        return


class ChartPlotterFeed(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        why = support.install_debian_packages(["gpsd", "gpsd-clients"], "the NMEA tests")
        if why:
            raise RuntimeError(why)
        cls.out = os.path.join(WORK, "paper")
        control = os.path.join(WORK, "gpsd.sock")
        gpsd = subprocess.Popen(["gpsd", "-N", "-n", "-b", "-F", control, "-S", str(GPSD_PORT),
                                 f"udp://127.0.0.1:{UDP_PORT}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.0)
        cls.gpsd_json = os.path.join(WORK, "gpspipe.json")
        with open(cls.gpsd_json, "w") as sink:
            pipe = subprocess.Popen(["gpspipe", "-w", f"127.0.0.1:{GPSD_PORT}"], stdout=sink, stderr=subprocess.DEVNULL)
            cls.tcp_lines, stop = [], threading.Event()
            reader = threading.Thread(target=read_tcp, args=(cls.tcp_lines, stop))
            reader.start()
            try:
                cls.fleet = subprocess.run(
                    [FLOTILLA, "run", PAPER, "--out", cls.out, "--duration", str(DURATION_S), "--nmea", "--no-plots",
                     "--domain", "197", "--set", f"shore.nmea.udp_port={UDP_PORT}",
                     "--set", f"shore.nmea.tcp_port={TCP_PORT}"], capture_output=True, text=True, timeout=600)
                time.sleep(1.0)  # gpsd's last reports
            finally:
                stop.set()
                reader.join()
                for p in (pipe, gpsd):
                    p.terminate()
                    p.wait(timeout=10)
        with open(cls.gpsd_json) as f:
            cls.reports = [json.loads(line) for line in f if line.startswith("{")]
        with open(os.path.join(cls.out, "trajectory.csv")) as f:
            cls.rows = {(round(float(r["t_s"]), 3), int(r["vessel"])): r for r in csv.DictReader(f)}
        with open(os.path.join(cls.out, "logs", "gateway.log")) as f:
            log = f.read()
        cls.utc0 = float(re.search(r"mission time 0 is unix time (\d+)", log).group(1))
        cls.sent = {k: int(n) for n, k in re.findall(r"(\d+) (GGA|RMC|HDT|VTG|AIS message 1|AIS message 5)", log)}
        cls.largest = {}

    def setUp(self):
        self.assertEqual(self.fleet.returncode, 0, describe(self.fleet))

    def note(self, what, value):
        self.largest[what] = max(self.largest.get(what, 0.0), value)

    def test_a_every_position_report_is_the_truth(self):
        vessel_of = {mmsi: k + 1 for k, mmsi in enumerate(sorted(IDENTITIES))}
        by_mmsi = {}
        for r in self.reports:
            if r.get("class") == "AIS" and r["type"] == 1:
                by_mmsi.setdefault(r["mmsi"], []).append(r)
        self.assertEqual(sorted(by_mmsi), sorted(IDENTITIES))
        for mmsi, reports in by_mmsi.items():
            self.assertEqual(len(reports), DURATION_S // 2 + 1, mmsi)
            for k, r in enumerate(reports):
                t = 2.0 * k
                row = self.rows[(t, vessel_of[mmsi])]
                lat, lon = geodetic(float(row["x_m"]), float(row["y_m"]))
                speed, course = over_ground(row)
                with self.subTest(mmsi=mmsi, t=t):
                    self.assertLessEqual(abs(r["lat"] / 600000.0 - lat) * 600000.0, 0.5 + 1e-6)
                    self.assertLessEqual(abs(r["lon"] / 600000.0 - lon) * 600000.0, 0.5 + 1e-6)
                    self.assertLessEqual(abs(r["speed"] / 10.0 - speed * KNOTS_PER_MPS), 0.05 + 1e-9)
                    self.assertLessEqual(angle_diff(r["course"] / 10.0, course), 0.05 + 1e-9)
                    self.assertLessEqual(angle_diff(r["heading"], math.degrees(float(row["psi_rad"])) % 360.0), 0.5)
                    self.assertEqual(r["second"], int(self.utc0 + t) % 60)
                self.note("AIS position, m", math.hypot((r["lat"] / 600000.0 - lat) * 111_300.0,
                                                        (r["lon"] / 600000.0 - lon) * 111_300.0 * math.cos(math.radians(lat))))
                self.note("AIS speed, kn", abs(r["speed"] / 10.0 - speed * KNOTS_PER_MPS))
                self.note("AIS course, deg", angle_diff(r["course"] / 10.0, course))

    def test_b_static_data_names_every_vessel(self):
        statics = [r for r in self.reports if r.get("class") == "AIS" and r["type"] == 5]
        self.assertEqual({r["mmsi"]: r["shipname"] for r in statics}, IDENTITIES)
        self.assertEqual(len(statics), 4 * (DURATION_S // 30 + 1))

    def test_c_the_own_ships_fixes_are_the_truth(self):
        fixes = [r for r in self.reports if r.get("class") == "TPV" and "time" in r]
        times = [datetime.strptime(r["time"], "%Y-%m-%dT%H:%M:%S.%fZ").replace(tzinfo=timezone.utc).timestamp()
                 for r in fixes]
        self.assertEqual([round(t - self.utc0, 3) for t in times], [float(k) for k in range(DURATION_S + 1)])
        for t, r in zip(times, fixes):
            row = self.rows[(round(t - self.utc0, 3), 1)]
            lat, lon = geodetic(float(row["x_m"]), float(row["y_m"]))
            speed, course = over_ground(row)
            with self.subTest(t=t - self.utc0):
                self.assertLessEqual(abs(r["lat"] - lat) * 60.0, 0.5e-5 + 1e-9)
                self.assertLessEqual(abs(r["lon"] - lon) * 60.0, 0.5e-5 + 1e-9)
                # RMC's 0.001 kn, then gpsd's JSON prints m/s with 3 decimals
                self.assertLessEqual(abs(r["speed"] - speed), 0.0005 / KNOTS_PER_MPS + 0.0005 + 1e-9)
                if speed > 0.01:  # gpsd reports no track of a fix at rest
                    self.assertLessEqual(angle_diff(r["track"], course), 0.005 + 1e-6)
            self.note("GPS position, m", math.hypot((r["lat"] - lat) * 111_300.0,
                                                    (r["lon"] - lon) * 111_300.0 * math.cos(math.radians(lat))))

    def test_d_gpsd_decoded_every_sentence_the_gateway_sent(self):
        ais = [r for r in self.reports if r.get("class") == "AIS"]
        self.assertEqual(sum(r["type"] == 1 for r in ais), self.sent["AIS message 1"])
        self.assertEqual(sum(r["type"] == 5 for r in ais), self.sent["AIS message 5"])
        self.assertEqual(self.sent["GGA"], DURATION_S + 1)

    def test_e_tcp_clients_get_the_stream_with_right_checksums_and_heading(self):
        lines = [line for line in self.tcp_lines if line]
        self.assertGreater(len(lines), 0)
        self.assertEqual([line for line in lines if not checksum_ok(line)], [])
        checked, t = 0, None
        for line in lines:  # each HEHDT follows the GGA of its fix
            fields = line.split("*")[0].split(",")
            if fields[0] == "$GPGGA":
                hhmmss = fields[1]
                t = (int(hhmmss[0:2]) * 3600 + int(hhmmss[2:4]) * 60 + float(hhmmss[4:]) - self.utc0) % 86400
            elif fields[0] == "$HEHDT" and t is not None:
                row = self.rows[(round(t, 3), 1)]
                self.assertLessEqual(angle_diff(float(fields[1]), math.degrees(float(row["psi_rad"])) % 360.0),
                                     0.005 + 1e-9, line)
                checked += 1
        self.assertGreaterEqual(checked, DURATION_S - 2)  # the client may connect a little late

    @classmethod
    def tearDownClass(cls):
        print("largest differences from the truth: " + ", ".join(f"{k} {v:.4g}" for k, v in sorted(cls.largest.items())),
              file=sys.stderr)


if __name__ == "__main__":
    support.main(WORK)
