#!/usr/bin/python3
"""Include-graph layering check of Flotilla's C++ sources (python3 standard library only).

Scans every `#include "..."` and `#include <...>` of the C++ files under the source tree (build
folders, runs/ and hidden folders left out), classifies what each one names (a project file by its
path from the root, or one of the external groups below), and checks the RULES table. Prints each
violation as `file:line: [rule] what it breaks: #include ...` and exits 1 when there is any, 0
when none, 2 on a usage error.

    tools/lint/check_layering.py [--root DIR] [--list-rules]

The layers are /work/shared/design/architecture.md's "Layers and what each may use"; each folder's
README.md has a "Layering" paragraph saying the same in words. Self-test: tests/system/lint_test.py.
"""

import argparse
import fnmatch
import os
import re
import sys
from collections import namedtuple

CAPACITY = "common/fleet_capacity.hpp"  # pure constexpr capacities: every layer may include it
CPP_EXTENSIONS = (".cpp", ".hpp", ".h", ".cc", ".cxx", ".hh", ".ipp", ".inl")
SKIP_DIRS = ("build", "runs", "__pycache__", "node_modules")
TOP_DIRS = ("model", "firmware", "common", "harness", "plant", "gateway", "tools", "tests", "idl", "docs", "configs")
GENERATED_IDL = ("flotilla.h", "flotillaPubSubTypes.h", "flotillaTypeObject.h", "flotillaCdrAux.hpp")

# External groups an include can fall into (a target written <group>).
EXTERNAL_PREFIXES = (
    ("Eigen/", "<eigen>"), ("unsupported/Eigen/", "<eigen>"),
    ("fastdds/", "<fastdds>"), ("fastrtps/", "<fastdds>"), ("fastcdr/", "<fastdds>"),
    ("yaml-cpp/", "<yaml-cpp>"), ("spdlog/", "<spdlog>"), ("fmt/", "<spdlog>"),
    ("gtest/", "<gtest>"), ("gmock/", "<gtest>"), ("benchmark/", "<benchmark>"), ("boost/", "<boost>"),
)
CXX_STANDARD_HEADERS = frozenset("""
algorithm any array atomic barrier bit bitset cassert cctype cerrno cfenv cfloat charconv chrono cinttypes
climits clocale cmath codecvt compare complex concepts condition_variable coroutine csetjmp csignal cstdarg
cstddef cstdint cstdio cstdlib cstring ctime cuchar cwchar cwctype deque exception execution expected
filesystem format forward_list fstream functional future initializer_list iomanip ios iosfwd iostream
istream iterator latch limits list locale map memory memory_resource mutex new numbers numeric optional
ostream queue random ranges ratio regex scoped_allocator semaphore set shared_mutex source_location span
sstream stack stdexcept stop_token streambuf string string_view system_error thread tuple type_traits
typeindex typeinfo unordered_map unordered_set utility valarray variant vector version
""".split())

# What the pure layers may never include (architecture.md: no transport, config, logging, harness).
PURE_FORBIDDEN = ("common/config/", "common/dds/", "common/results/", "harness/", "plant/", "gateway/",
                  "tools/", "<fastdds>", "<yaml-cpp>", "<spdlog>", "<idl>")

