"""After a run: the Fast DDS shared-memory files that no live process holds, removed (no leftover
files in /dev/shm even when a participant was SIGKILLed)."""

import os
import shutil
import subprocess

from launcher import constants

SHM_DIR = "/dev/shm"


def _mapped_or_open(pid, held):
    """Add to held the /dev/shm/fastrtps_* files process pid maps or holds open."""
    try:
        with open(f"/proc/{pid}/maps", "r", errors="replace") as f:
            for line in f:
                i = line.find(SHM_DIR + "/fastrtps_")
                if i >= 0:
                    held.add(os.path.basename(line[i:].split()[0]))
    except OSError:
        pass
    try:
        fds = os.listdir(f"/proc/{pid}/fd")
    except OSError:
        return
    for fd in fds:
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith(SHM_DIR + "/fastrtps_"):
            held.add(os.path.basename(target.split()[0]))


def _shm_files_in_use():
    """/dev/shm/fastrtps_* files that some live process maps or holds open."""
    held = set()
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            _mapped_or_open(pid, held)
    return held


def _orphan_candidates(names, domain, pids):
    """Port segments of this run: well-known ports of its domain without their lock files, and
    the shared-memory data ports (constants.shm_data_port_owner) of its processes, live or dead."""
    low, high = constants.domain_port_range(domain)
    candidates = []
    for name in names:
        if not name.startswith("fastrtps_port") or not name[13:].isdigit():
            continue
        port = int(name[13:])
        owner = constants.shm_data_port_owner(port)
        if owner is not None:
            if owner in pids:
                candidates.append(name)
        elif low <= port < high and f"{name}_el" not in names and f"{name}_sl" not in names:
            candidates.append(name)
    return candidates


def clean_orphan_ports(domain, pids=()):
    """Remove the run's orphaned Fast DDS port segments, which `fastdds shm clean` cannot see.

    When a participant is SIGKILLed while it has other participants' ports open, those ports
    outlive their owners without their "_el"/"_sl" lock files, and `fastdds shm clean` (which
    finds zombies by those lock files) leaves them. Only ports of this run (its domain's
    well-known ports, constants.domain_port_range, and the data ports of the processes `pids`)
    that no live process maps or holds open are removed, with their sem.*_mutex and lock files."""
    try:
        names = set(os.listdir(SHM_DIR))
    except OSError:
        return []
    candidates = _orphan_candidates(names, domain, set(pids))
    if not candidates:
        return []
    in_use = _shm_files_in_use()
    removed = []
    for name in sorted(candidates):
        if name in in_use or f"{name}_el" in in_use or f"{name}_sl" in in_use:
            continue
        for victim in (name, f"sem.{name}_mutex", f"{name}_el", f"{name}_sl"):
            try:
                os.unlink(os.path.join(SHM_DIR, victim))
                removed.append(victim)
            except OSError:
                pass
    return removed


def clean_shm(domain, pids=()):
    """Remove the Fast DDS shared-memory files that no live process holds: `fastdds shm clean`
    (zombie segments and ports of any run), then the orphaned ports of this run (its domain, its
    processes `pids`)."""
    fastdds = shutil.which("fastdds")
    if fastdds is not None:
        try:
            subprocess.run([fastdds, "shm", "clean"], stdin=subprocess.DEVNULL,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=30)
        except (OSError, subprocess.TimeoutExpired):
            pass
    clean_orphan_ports(domain, pids)
