"""What the system tests (fleet, wire, timing, fault, netns) share: where the sources and the
launcher are, how a failed command is described, finding a run's live processes, and the main
that runs a test module, keeps its outputs for a failure and removes them otherwise."""
import glob
import os
import shutil
import subprocess
import sys
import unittest

SOURCE_DIR = os.environ.get("FLOTILLA_SOURCE_DIR",
                            os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
FLOTILLA = os.path.join(SOURCE_DIR, "tools", "flotilla")
PAPER = os.path.join(SOURCE_DIR, "configs", "paper.yaml")


def describe(result):
    """A finished subprocess.run: its exit code and the tails of its output, for a failure message."""
    return f"exit {result.returncode}\n--- stdout\n{result.stdout[-4000:]}\n--- stderr\n{result.stderr[-4000:]}"


def install_debian_packages(packages, purpose):
    """apt-get installs those of `packages` that are missing (what only a test needs: the README's
    run command stays lean). Returns None, or why they could not be installed."""
    missing = [p for p in packages if "install ok installed" not in subprocess.run(
        ["dpkg-query", "-W", "-f=${Status}", p], capture_output=True, text=True).stdout]
    if not missing:
        return None
    print(f"installing for {purpose}: {' '.join(missing)}", file=sys.stderr, flush=True)
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    for argv in (["apt-get", "update", "-qq"], ["apt-get", "install", "-y", "-qq", "--no-install-recommends", *missing]):
        r = subprocess.run(argv, capture_output=True, text=True, env=env)
        if r.returncode != 0:
            return f"{' '.join(argv)} failed: {r.stderr[-500:]}"
    return None


def lockstep_ticks_held(run_dir):
    """The plant's lines of a lockstep run about ticks it held after its timeout."""
    with open(os.path.join(run_dir, "logs", "plant.log"), encoding="utf-8", errors="replace") as f:
        return [line.strip() for line in f if "commands after" in line]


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


def can_make_namespaces(probe):
    """Whether a network namespace can be made here (root, iproute2): `probe` made and removed."""
    made = subprocess.run(["ip", "netns", "add", probe], capture_output=True).returncode == 0
    if made:
        subprocess.run(["ip", "netns", "del", probe], capture_output=True)
    return made


def namespaces_required():
    """In CI (CI=true), as root with `ip` installed, the namespaces must work: a skip there would
    hide a broken set-up, so the tests run and fail instead."""
    return os.environ.get("CI") == "true" and os.geteuid() == 0 and shutil.which("ip") is not None


def needs_namespaces(can_make):
    """A test class's decorator: skipped where namespaces cannot be made, unless CI requires them
    (then its setUpClass calls require_namespaces, which fails)."""
    return unittest.skipUnless(can_make or namespaces_required(),
                               "network namespaces cannot be made here (needs root and iproute2)")


def require_namespaces(can_make, what):
    if not can_make:  # CI, root, ip: not a reason to skip
        raise AssertionError(f"CI=true, running as root with `ip` installed, yet `ip netns add` failed: {what} "
                             "must run here, not be skipped")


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
