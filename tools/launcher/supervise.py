"""One fleet run from its first process to its last: start, supervise (deaths, the timeline's
process and network faults at mission time, the time budget, signals), stop and clean up.

FleetRun.execute leaves `outcome`: "gateway" (it ended the mission), "interrupted", "timeout",
"start-failed" or "network-failed"; the children with their verdicts; network_left."""

import os
import signal
import sys
import time

from launcher import discovery, fleet, netns, shm
from launcher.common import run_err, signal_name, write_json
from launcher.gateway_status import MissionClock
from launcher.process_faults import ProcessFaults, apply_process_fault

RUN_CLEAN_EXIT_GRACE_S = 3.0  # a fleet process that exits 0 this long before the gateway is fine
HANDLED_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
THREAD_SAMPLE_S = 5.0  # processes.json's thread lists are refreshed this often during the mission


class FleetRun:
    def __init__(self, args, info, children, network):
        self.args = args
        self.info = info
        self.children = children
        self.gateway = children[-1]  # always the current gateway (a restarted one is appended)
        self.fleet = children[:-1]
        self.network = network
        self.network_faults = info.get("network_faults", [])
        self.faults = ProcessFaults(info.get("process_faults", []),
                                    os.path.join(args.out, fleet.FAULT_RECORD_DIR, "launcher.jsonl"))
        self.clock = MissionClock(os.path.join(args.out, fleet.STATUS_FILE))
        self.processes_json = os.path.join(args.out, "processes.json")
        self.duration_s = float(info["duration_s"])
        startup_s = float(info.get("startup_timeout_s", 30.0))
        self.budget_s = startup_s + self.duration_s * (2.0 if args.clock == "realtime" else 10.0) + 60.0
        # Signals: the first SIGINT/SIGTERM/SIGHUP stops the fleet (SIGTERM, 5 s, SIGKILL), a
        # further one cuts the 5 s short.
        self.signals = {"count": 0, "first": None}
        self.outcome = None
        self.network_left = []
        self.run_started = None
        self.next_thread_sample = 0.0

    def _on_signal(self, signum, _frame):
        self.signals["count"] += 1
        if self.signals["first"] is None:
            self.signals["first"] = signum

    def execute(self):
        old_handlers = {s: signal.signal(s, self._on_signal) for s in HANDLED_SIGNALS}
        self.run_started = time.time() - 1.0  # mtime granularity slack for "fresh outputs"
        try:
            sys.stdout.flush()
            sys.stderr.flush()
            self._announce()
            self._create_network()
            self._start_all()
            fleet.write_processes_json(self.processes_json, self.children)
            self._supervise()
            self._stop()
        finally:
            self._leave_nothing_behind()
            for s, h in old_handlers.items():
                signal.signal(s, h)
        shm.clean_shm(self.args.domain, [c.pid for c in self.children if c.pid])
        if self.network_left:
            run_err(f"network namespaces left behind: {', '.join(self.network_left)}")

    def _announce(self):
        args, network = self.args, self.network
        where = ("loopback" if network is None else
                 f"network namespaces {network.prefix}* (UDP, {len(network.host_list)} hosts"
                 f"{'' if len(network.host_list) == len(network.hosts) else ', ' + str(self.info.get('vessels_per_host')) + ' vessels a host'})")
        vessels = sum(1 for c in self.fleet if c.role == "vessel")
        servers = sum(1 for c in self.fleet if c.role.startswith(discovery.ROLE_PREFIX))
        print(f"flotilla run: {self.info.get('name', '?')}: plant, {vessels} vessels, gateway"
              f"{f', {servers} discovery servers' if servers else ''}; "
              f"{args.clock} clock, {self.duration_s:g} s, DDS domain {args.domain}, "
              f"transport {args.transport} on {where}; "
              f"logs in {os.path.join(args.out, 'logs')}",
              file=sys.stderr, flush=True)

    def _create_network(self):
        if self.network is None:
            return
        try:
            self.network.create()
            for message in self.network.apply(self.network_faults, None):
                print(f"flotilla run: {message}", file=sys.stderr, flush=True)
        except netns.network_error() as e:
            run_err(f"cannot set up the network namespaces: {e}")
            self.outcome = "start-failed"

    def _start_all(self):
        for c in self.children:
            if self.outcome is not None or self.signals["count"]:
                break
            try:
                c.start(tee=c is self.gateway)
            except OSError as e:
                run_err(f"cannot start {c.argv[0]}: {e.strerror}")
                self.outcome = "start-failed"
                break

    def _supervise(self):
        deadline = time.monotonic() + self.budget_s
        while self.outcome is None:
            if self.signals["count"]:
                self.outcome = "interrupted"
                break
            changed = any([c.poll() for c in self.children])
            if self.gateway.returncode is not None and not self.gateway.killed_by_fault:
                self.outcome = "gateway"
            now = time.monotonic()
            changed |= self._apply_timeline(now)
            changed |= self._judge_deaths(now)
            changed |= self._sample_threads(now)
            if changed:
                fleet.write_processes_json(self.processes_json, self.children)
            if self.outcome is None and now > deadline:
                run_err(f"the gateway did not end the mission within {self.budget_s:g} s; "
                        "stopping the fleet")
                self.outcome = "timeout"
            if self.outcome is None:
                time.sleep(fleet.RUN_POLL_S)

    def _sample_threads(self, now):
        """Every process's threads, 1 s into the mission and every THREAD_SAMPLE_S after."""
        mission_t = self.clock.mission_time(now)
        if mission_t is None or mission_t < 1.0 or now < self.next_thread_sample:
            return False
        self.next_thread_sample = now + THREAD_SAMPLE_S
        for c in self.children:
            c.sample_threads()
        return True

    def _apply_timeline(self, now):
        """The process and network faults due at the mission time the gateway's status gives."""
        self.clock.update()
        mission_t = self.clock.mission_time(now)
        events = self.faults.due(mission_t)
        for event in events:
            apply_process_fault(event, self.children, self.fleet, self.faults, self.clock)
            self.gateway = self.children[-1]
        if self.network is not None and mission_t is not None:
            try:
                for message in self.network.apply(self.network_faults, mission_t):
                    print(f"flotilla run: t = {mission_t:.2f} s: {message}", file=sys.stderr, flush=True)
            except netns.network_error() as e:
                run_err(f"cannot change the network faults: {e}; stopping the fleet")
                self.outcome = "network-failed"
        return bool(events)

    def _judge_deaths(self, now):
        """A plant or vessel that ended with an error, or ended cleanly too long before the gateway."""
        changed = False
        for c in self.fleet:
            if c.returncode is None or c.died or c.killed_by_fault:
                continue
            if c.returncode != 0:
                c.report_death()
                changed = True
            elif self.outcome is None and now - c.ended_mono >= RUN_CLEAN_EXIT_GRACE_S:
                c.report_death("before the gateway ended the mission")
                changed = True
        return changed

    def _stop(self):
        if self.outcome == "interrupted":
            run_err(f"interrupted by {signal_name(self.signals['first'])}; stopping the fleet "
                    f"(SIGTERM, then SIGKILL after {fleet.RUN_STOP_GRACE_S:g} s)")
        fleet.stop_fleet(self.children, self.signals)
        if self.signals["count"] and self.outcome != "interrupted":
            self.outcome = "interrupted"
        fleet.judge_after_stop(self.children, self.gateway)
        fleet.write_processes_json(self.processes_json, self.children)

    def _leave_nothing_behind(self):
        """Whatever happened (even an exception), no child outlives the launcher; the network
        namespaces are removed and network.json written."""
        for c in self.children:
            if c.popen is not None and c.returncode is None and not c.poll():
                c.popen.kill()
                c.poll(block=True)
        if self.network is not None:
            self.network_left = self.network.remove()  # reads the last rules' counters first
            report = self.network.report()
            report["left_behind"] = self.network_left
            write_json(os.path.join(self.args.out, "network.json"), report)
