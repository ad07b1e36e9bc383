"""What every part of the launcher shares: exit codes, the usage error, messages on stderr, the
names of signals and process ends, and JSON written atomically."""

import json
import os
import signal
import sys

EXIT_OK = 0
EXIT_CHECKS_FAILED = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


class UsageError(Exception):
    """Bad usage or config detected by the launcher: message to stderr, exit 2."""


def err(msg):
    print(f"flotilla: {msg}", file=sys.stderr, flush=True)


def run_err(msg):
    print(f"flotilla run: {msg}", file=sys.stderr, flush=True)


def signal_name(signum):
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


def describe_end(returncode):
    return (f"killed by {signal_name(-returncode)}" if returncode < 0
            else f"exited with code {returncode}")


def read_json(path):
    """The JSON document at path, or None if it is missing or unreadable."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def write_json(path, doc):
    """doc as JSON at path, replaced atomically: a reader never sees a half-written file."""
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    os.replace(tmp, path)
