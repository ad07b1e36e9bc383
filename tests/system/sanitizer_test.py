"""The unit tests under UndefinedBehaviorSanitizer and AddressSanitizer: every GoogleTest program of
tests/unit (one per tests/unit/<name>_test.cpp) built with -DFLOTILLA_SANITIZE=ON in build-sanitize/
(next to this build) and run once, all its cases in one process, two programs at a time. Any
sanitizer report fails the test: the first one aborts its program (-fno-sanitize-recover=all,
halt_on_error=1) with exit status 1; ASan's reports of every process, a program a test starts
included, go to this test's folder (log_path), so that one from a child whose exit status a test
ignores is seen too; UBSan's go to stderr (GCC's libubsan ignores log_path next to ASan), which the
test reads. A planted signed overflow and heap overflow, built with the same flags, show that it
can fail."""
import concurrent.futures
import glob
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import SOURCE_DIR  # noqa: E402

BIN_DIR = os.environ.get("FLOTILLA_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin"))
SANITIZE_BUILD = os.path.abspath(os.environ.get(
    "FLOTILLA_SANITIZE_BUILD", os.path.join(os.path.dirname(BIN_DIR.rstrip("/")), "..", "build-sanitize")))
WORK = tempfile.mkdtemp(prefix="flotilla-sanitize-")
REPORTS = os.path.join(WORK, "report")  # each reporting process writes report.<pid>
SANITIZE_FLAGS = ("-fsanitize=undefined,address", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer")
PROGRAM_TIMEOUT_S = 600
# -O0 -g1: compiling under both sanitizers at -O2 -g takes 3.6 times as long (scenario_loader_test.cpp:
# 56 s of CPU against 15.6 s), and CI has two cores; line tables are enough for the reports' file:line;
# NDEBUG as in the normal build, so that the programs check what they check there.
BUILD_FLAGS = "-O0 -g1 -DNDEBUG"
# detect_leaks=1: Fast DDS's singletons are still reachable at exit, so LeakSanitizer does not
# report them (none over every unit program, the fault transport's two participants included).
ASAN_OPTIONS = f"detect_leaks=1:halt_on_error=1:check_initialization_order=1:strict_init_order=1:log_path={REPORTS}"
# Fast DDS 2.9.1 deletes its statistics writer's implementation (88 bytes, allocated in
# StatisticsWriterImpl's constructor) through a 56-byte type in ~RTPSWriter, inside libfastrtps,
# when a participant with a writer is deleted: ASan's new-delete-type-mismatch, not ours and not
# fixable here. Programs that load libfastrtps run with that one check off; every other stays on.
FAST_DDS_ASAN_OPTIONS = ASAN_OPTIONS + ":new_delete_type_mismatch=0"
UBSAN_OPTIONS = "print_stacktrace=1:halt_on_error=1"
SANITIZER_LINE = re.compile(r"runtime error:|ERROR: (Address|Leak|UndefinedBehavior)Sanitizer|SUMMARY: \w+Sanitizer")
PLANTED = r"""
#include <climits>
#include <cstdio>
#include <cstring>
#include <memory>
int add_one(int x) { return x + 1; }
int main(int argc, char** argv) {
  volatile int big = INT_MAX;
  if (std::strcmp(argv[argc - 1], "overflow") == 0) std::printf("%d\n", add_one(big));
  std::unique_ptr<int[]> a(new int[4]);
  volatile int i = 4;
  if (std::strcmp(argv[argc - 1], "heap") == 0) std::printf("%d\n", a[i]);
  return 0;
}
"""


def sanitizer_env(asan_options=ASAN_OPTIONS):
    return dict(os.environ, ASAN_OPTIONS=asan_options, UBSAN_OPTIONS=UBSAN_OPTIONS)


# Unit programs that start a Fast DDS program of the build as a child (which inherits their options).
STARTS_FAST_DDS_PROGRAMS = {"gateway_cli_test"}


def loads_fast_dds(binary):
    if os.path.basename(binary) in STARTS_FAST_DDS_PROGRAMS:
        return True
    needed = subprocess.run(["readelf", "-d", binary], capture_output=True, text=True, check=True).stdout
    return "libfastrtps" in needed


def unit_programs():
    """The GoogleTest programs of tests/unit: one per <name>_test.cpp, the target named <name>_test."""
    return sorted(os.path.basename(p)[:-len(".cpp")] for p in glob.glob(os.path.join(SOURCE_DIR, "tests", "unit", "*_test.cpp")))


def reports():
    """Every sanitizer report written so far: {file name: its text}."""
    found = {}
    for path in sorted(glob.glob(REPORTS + ".*")):
        with open(path, errors="replace") as f:
            found[os.path.basename(path)] = f.read()
    return found


def run_program(name):
    """Runs one unit program from its build folder (as ctest would); returns (name, result, seconds)."""
    binary = os.path.join(SANITIZE_BUILD, "tests", name)
    start = time.monotonic()
    options = FAST_DDS_ASAN_OPTIONS if loads_fast_dds(binary) else ASAN_OPTIONS
    r = subprocess.run([binary, "--gtest_brief=1"], cwd=os.path.dirname(binary), capture_output=True, text=True,
                       env=sanitizer_env(options), timeout=PROGRAM_TIMEOUT_S)
    return name, r, time.monotonic() - start


class SanitizedUnitTests(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.seconds = {}
        start = time.monotonic()
        configure = subprocess.run(["nice", "-n", "10", "cmake", "-S", SOURCE_DIR, "-B", SANITIZE_BUILD,
                                    "-DFLOTILLA_SANITIZE=ON", "-DFLOTILLA_BUILD_BENCHMARKS=OFF",
                                    "-DCMAKE_BUILD_TYPE=RelWithDebInfo", f"-DCMAKE_CXX_FLAGS_RELWITHDEBINFO={BUILD_FLAGS}"],
                                   capture_output=True, text=True)
        assert configure.returncode == 0, support.describe(configure)
        cls.seconds["configure"] = time.monotonic() - start
        help_out = subprocess.run(["cmake", "--build", SANITIZE_BUILD, "--target", "help"],
                                  capture_output=True, text=True, check=True).stdout
        cls.targets = set(re.findall(r"^\.\.\. (\S+)", help_out, re.M)) | set(re.findall(r"^(\S+): ", help_out, re.M))
        cls.programs = unit_programs()
        missing = [p for p in cls.programs if p not in cls.targets]
        assert not missing, f"tests/unit files with no target of their name: {missing}"
        start = time.monotonic()
        # flotilla_unit_tests (tests/CMakeLists.txt): every unit program, in one graph. The build runs
        # the programs too (gtest_discover_tests lists their cases): sanitized runs, reports kept.
        built = subprocess.run(["nice", "-n", "10", "cmake", "--build", SANITIZE_BUILD, "-j2", "--target",
                                "flotilla_unit_tests"],
                               capture_output=True, text=True, env=sanitizer_env(FAST_DDS_ASAN_OPTIONS))
        assert built.returncode == 0, support.describe(built) + f"\n--- reports\n{reports()}"
        cls.seconds["build"] = time.monotonic() - start

    @classmethod
    def tearDownClass(cls):
        times = ", ".join(f"{k} {v:.0f} s" for k, v in cls.seconds.items())
        print(f"\n  sanitized unit tests: {len(cls.programs)} programs; {times}", file=sys.stderr)

    def test_a_every_unit_program_passes_with_no_sanitizer_report(self):
        start = time.monotonic()
        failed = []
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            for name, r, seconds in pool.map(run_program, self.programs):
                passed = re.search(r"\[  PASSED  \] (\d+) test", r.stdout)
                reported = [line for line in (r.stdout + r.stderr).splitlines() if SANITIZER_LINE.search(line)]
                if r.returncode != 0 or reported or not passed or int(passed.group(1)) == 0:
                    failed.append(f"{name} ({seconds:.0f} s): {reported[:5]} {support.describe(r)}")
        self.seconds["run"] = time.monotonic() - start
        found = reports()
        self.assertEqual(found, {}, "sanitizer reports:\n" + "\n".join(f"--- {k}\n{v}" for k, v in found.items()))
        self.assertEqual(failed, [], "\n".join(failed))

    def test_b_the_programs_are_built_with_both_sanitizers(self):
        with open(os.path.join(SANITIZE_BUILD, "compile_commands.json")) as f:
            commands = json.load(f)
        unit = [c for c in commands if os.path.sep + os.path.join("tests", "unit") + os.path.sep in c["file"]]
        self.assertGreaterEqual(len(unit), len(self.programs))
        for c in unit:
            args = shlex.split(c["command"])
            self.assertTrue(all(flag in args for flag in SANITIZE_FLAGS), f"{c['file']}: {c['command']}")
        needed = subprocess.run(["readelf", "-d", os.path.join(SANITIZE_BUILD, "tests", "sample_validation_test")],
                                capture_output=True, text=True, check=True).stdout
        self.assertIn("libasan", needed)
        self.assertIn("libubsan", needed)

    def test_c_a_planted_overflow_is_reported_and_fails(self):
        source = os.path.join(WORK, "planted.cpp")
        with open(source, "w") as f:
            f.write(PLANTED)
        binary = os.path.join(WORK, "planted")
        subprocess.run(["c++", "-std=c++17", "-g", "-O1", *SANITIZE_FLAGS, source, "-o", binary], check=True)
        planted_reports = os.path.join(WORK, "planted-report")
        env = sanitizer_env(ASAN_OPTIONS.replace(REPORTS, planted_reports))
        for arg, message in (("none", None), ("overflow", "signed integer overflow"),
                             ("heap", "heap-buffer-overflow")):
            for old in glob.glob(planted_reports + ".*"):
                os.remove(old)
            r = subprocess.run([binary, arg], capture_output=True, text=True, env=env, timeout=60)
            written = r.stderr
            for path in glob.glob(planted_reports + ".*"):
                with open(path, errors="replace") as f:
                    written += f.read()
            if message is None:
                self.assertEqual((r.returncode, written), (0, ""), support.describe(r))
            else:
                self.assertEqual(r.returncode, 1, support.describe(r))
                self.assertIn(message, written)
                self.assertTrue(SANITIZER_LINE.search(written), written)


if __name__ == "__main__":
    support.main(WORK)