# The rules. kind "deny": a source under `sources` (but not in `except_sources`) must not include
# a target matching `targets` (a path prefix, an exact path, or an external <group>) unless it
# matches `except_targets`. kind "allow": it may include only what matches `targets`; an allow rule
# is a fallback, reported only for includes that no deny rule flagged.
Rule = namedtuple("Rule", "name kind sources except_sources targets except_targets text")
RULES = (
    Rule("model-pure", "allow", ("model/",), (),
         ("<std>", "<eigen>", "model/", CAPACITY), (),
         "model/ may include only the standard library, Eigen, model/ and " + CAPACITY),
    Rule("control-forbidden", "deny", ("firmware/control/",), (), PURE_FORBIDDEN, (),
         "firmware/control/ (pure law) must not include config, DDS, results, harness, plant, gateway, "
         "tools, Fast DDS, yaml-cpp, spdlog or generated IDL"),
    Rule("control-pure", "allow", ("firmware/control/",), (),
         ("<std>", "<eigen>", "model/", "firmware/control/", CAPACITY), (),
         "firmware/control/ may include only the standard library, Eigen, model/, firmware/control/ and "
         + CAPACITY),
    Rule("executive-forbidden", "deny", ("firmware/executive/",), (), PURE_FORBIDDEN, (),
         "firmware/executive/ must not include config, DDS, results, harness, plant, gateway, tools, "
         "Fast DDS, yaml-cpp, spdlog or generated IDL"),
    Rule("executive-pure", "allow", ("firmware/executive/",), (),
         ("<std>", "<eigen>", "model/", "firmware/control/", "firmware/executive/", "common/rt/", CAPACITY), (),
         "firmware/executive/ may include only the standard library, Eigen, model/, firmware/control/, "
         "firmware/executive/, common/rt/ and " + CAPACITY),
    Rule("firmware-harness-link-only", "deny", ("firmware/",), ("firmware/app/harness_link.cpp",),
         ("harness/",), (),
         "firmware/ reaches harness/ only from firmware/app/harness_link.cpp "
         "(the vessel side uses firmware/comms/vessel_harness.hpp)"),
    Rule("dds-no-config-harness", "deny", ("common/dds/",), (), ("common/config/", "harness/"), (),
         "common/dds/ must not include common/config/ or harness/"),
    Rule("config-no-dds", "deny", ("common/config/",), (), ("common/dds/", "<fastdds>", "<idl>"), (),
         "common/config/ must not include common/dds/, Fast DDS or the generated IDL (which needs Fast CDR)"),
    Rule("plant-gateway-no-firmware", "deny", ("plant/", "gateway/"), (),
         ("firmware/",), ("firmware/control/reference.hpp",),
         "plant/ and gateway/ must not include firmware/ (except firmware/control/reference.hpp and "
         + CAPACITY + ")"),
    Rule("plant-not-gateway", "deny", ("plant/",), (), ("gateway/",), (), "plant/ must not include gateway/"),
    Rule("gateway-not-plant", "deny", ("gateway/",), (), ("plant/",), (), "gateway/ must not include plant/"),
    # Not in the brief's minimum: the architecture's "each process is handed its own slice of the
    # scenario, never the whole scenario", and the vessel's code below common/config.
    Rule("slice-not-scenario", "deny", ("firmware/", "plant/", "gateway/", "common/results/", "common/dds/",
                                        "common/rt/"), ("*/app/*",),
         ("common/config/",), (),
         "only a process's app (*/app/) includes common/config/; the libraries below it take their slice"),
    # The configuration builds each process's slice, so it knows the structs it fills (the law's
    # and the executive's configuration, the vessel's slice), not the firmware's workings.
    Rule("config-not-firmware-internals", "deny", ("common/config/",), (),
         ("firmware/comms/", "firmware/storage/", "firmware/app/", "firmware/executive/control_loop.hpp"),
         ("firmware/app/vessel_config.hpp",),
         "common/config/ may include only the firmware's configuration structs, not its comms, storage, "
         "loop or app"),
    Rule("harness-not-below", "deny", ("common/dds/", "common/rt/", "common/results/", "model/",
                                       "firmware/control/", "firmware/executive/"), (),
         ("harness/",), (),
         "harness/ must not be included by common/dds, common/rt, common/results, model/, "
         "firmware/control/ or firmware/executive/"),
    Rule("config-harness-data-only", "deny", ("common/config/",), (), ("harness/",), ("harness/fault_timeline.hpp",),
         "common/config/ may include of harness/ only the fault timeline it fills (harness/fault_timeline.hpp)"),
)

Include = namedtuple("Include", "line spelled target")
Violation = namedtuple("Violation", "path line rule text spelled")

INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def strip_comments(text):
    """The text with // and /* */ comments blanked (newlines kept, so line numbers hold) and
    string and character literals left as they are."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if c == "/" and text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif c == "/" and text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(text[i:j + 1])
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def classify_external(name):
    for prefix, group in EXTERNAL_PREFIXES:
        if name.startswith(prefix):
            return group
    if os.path.basename(name) in GENERATED_IDL:
        return "<idl>"
    if name in CXX_STANDARD_HEADERS:
        return "<std>"
    if name.endswith(".h") or name.startswith(("sys/", "linux/", "arpa/", "netinet/", "net/")):
        return "<system>"
    return "<other>"


def resolve(root, source_rel, bracket, name):
    """The target of an include: a project path relative to root, or an external <group>."""
    name = name.strip()
    if bracket == '"':
        first = name.split("/", 1)[0]
        if first in TOP_DIRS and "/" in name:
            return os.path.normpath(name)
        sibling = os.path.normpath(os.path.join(os.path.dirname(source_rel), name))
        if not sibling.startswith("..") and os.path.isfile(os.path.join(root, sibling)):
            return sibling
    return classify_external(name)


def includes_of(root, rel):
    with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
        text = strip_comments(f.read())
    found = []
    for number, line in enumerate(text.split("\n"), start=1):
        m = INCLUDE_RE.match(line)
        if m:
            bracket, name = m.group(1), m.group(2)
            spelled = f'"{name}"' if bracket == '"' else f"<{name}>"
            found.append(Include(number, spelled, resolve(root, rel, bracket, name)))
    return found


def source_files(root):
    for directory, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d not in SKIP_DIRS
                         and not d.startswith("build-") and not d.startswith("build_"))
        for name in sorted(files):
            if name.endswith(CPP_EXTENSIONS):
                yield os.path.relpath(os.path.join(directory, name), root).replace(os.sep, "/")


def matches(target, patterns):
    """True if target is one of patterns: an external <group>, a folder prefix ending in /, an
    exact path, or an fnmatch pattern with *."""
    for p in patterns:
        if "*" in p and fnmatch.fnmatchcase(target, p):
            return True
        if p.startswith("<") and target == p:
            return True
        if p.endswith("/") and target.startswith(p):
            return True
        if target == p:
            return True
    return False


def applies(rule, rel):
    return matches(rel, rule.sources) and not matches(rel, rule.except_sources)


def check_include(rel, inc):
    """The violations of one include: every deny rule it breaks, else the first allow rule."""
    denied = [r for r in RULES if r.kind == "deny" and applies(r, rel)
              and matches(inc.target, r.targets) and not matches(inc.target, r.except_targets)]
    if denied:
        return denied
    for r in RULES:
        if r.kind == "allow" and applies(r, rel) and not matches(inc.target, r.targets):
            return [r]
    return []


def check_tree(root):
    violations = []
    for rel in source_files(root):
        for inc in includes_of(root, rel):
            for rule in check_include(rel, inc):
                violations.append(Violation(rel, inc.line, rule.name, rule.text, inc.spelled))
    return violations


def format_violation(v):
    return f"{v.path}:{v.line}: [{v.rule}] {v.text}: #include {v.spelled}"


def default_root():
    return os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def main(argv=None):
    parser = argparse.ArgumentParser(description="Flotilla's include-graph layering check")
    parser.add_argument("--root", default=default_root(), help="the source tree (default: this script's ../..)")
    parser.add_argument("--list-rules", action="store_true", help="print the rules table and exit")
    args = parser.parse_args(argv)
    if args.list_rules:
        for r in RULES:
            print(f"{r.name:28} {r.kind:5} {r.text}")
        return 0
    if not os.path.isdir(args.root):
        print(f"check_layering: {args.root} is not a folder", file=sys.stderr)
        return 2
    violations = check_tree(args.root)
    for v in violations:
        print(format_violation(v))
    files = sum(1 for _ in source_files(args.root))
    if violations:
        print(f"check_layering: {len(violations)} violation(s) in {len({v.path for v in violations})} of {files} "
              f"C++ files", file=sys.stderr)
        return 1
    print(f"check_layering: {files} C++ files, no violation", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
