#!/usr/bin/python3
"""DDS Security of the fleet (tools/security/README.md), on real processes and real keys:
  a. the fleet's keys made by make_fleet_pki.py verify with openssl itself (certificates against
     the identity CA and its CRL, the signed documents against the permissions CA); the refusal
     tests' identities (expired, revoked, signed by another CA) fail openssl's verification;
  b. a fleet whose vessels 2, 3 and 4 hold those identities: each is refused at join, and the
     launcher reports each in one line with the reason; vessel 1 runs;
  c. `flotilla run` with security on makes RUN_DIR/keys (CA keys 0600), hands --security-dir to
     every process, and the fleet flies;
  d. flotilla-dds-pingpong with its own identities completes its round trips on a secured domain;
     a pong without credentials is never matched by a secured ping;
  e. a process started by hand with security on and no key folder exits 2 and says what to do;
     fleet.security takes on or off only.
Domains 190..193 (the ping-pong's keys: fleet domain 193, tools' domain 192)."""
import json
import os
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from system_test_support import FLOTILLA, PAPER, SOURCE_DIR, describe, main  # noqa: E402

BIN_DIR = os.environ.get("FLOTILLA_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin"))
PKI = os.path.join(SOURCE_DIR, "tools", "security", "make_fleet_pki.py")
CONSTANTS = os.path.join(BIN_DIR, "fleet_constants.json")
WORK = tempfile.mkdtemp(prefix="flotilla-security-test-")
REFUSED = {2: "certificate has expired", 3: "certificate revoked", 4: "not signed by the fleet's identity CA"}


def make_keys(out, domain, tool_domain, *extra):
    result = subprocess.run([sys.executable, PKI, "--out", out, "--vessels", "4", "--domain", str(domain),
                             "--tool-domain", str(tool_domain), "--tool", "dds_ping", "--tool", "dds_pong",
                             "--constants", CONSTANTS, *extra], capture_output=True, text=True, timeout=120)
    if result.returncode != 0:
        raise AssertionError("make_fleet_pki.py failed: " + describe(result))


def openssl(*args):
    return subprocess.run(["openssl", *args], capture_output=True, text=True, timeout=30)


