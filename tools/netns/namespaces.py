#!/usr/bin/python3
"""A fleet on separate network hosts: Linux network namespaces (the plant, the gateway, and each
vessel or each group of vessels), each with one address on a veth pair to a bridge, and network
faults applied to the real packets. Used by `tools/flotilla run` when the scenario says
`fleet.network: namespaces` (tools/netns/README.md). Standard library only; needs root, iproute2 and nftables.

Layout for DDS domain D (nothing is added to the root namespace):
    flt<D>-hub                  bridge br0, one veth end per host
    flt<D>-plant, flt<D>-gw, flt<D>-v<i> (one vessel a host) or flt<D>-h<k> (fleet.vessels_per_host
    n > 1: vessels (k-1)n+1..kn)
                                eth0 = 10.231.D.(10 + the host's participant id)/24, lo up
The address is the one the host's processes bind to (common/dds/participant.cpp
namespace_host_address; a host of vessels has its first vessel's participant id), each process
on its own ports, and it sends from its own port (namespace_output_port).
Its numbers (10.231, the host offset 10, the /24) are read from common/fleet_capacity.hpp through
<bin dir>/fleet_constants.json (tools/launcher/fleet_constants.py; bin dir $FLOTILLA_BIN_DIR, else
<repo>/build/bin), never copied here.

Network faults of the timeline (tools/scenario_info's `network_faults`, links as participant ids)
become rules in the sending host's namespace: table inet flotilla, chain output, matched by the
sender's address and output port and the receiver's address and unicast ports, so that a link
between two processes of one host (over its lo) is faulted like one between hosts. Each link out
of a process has a counting rule ("seen"); loss adds `numgen random mod 1000000 < p * 1000000
drop`, partition a plain drop, each with its own counter. Delay uses tc netem where the kernel has it; where
it does not, the delay fault is skipped with a message (and recorded as skipped); netem acts on
eth0, so a delay fault with a link between two processes of one host is skipped the same way.
"""

import importlib.util
import json
import os
import subprocess

TOOLS_DIR = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
FLEET_CONSTANTS_MODULE = os.path.join(TOOLS_DIR, "launcher", "fleet_constants.py")
TABLE = "flotilla"
LOSS_SCALE = 1000000  # numgen's modulus: loss probabilities to 1e-6


class NamespaceError(Exception):
    """A namespace, link, address or rule could not be made: the message says which command."""


