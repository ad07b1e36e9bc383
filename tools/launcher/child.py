"""One binary in the foreground (reproduce, each case of faults): its output passed through, the
first Ctrl-C forwarded, a second one killing it."""

import os
import signal
import subprocess
import sys

from launcher.common import UsageError, err


def run_child(argv):
    """Run argv with stdout/stderr inherited (passed through unchanged).

    The child gets its own process group, so a terminal Ctrl-C reaches only this script,
    which forwards exactly one SIGINT (SIGTERM likewise) and waits; a second Ctrl-C kills it.
    Returns (returncode, interrupted_by_signal_number_or_None).
    """
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        child = subprocess.Popen(argv, process_group=0)
    except OSError as e:
        raise UsageError(f"cannot start {argv[0]}: {e.strerror}") from None
    state = {"signal": None}

    def forward(signum, _frame):
        if state["signal"] is None:
            state["signal"] = signum
            err(f"interrupted; waiting for {os.path.basename(argv[0])} to stop "
                "(Ctrl-C again to kill it)")
            sig = signum
        else:
            sig = signal.SIGKILL
        try:
            os.kill(child.pid, sig)
        except ProcessLookupError:
            pass

    old = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        rc = child.wait()
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    return rc, state["signal"]