class FleetKeys(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.keys = os.path.join(WORK, "keys-a")
        make_keys(cls.keys, 190, 191, "--expired", "vessel_2", "--revoked", "vessel_3", "--rogue", "vessel_4")

    def verify(self, name):
        return openssl("verify", "-CAfile", os.path.join(self.keys, "identity_ca.pem"), "-crl_check",
                       "-CRLfile", os.path.join(self.keys, "identity_crl.pem"),
                       os.path.join(self.keys, name, "cert.pem"))

    def test_a1_good_identities_verify_and_their_documents_are_signed_by_the_permissions_ca(self):
        for name in ("plant", "gateway", "vessel_1", "dds_ping", "dds_pong"):
            result = self.verify(name)
            self.assertEqual(result.returncode, 0, (name, result.stdout, result.stderr))
            self.assertEqual(os.stat(os.path.join(self.keys, name, "key.pem")).st_mode & 0o777, 0o600, name)
        for doc in ["governance.p7s"] + [f"{n}/permissions.p7s" for n in ("plant", "gateway", "vessel_1")]:
            result = openssl("smime", "-verify", "-in", os.path.join(self.keys, doc),
                             "-CAfile", os.path.join(self.keys, "permissions_ca.pem"), "-out", os.devnull)
            self.assertEqual(result.returncode, 0, (doc, result.stderr))
        for ca_key in ("identity_ca.key", "permissions_ca.key"):
            self.assertEqual(os.stat(os.path.join(self.keys, ca_key)).st_mode & 0o777, 0o600, ca_key)

    def test_a2_the_refusal_identities_fail_openssl_verification_for_their_reason(self):
        reasons = {"vessel_2": "expired", "vessel_3": "revoked", "vessel_4": "unable to get local issuer"}
        for name, reason in reasons.items():
            result = self.verify(name)
            self.assertNotEqual(result.returncode, 0, name)
            self.assertIn(reason, result.stdout + result.stderr, name)

    def test_a4_the_governance_protects_the_state_streams_payload_and_every_other_topic_whole(self):
        # the first matching topic rule decides: the three state streams (metadata NONE, data
        # ENCRYPT), then every other topic (both ENCRYPT); tools/security/README.md says why
        rules = ET.parse(os.path.join(self.keys, "governance.xml")).getroot().iter("topic_rule")
        kinds = [(r.findtext("topic_expression"), r.findtext("metadata_protection_kind"),
                  r.findtext("data_protection_kind")) for r in rules]
        self.assertEqual(kinds, [("flotilla/nav", "NONE", "ENCRYPT"),
                                 ("flotilla/sensor/vessel_*", "NONE", "ENCRYPT"),
                                 ("flotilla/actuator/vessel_*", "NONE", "ENCRYPT"),
                                 ("*", "ENCRYPT", "ENCRYPT")])
        with open(os.path.join(self.keys, "pki.json")) as f:
            summary = json.load(f)
        self.assertEqual((summary["state_metadata_protection"], summary["metadata_protection"],
                          summary["data_protection"]), ("NONE", "ENCRYPT", "ENCRYPT"))

    def test_a3_a_vessel_grant_names_only_its_own_partition_for_what_it_publishes(self):
        with open(os.path.join(self.keys, "vessel_1", "permissions.xml")) as f:
            grant = f.read()
        publish = [block for block in grant.split("<allow_rule>") if "<publish>" in block]
        self.assertEqual(len(publish), 3, grant)
        for block in publish:
            self.assertIn("<partition>vessel_1</partition>", block)
        self.assertNotIn("flotilla/formation</topic></topics>\n          <partitions><partition>gateway</partition>"
                         "</partitions>\n        </publish>", grant)

    def test_b_refused_identities_are_reported_in_one_line_each_and_vessel_1_runs(self):
        out = os.path.join(WORK, "run-b")
        result = subprocess.run([FLOTILLA, "run", PAPER, "--out", out, "--domain", "190", "--no-plots",
                                 "--set", "duration_s=10", "--set", f"fleet.keys_dir={self.keys}",
                                 "--set", "fleet.startup_timeout_s=8"],
                                capture_output=True, text=True, timeout=240)
        self.assertNotEqual(result.returncode, 0, describe(result))
        lines = result.stderr.splitlines()
        for vid, reason in REFUSED.items():
            said = [line for line in lines if line.startswith(f"flotilla run: vessel {vid} ") and "died" in line]
            self.assertEqual(len(said), 1, describe(result))
            self.assertIn(f"DDS Security refused identity vessel_{vid} at join", said[0])
            self.assertIn(reason, said[0])
        self.assertFalse([line for line in lines if line.startswith("flotilla run: vessel 1 ") and "died" in line],
                         describe(result))
        with open(os.path.join(out, "processes.json")) as f:
            ends = {(p["role"], p["vessel_id"]): p["exit_code"] for p in json.load(f)}
        self.assertEqual([ends[("vessel", v)] for v in (2, 3, 4)], [1, 1, 1], ends)


class SecuredRun(unittest.TestCase):
    def test_c_the_launcher_makes_the_keys_and_every_process_joins_with_them(self):
        out = os.path.join(WORK, "run-c")
        result = subprocess.run([FLOTILLA, "run", PAPER, "--out", out, "--domain", "191", "--no-plots",
                                 "--set", "duration_s=12"], capture_output=True, text=True, timeout=300)
        keys = os.path.join(out, "keys")
        self.assertIn(f"DDS Security keys for 6 participants in {keys}", result.stderr, describe(result))
        with open(os.path.join(keys, "pki.json")) as f:
            pki = json.load(f)
        self.assertEqual(pki["domain_id"], 191)
        self.assertEqual(os.stat(os.path.join(keys, "identity_ca.key")).st_mode & 0o777, 0o600)
        with open(os.path.join(out, "processes.json")) as f:
            processes = json.load(f)
        self.assertEqual(len(processes), 6)
        for p in processes:
            self.assertIn("--security-dir", p["argv"], p["role"])
            self.assertEqual(p["argv"][p["argv"].index("--security-dir") + 1], os.path.abspath(keys))
            if p["role"] != "gateway":  # the gateway's exit is the checks' verdict (30 s checks: null at 12 s)
                self.assertEqual(p["exit_code"], 0, (p, describe(result)))
        with open(os.path.join(out, "metrics.json")) as f:
            metrics = json.load(f)
        self.assertTrue(metrics["info"]["complete"], metrics["info"])
        self.assertEqual(metrics["truth_samples_missing"], 0, metrics)
        self.assertGreater(metrics["nav_samples"], 4 * 12 * 90, metrics)  # every vessel heard at ~100 Hz
        self.assertGreater(metrics["min_pairwise_distance_m"], 3.5, metrics)


class Tools(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.keys = os.path.join(WORK, "keys-d")
        make_keys(cls.keys, 193, 192)

    def pingpong(self, role, *extra):
        argv = [os.path.join(BIN_DIR, "flotilla-dds-pingpong"), "--role", role, "--domain", "192",
                "--transport", "udp", *extra]
        return subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)

    def test_d1_the_ping_pong_with_its_own_identities_answers_on_a_secured_domain(self):
        out = os.path.join(WORK, "ping-d1.json")
        pong = self.pingpong("pong", "--duration", "30", "--security-dir", self.keys)
        try:
            ping = subprocess.run([os.path.join(BIN_DIR, "flotilla-dds-pingpong"), "--role", "ping", "--domain", "192",
                                   "--transport", "udp", "--rate-hz", "100", "--duration", "3", "--out", out,
                                   "--security-dir", self.keys], capture_output=True, text=True, timeout=60)
        finally:
            pong.terminate()
            pong.communicate(timeout=20)
        self.assertEqual(ping.returncode, 0, describe(ping))
        with open(out) as f:
            report = json.load(f)
        self.assertGreater(report["answered"], 250, report)

    def test_d2_a_pong_without_credentials_is_never_matched_by_a_secured_ping(self):
        pong = self.pingpong("pong", "--duration", "40")
        try:
            ping = subprocess.run([os.path.join(BIN_DIR, "flotilla-dds-pingpong"), "--role", "ping", "--domain", "192",
                                   "--transport", "udp", "--rate-hz", "100", "--duration", "2",
                                   "--out", os.path.join(WORK, "ping-d2.json"), "--security-dir", self.keys],
                                  capture_output=True, text=True, timeout=60)
        finally:
            pong.terminate()
            pong.communicate(timeout=20)
        self.assertEqual(ping.returncode, 1, describe(ping))
        self.assertIn("no pong matched", ping.stderr)

    def test_e1_security_on_without_a_key_folder_is_a_usage_error_before_anything_starts(self):
        result = subprocess.run([os.path.join(BIN_DIR, "flotilla-plant"), "--scenario", PAPER, "--domain", "193"],
                                capture_output=True, text=True, timeout=60)
        self.assertEqual(result.returncode, 2, describe(result))
        self.assertIn("fleet.security is on and no key folder is given", result.stderr)
        result = subprocess.run([os.path.join(BIN_DIR, "flotilla-gateway"), "--scenario", PAPER, "--out",
                                 os.path.join(WORK, "gw-e1"), "--clock", "realtime", "--domain", "193"], capture_output=True, text=True,
                                timeout=60)
        self.assertEqual(result.returncode, 2, describe(result))
        self.assertIn("--security-dir", result.stderr)

    def test_e2_fleet_security_takes_on_or_off(self):
        result = subprocess.run([FLOTILLA, "run", PAPER, "--out", os.path.join(WORK, "run-e2"),
                                 "--set", "fleet.security=maybe"], capture_output=True, text=True, timeout=60)
        self.assertEqual(result.returncode, 2, describe(result))
        self.assertIn("fleet.security", result.stderr)
        self.assertIn("on, off", result.stderr)


if __name__ == "__main__":
    main(WORK)