def _fleet_constants_module():
    spec = importlib.util.spec_from_file_location("flotilla_netns_fleet_constants", FLEET_CONSTANTS_MODULE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fleet_constants(bin_dir=None):
    """The fleet's numbering (common/fleet_capacity.hpp) from <bin_dir>/fleet_constants.json; bin_dir
    defaults to $FLOTILLA_BIN_DIR, else <repo>/build/bin. NamespaceError if it cannot be read."""
    if bin_dir is None:
        bin_dir = os.environ.get("FLOTILLA_BIN_DIR") or os.path.join(os.path.dirname(TOOLS_DIR), "build", "bin")
    module = _fleet_constants_module()
    try:
        return module.load(bin_dir)
    except module.FleetConstantsError as e:
        raise NamespaceError(str(e)) from None


def host_address(domain, participant_id, constants=None, vessels_per_host=1):
    """common/dds/participant.cpp namespace_host_address."""
    c = constants if constants is not None else fleet_constants()
    return _fleet_constants_module().namespace_host_address(c, domain, participant_id, vessels_per_host)


def _run(argv, stdin=None, check=True):
    try:
        r = subprocess.run(argv, input=stdin, stdin=None if stdin is not None else subprocess.DEVNULL,
                           capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise NamespaceError(f"{' '.join(argv)}: {e}") from None
    if check and r.returncode != 0:
        raise NamespaceError(f"{' '.join(argv)}: {r.stderr.strip() or f'exit {r.returncode}'}")
    return r


def namespaces_with_prefix(prefix):
    r = _run(["ip", "netns", "list"], check=False)
    return [line.split()[0] for line in r.stdout.splitlines() if line.startswith(prefix)]


def remove_namespaces(prefix):
    """Delete every namespace named prefix* (their veth ends go with them); the names that are
    still there afterwards (empty if all went)."""
    for name in namespaces_with_prefix(prefix):
        _run(["ip", "netns", "del", name], check=False)
    return namespaces_with_prefix(prefix)


class FleetNetwork:
    """The namespaces of one run. hosts: {label: participant id}, labels as the launcher's
    ("plant", "gateway", "vessel 3"). vessels_per_host: 1, each process its own host, or n, the
    vessels by id n to a host (h1: vessels 1..n) sharing its address. constants: fleet_constants()
    unless given."""

    def __init__(self, domain, hosts, constants=None, vessels_per_host=1):
        self.constants = constants if constants is not None else fleet_constants()
        self.domain = domain
        self.prefix = f"flt{domain}-"
        self.hub = self.prefix + "hub"
        self.hosts = dict(hosts)
        self.label_of = {pid: label for label, pid in hosts.items()}
        self.host_of = {label: self.host_name(label, vessels_per_host) for label in hosts}
        self.ns = {label: self.prefix + self.host_of[label] for label in hosts}
        self.host_list = sorted(set(self.host_of.values()), key=list(self.host_of.values()).index)
        self.address = {label: host_address(domain, pid, self.constants, vessels_per_host) for label, pid in hosts.items()}
        self.netem = None            # (available, message) once probed
        self.totals = {}             # rule comment -> packets, accumulated over ruleset changes
        self.active = None           # indices of the faults in the current rules
        self.history = []            # {"index", "kind", "applied_at_s" | "removed_at_s" | "skipped"}

    @staticmethod
    def host_name(label, vessels_per_host=1):
        if label.startswith("vessel "):
            vessel = int(label.split()[1])
            return f"v{vessel}" if vessels_per_host <= 1 else f"h{(vessel - 1) // vessels_per_host + 1}"
        return {"plant": "plant", "gateway": "gw"}.get(label, label.replace(" ", ""))

    def exec_prefix(self, label):
        return ["ip", "netns", "exec", self.ns[label]]

    def create(self):
        """Make the hub, the hosts and their links; on any failure, remove what was made."""
        stale = namespaces_with_prefix(self.prefix)
        if stale:
            left = remove_namespaces(self.prefix)
            if left:
                raise NamespaceError(f"namespaces of an earlier run cannot be removed: {', '.join(left)}")
        try:
            _run(["ip", "netns", "add", self.hub])
            _run(["ip", "-n", self.hub, "link", "add", "br0", "type", "bridge"])
            _run(["ip", "-n", self.hub, "link", "set", "br0", "up"])
            subnet = self.constants["namespace_prefix_length"]
            for hub_end in self.host_list:
                ns = self.prefix + hub_end
                _run(["ip", "netns", "add", ns])
                _run(["ip", "-n", ns, "link", "set", "lo", "up"])
                _run(["ip", "-n", ns, "link", "add", "eth0", "type", "veth", "peer", "name", hub_end,
                      "netns", self.hub])
                address = self.address[self.labels_on(hub_end)[0]]
                _run(["ip", "-n", ns, "addr", "add", f"{address}/{subnet}", "dev", "eth0"])
                _run(["ip", "-n", ns, "link", "set", "eth0", "up"])
                _run(["ip", "-n", self.hub, "link", "set", hub_end, "master", "br0", "up"])
            self._write_rules([], None)
        except NamespaceError:
            remove_namespaces(self.prefix)
            raise

    def labels_on(self, host):
        return [label for label in self.hosts if self.host_of[label] == host]

    def same_host(self, source_pid, dest_pid):
        return self.host_of[self.label_of[source_pid]] == self.host_of[self.label_of[dest_pid]]

    def remove(self):
        """Read the final counters, then delete every namespace of the run. Returns the names
        left behind (empty when all are gone)."""
        try:
            self._accumulate()
        except NamespaceError:
            pass
        return remove_namespaces(self.prefix)

    def probe_netem(self):
        """Whether tc netem works here (tried on the plant's eth0, then removed)."""
        if self.netem is None:
            ns = self.ns[self.label_of[min(self.label_of)]]
            r = _run(["ip", "netns", "exec", ns, "tc", "qdisc", "add", "dev", "eth0", "root", "netem", "delay",
                      "1ms"], check=False)
            if r.returncode == 0:
                _run(["ip", "netns", "exec", ns, "tc", "qdisc", "del", "dev", "eth0", "root"], check=False)
                self.netem = (True, "tc netem available")
            else:
                why = (r.stderr.strip() or f"exit {r.returncode}").splitlines()[0]
                self.netem = (False, f"tc netem is not available on this kernel ({why})")
        return self.netem

    # ---------------------------------------------------------------- faults

    def apply(self, faults, t_s):
        """Make the rules those of the faults active at mission time t_s (None: before the
        mission, only those from 0). faults: scenario_info's network_faults. Returns the messages
        to print (faults applied, removed or skipped)."""
        now = 0.0 if t_s is None else t_s
        active = [k for k, f in enumerate(faults) if f["start_s"] <= now < f["end_s"]]
        if active == self.active:
            return []
        messages = []
        previous = set(self.active or [])
        for k in sorted(set(active) - previous):
            f = faults[k]
            if f["kind"] == "delay":
                ok, why = self.probe_netem()
                if ok and any(self.same_host(s, d) for s, d in f["links"]):
                    ok, why = False, "links between processes of one host (netem acts on eth0, not lo)"
                if not ok:
                    messages.append(f"network fault {k} (delay {f['delay_ms']:g} +- {f['jitter_ms']:g} ms) "
                                    f"skipped: {why}")
                    self.history.append({"index": k, "kind": "delay", "skipped": why})
                    continue
            self.history.append({"index": k, "kind": f["kind"], "applied_at_s": now, "links": f["links"]})
            messages.append(f"network fault {k} ({f['kind']}) on {len(f['links'])} links: nftables/netem on")
        for k in sorted(previous - set(active)):
            self.history.append({"index": k, "kind": faults[k]["kind"], "removed_at_s": now})
            messages.append(f"network fault {k} ({faults[k]['kind']}) off")
        self._write_rules(faults, active)
        self.active = active
        return messages

    def _link_match(self, source_pid, dest_pid):
        """nft's match of the packets of one directed link: the sender's address and output port,
        the receiver's address and its two unicast ports (discovery, user data)."""
        fc, c, d = _fleet_constants_module(), self.constants, self.domain
        return (f"ip saddr {self.address[self.label_of[source_pid]]} udp sport {fc.namespace_output_port(c, d, source_pid)} "
                f"ip daddr {self.address[self.label_of[dest_pid]]} "
                f"udp dport {{ {fc.discovery_port(c, d, dest_pid)}, {fc.user_port(c, d, dest_pid)} }}")

    def _rules_of(self, source_pid, faults, active):
        lines = []
        for dest_pid in sorted(self.label_of):
            if dest_pid == source_pid:
                continue
            daddr = self._link_match(source_pid, dest_pid)
            lines.append(f'{daddr} counter comment "seen {source_pid} {dest_pid}"')
            for k in active or []:
                f = faults[k]
                if [source_pid, dest_pid] not in f["links"]:
                    continue
                if f["kind"] == "partition":
                    lines.append(f'{daddr} counter drop comment "dropped {k} {source_pid} {dest_pid}"')
                elif f["kind"] == "loss":
                    threshold = int(round(f["probability"] * LOSS_SCALE))
                    lines.append(f'{daddr} numgen random mod {LOSS_SCALE} < {threshold} counter drop '
                                 f'comment "dropped {k} {source_pid} {dest_pid}"')
        return lines

    def _netem_of(self, host, source_pids, faults, active):
        """tc commands for the delay faults on links out of this host's processes to other hosts: a
        prio qdisc whose fourth band holds netem, and one u32 filter per delayed link."""
        delays = {}
        for k in active or []:
            f = faults[k]
            if f["kind"] != "delay":
                continue
            for s, d in f["links"]:
                if s in source_pids and not self.same_host(s, d):
                    delays[(s, d)] = (f["delay_ms"], f["jitter_ms"])
        if not delays:
            return []
        values = set(delays.values())
        if len(values) > 1:
            raise NamespaceError(f"{self.prefix}{host}: delay faults of different values out of one host need one netem band "
                                 f"each; this version has one")
        delay, jitter = values.pop()
        dev = ["dev", "eth0"]
        cmds = [["tc", "qdisc", "add", *dev, "root", "handle", "1:", "prio", "bands", "4", "priomap"] + ["0"] * 16,
                ["tc", "qdisc", "add", *dev, "parent", "1:4", "handle", "40:", "netem", "delay", f"{delay:g}ms",
                 f"{jitter:g}ms"]]
        for s, d in sorted(delays):
            cmds.append(["tc", "filter", "add", *dev, "parent", "1:", "protocol", "ip", "u32",
                         "match", "ip", "src", f"{self.address[self.label_of[s]]}/32", "match", "ip", "sport",
                         str(_fleet_constants_module().namespace_output_port(self.constants, self.domain, s)), "0xffff",
                         "match", "ip", "dst", f"{self.address[self.label_of[d]]}/32", "flowid", "1:4"])
        return cmds

    def _write_rules(self, faults, active):
        self._accumulate()
        for host in self.host_list:
            pids = [self.hosts[label] for label in self.labels_on(host)]
            body = "\n".join("    " + line for pid in pids for line in self._rules_of(pid, faults, active))
            ruleset = (f"table inet {TABLE}\ndelete table inet {TABLE}\n"
                       f"table inet {TABLE} {{\n  chain output {{\n"
                       f"    type filter hook output priority 0; policy accept;\n{body}\n  }}\n}}\n")
            prefix = ["ip", "netns", "exec", self.prefix + host]
            _run(prefix + ["nft", "-f", "-"], stdin=ruleset)
            if self.netem and self.netem[0]:
                _run(prefix + ["tc", "qdisc", "del", "dev", "eth0", "root"], check=False)
                for cmd in self._netem_of(host, pids, faults, active):
                    _run(prefix + cmd)

    def _accumulate(self):
        """Add the current rules' counters to the totals (rules are replaced, counters with them)."""
        for host in self.host_list:
            r = _run(["ip", "netns", "exec", self.prefix + host, "nft", "-j", "list", "table", "inet", TABLE], check=False)
            if r.returncode != 0:
                continue
            try:
                doc = json.loads(r.stdout)
            except ValueError as e:
                raise NamespaceError(f"nft -j list in {self.prefix}{host}: {e}") from None
            for item in doc.get("nftables", []):
                rule = item.get("rule")
                if not rule or "comment" not in rule:
                    continue
                packets = sum(e["counter"]["packets"] for e in rule.get("expr", []) if "counter" in e)
                self.totals[rule["comment"]] = self.totals.get(rule["comment"], 0) + packets

    def link_counts(self):
        """Per directed link with traffic: packets sent (seen by the sender's rules) and dropped."""
        links = {}
        for comment, packets in self.totals.items():
            words = comment.split()
            key = (int(words[-2]), int(words[-1]))
            entry = links.setdefault(key, {"from": key[0], "to": key[1], "packets": 0, "dropped": 0})
            entry["packets" if words[0] == "seen" else "dropped"] += packets
        out = []
        for key in sorted(links):
            e = links[key]
            e["from_host"], e["to_host"] = self.label_of.get(key[0]), self.label_of.get(key[1])
            e["same_host"] = key[0] in self.label_of and key[1] in self.label_of and self.same_host(*key)
            e["drop_ratio"] = e["dropped"] / e["packets"] if e["packets"] else None
            out.append(e)
        return out

    def report(self):
        return {
            "network": "namespaces",
            "hosts": [{"host": label, "participant_id": pid, "namespace": self.ns[label],
                       "address": self.address[label]} for label, pid in self.hosts.items()],
            "hub": self.hub,
            "namespaces": [self.prefix + host for host in self.host_list],
            "netem": None if self.netem is None else {"available": self.netem[0], "message": self.netem[1]},
            "faults": self.history,
            "links": self.link_counts(),
        }
