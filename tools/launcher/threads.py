"""The threads of a running fleet process, read from /proc: each thread's name, scheduling policy,
real-time priority, nice value and stack size, for processes.json (`threads`).

The stack is the size of the mapping that holds the thread's stack pointer, which
/proc/PID/task/TID/syscall gives while the thread waits in a system call (what a fleet thread
does nearly all the time); a thread caught running has `stack_kib` null. For the main thread that
mapping is the process's [stack], as far as it has grown."""

import os

SCHED_POLICIES = {0: "SCHED_OTHER", 1: "SCHED_FIFO", 2: "SCHED_RR", 3: "SCHED_BATCH", 5: "SCHED_IDLE",
                  6: "SCHED_DEADLINE"}


def _stat_fields(text):
    """(name, fields) of a /proc/.../stat line; fields[n - 3] is the stat field n of proc(5)."""
    name = text[text.index("(") + 1:text.rindex(")")]
    return name, text[text.rindex(")") + 2:].split()


def _mappings(pid):
    """[(start, end)] of every mapping of process pid."""
    spans = []
    with open(f"/proc/{pid}/maps") as f:
        for line in f:
            start, end = line.split(None, 1)[0].split("-")
            spans.append((int(start, 16), int(end, 16)))
    return spans


def _stack_pointer(pid, tid):
    """The thread's stack pointer while it waits in a system call, else None."""
    try:
        with open(f"/proc/{pid}/task/{tid}/syscall") as f:
            fields = f.read().split()
    except OSError:
        return None
    if len(fields) < 9:  # "running", or "-1 sp pc" (blocked outside a system call)
        return int(fields[1], 16) if len(fields) == 3 else None
    return int(fields[7], 16)


def read_threads(pid):
    """The threads of process pid, sorted by thread id; None if the process is gone."""
    try:
        tids = sorted(int(t) for t in os.listdir(f"/proc/{pid}/task"))
        spans = _mappings(pid)
    except OSError:
        return None
    threads = []
    for tid in tids:
        try:
            with open(f"/proc/{pid}/task/{tid}/stat") as f:
                name, fields = _stat_fields(f.read())
        except OSError:
            continue  # the thread ended meanwhile
        sp = _stack_pointer(pid, tid)
        stack = next((end - start for start, end in spans if start <= sp < end), None) if sp else None
        threads.append({
            "tid": tid,
            "name": name,
            "policy": SCHED_POLICIES.get(int(fields[41 - 3]), fields[41 - 3]),
            "rt_priority": int(fields[40 - 3]),
            "nice": int(fields[19 - 3]),
            "stack_kib": stack // 1024 if stack is not None else None,
        })
    return threads
