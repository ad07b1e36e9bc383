"""What the system tests (fleet, wire, timing, fault, netns) share: where the sources and the
launcher are, how a failed command is described, finding a run's live processes, and the main
that runs a test module, keeps its outputs for a failure and removes them otherwise."""
import glob
import os
import shutil
import sys
import unittest

SOURCE_DIR = os.environ.get("FLOTILLA_SOURCE_DIR",
                            os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
FLOTILLA = os.path.join(SOURCE_DIR, "tools", "flotilla")
PAPER = os.path.join(SOURCE_DIR, "configs", "paper.yaml")


def describe(result):
    """A finished subprocess.run: its exit code and the tails of its output, for a failure message."""
    return f"exit {result.returncode}\n--- stdout\n{result.stdout[-4000:]}\n--- stderr\n{result.stderr[-4000:]}"


def processes_on_domain(domain, binaries):
    """Pids of live processes whose program is one of `binaries`, started with --domain <domain>."""
    found = []
    for proc in glob.glob("/proc/[0-9]*"):
        try:
            with open(os.path.join(proc, "cmdline"), "rb") as f:
                argv = [a.decode(errors="replace") for a in f.read().split(b"\0")]
        except OSError:
            continue
        if not argv or os.path.basename(argv[0]) not in binaries:
            continue
        if any(a == "--domain" and b == str(domain) for a, b in zip(argv, argv[1:])):
            found.append(int(os.path.basename(proc)))
    return found


# The exit code of a test program whose every test was skipped: ctest's SKIP_RETURN_CODE
# (tests/system/system_tests.cmake), so that ctest shows it as skipped, never as passed.
SKIP_RETURN_CODE = 77


def main(work):
    """unittest.main, then: outputs in `work` removed when every test passed, kept (and named) if not.
    Exit 1 if a test failed, SKIP_RETURN_CODE if every test was skipped, else 0."""
    result = unittest.main(exit=False, verbosity=2).result
    failed = len(result.failures) + len(result.errors) + len(getattr(result, "unexpectedSuccesses", []))
    skipped = len(result.skipped)
    print(f"{result.testsRun - failed - skipped} passed, {failed} failed, {skipped} skipped")
    if failed:
        print(f"run outputs kept in {work}")
    else:
        shutil.rmtree(work, ignore_errors=True)
    if failed:
        sys.exit(1)
    if result.testsRun == 0 or skipped == result.testsRun:
        for _, reason in result.skipped[:1]:
            print(f"every test skipped: {reason}")
        sys.exit(SKIP_RETURN_CODE)
    sys.exit(0)
