#!/usr/bin/python3
"""Self-tests of tools/lint/check_layering.py and tools/lint/check_sizes.py: each checker runs on a
temporary tree with planted violations and must report every one of them (rule and line), and
must stay silent on a clean tree, so that the ctests layering_rules and size_limits can fail."""

import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

SOURCE_DIR = os.environ.get("FLOTILLA_SOURCE_DIR", os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..")))
LINT_DIR = os.path.join(SOURCE_DIR, "tools", "lint")
sys.path.insert(0, LINT_DIR)

import check_layering  # noqa: E402
import check_sizes  # noqa: E402


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(textwrap.dedent(text).lstrip("\n"))


def run_script(script, root):
    return subprocess.run([sys.executable, os.path.join(LINT_DIR, script), "--root", root],
                          capture_output=True, text=True, timeout=60)


CLEAN_LAYERING = {
    "model/dynamics.hpp": '#include <array>\n#include <Eigen/Core>\n#include "model/kinematics.hpp"\n'
                          '#include "common/fleet_capacity.hpp"\n',
    "model/kinematics.hpp": "#include <cmath>\n",
    "firmware/control/law.cpp": '#include "model/kinematics.hpp"\n#include "law.hpp"\n'
                                '// #include "harness/fault_table.hpp" (a comment is no include)\n'
                                '/* #include <fastdds/dds/domain/DomainParticipant.hpp> */\n',
    "firmware/control/law.hpp": "#include <vector>\n",
    "firmware/executive/step.cpp": '#include "firmware/control/law.hpp"\n#include "common/rt/mono_clock.hpp"\n',
    "firmware/app/harness_link.cpp": '#include "harness/fault_table.hpp"\n#include "common/config/scenario.hpp"\n',
    "firmware/app/vessel_main.cpp": '#include "common/config/scenario.hpp"\n#include <spdlog/spdlog.h>\n',
    "plant/simulation/plant.cpp": '#include "firmware/control/reference.hpp"\n#include "common/fleet_capacity.hpp"\n',
    "gateway/comms/gw.cpp": '#include "common/dds/topics.hpp"\n#include "flotilla.h"\n',
    "common/dds/topics.cpp": "#include <fastdds/dds/topic/Topic.hpp>\n",
    "common/config/loader.cpp": '#include <yaml-cpp/yaml.h>\n#include "firmware/control/law.hpp"\n'
                                '#include "firmware/app/vessel_config.hpp"\n#include "harness/fault_timeline.hpp"\n',
    "tests/unit/any_test.cpp": '#include "harness/fault_table.hpp"\n#include "plant/simulation/plant.hpp"\n',
}

# file -> (its text, the rule each of its lines 1.. must break)
PLANTED_LAYERING = {
    "model/bad.hpp": ('#include <array>\n#include <spdlog/spdlog.h>\n#include "firmware/control/law.hpp"\n',
                      {2: ["model-pure"], 3: ["model-pure"]}),
    "firmware/control/bad.cpp": ('#include "common/config/scenario.hpp"\n#include <fastrtps/types/TypesBase.h>\n'
                                 '#include "flotilla.h"\n#include "common/rt/latest_value.hpp"\n'
                                 '#include "harness/fault_table.hpp"\n',
                                 {1: ["control-forbidden", "slice-not-scenario"], 2: ["control-forbidden"], 3: ["control-forbidden"],
                                  4: ["control-pure"],
                                  5: ["control-forbidden", "firmware-harness-link-only", "harness-not-below"]}),
    "firmware/executive/bad.hpp": ('#include <yaml-cpp/yaml.h>\n#include "flotillaPubSubTypes.h"\n'
                                   '#include "common/results/run_recorder.hpp"\n#include <boost/optional.hpp>\n',
                                   {1: ["executive-forbidden"], 2: ["executive-forbidden"],
                                    3: ["executive-forbidden"], 4: ["executive-pure"]}),
    "firmware/comms/bad.cpp": ('#include "harness/fault_transport.hpp"\n', {1: ["firmware-harness-link-only"]}),
    "common/dds/bad.cpp": ('#include "common/config/scenario.hpp"\n#include "harness/fault_table.hpp"\n',
                           {1: ["dds-no-config-harness", "slice-not-scenario"],
                            2: ["dds-no-config-harness", "harness-not-below"]}),
    "common/config/bad.cpp": ('#include "common/dds/participant.hpp"\n#include <fastdds/dds/core/Entity.hpp>\n'
                              '#include "firmware/comms/vessel_comms.hpp"\n#include "harness/fault_table.hpp"\n',
                              {1: ["config-no-dds"], 2: ["config-no-dds"], 3: ["config-not-firmware-internals"],
                               4: ["config-harness-data-only"]}),
    "plant/bad.cpp": ('#include "firmware/executive/step.hpp"\n#include "gateway/comms/gw.hpp"\n',
                      {1: ["plant-gateway-no-firmware"], 2: ["plant-not-gateway"]}),
    "gateway/bad.cpp": ('#include "plant/simulation/plant.hpp"\n  #  include "firmware/control/law.hpp"\n',
                        {1: ["gateway-not-plant"], 2: ["plant-gateway-no-firmware"]}),
    "common/rt/bad.hpp": ('#include "harness/fault_table.hpp"\n', {1: ["harness-not-below"]}),
    "gateway/recording/bad.cpp": ('#include "common/config/scenario.hpp"\n', {1: ["slice-not-scenario"]}),
}


class Layering(unittest.TestCase):
    def test_a_clean_tree_has_no_violation_and_exits_0(self):
        with tempfile.TemporaryDirectory() as root:
            for rel, text in CLEAN_LAYERING.items():
                write(root, rel, text)
            self.assertEqual(check_layering.check_tree(root), [])
            result = run_script("check_layering.py", root)
            self.assertEqual(result.returncode, 0, result.stdout + result.stderr)

    def test_b_every_planted_violation_is_caught_with_its_rule_and_line(self):
        with tempfile.TemporaryDirectory() as root:
            for rel, text in CLEAN_LAYERING.items():
                write(root, rel, text)
            expected = set()
            for rel, (text, lines) in PLANTED_LAYERING.items():
                write(root, rel, text)
                expected |= {(rel, line, rule) for line, rules in lines.items() for rule in rules}
            found = {(v.path, v.line, v.rule) for v in check_layering.check_tree(root)}
            self.assertEqual(found, expected)
            result = run_script("check_layering.py", root)
            self.assertEqual(result.returncode, 1)
            self.assertIn('firmware/comms/bad.cpp:1: [firmware-harness-link-only]', result.stdout)
            self.assertIn('#include "harness/fault_transport.hpp"', result.stdout)

    def test_c_every_rule_of_the_table_is_exercised(self):
        planted = {rule for _, lines in PLANTED_LAYERING.values() for rules in lines.values() for rule in rules}
        self.assertEqual(planted, {r.name for r in check_layering.RULES})

    def test_d_a_sibling_include_resolves_to_its_folder(self):
        with tempfile.TemporaryDirectory() as root:
            write(root, "firmware/control/x.cpp", '#include "y.hpp"\n')
            write(root, "firmware/control/y.hpp", "\n")
            write(root, "model/m.cpp", '#include "n.hpp"\n')  # no such sibling: an unknown header
            found = {(v.path, v.rule) for v in check_layering.check_tree(root)}
            self.assertEqual(found, {("model/m.cpp", "model-pure")})


def cpp_function(name, body_lines, signature="void {name}(int a) noexcept"):
    body = "".join(f"  a += {k};\n" for k in range(body_lines))
    return signature.format(name=name) + " {\n" + body + "}\n"


class Sizes(unittest.TestCase):
    def plant_tree(self, root):
        # 60 lines each (signature + 58 + closing brace): at the limit, not over it.
        write(root, "firmware/ok.cpp", cpp_function("fits", 58) + cpp_function("Foo::bar", 58, "int {name}() const -> int"))
        lines = ["#include <array>", "namespace flotilla {", "class Holder {", " public:",
                 "  Holder() : a_{1}, b_(2), c_{{3}} {"]  # a constructor with brace initialisers
        lines += [f"    auto f{k} = [this]() {{ return a_ + {k}; }};" for k in range(59)]  # lambdas count: 61 lines
        lines += ["  }", "  int a_{0};", "  int b_ = 0;", "  std::array<int, 1> c_{};", "};", "}  // namespace flotilla"]
        write(root, "firmware/ctor.hpp", "\n".join(lines) + "\n")
        write(root, "firmware/long.cpp", cpp_function("too_long", 59) + "// a } in a comment\n"
              + 'const char* s = "{ not a brace";\n' + cpp_function("short_one", 3))
        write(root, "tools/long.py", "def fine():\n" + "    x = 1\n" * 59 + "\n\nclass K:\n    def method(self):\n"
              + "        y = 2\n" * 60 + "\n" + "z = 3\n" * 280)
        write(root, "tools/script", "#!/usr/bin/python3\n" + "x = 1\n" * 400)   # 401 lines, no extension
        write(root, "tools/fits.py", "x = 1\n" * 400)
        write(root, "gateway/big.cpp", "int x;\n" * 401)

    def test_a_offenders_are_caught_at_the_limits(self):
        with tempfile.TemporaryDirectory() as root:
            self.plant_tree(root)
            found = {(o.path, o.line, o.rule, o.text.split(":")[0]) for o in check_sizes.check_tree(root)}
            self.assertEqual(found, {
                ("firmware/ctor.hpp", 5, "function-lines", "Holder"),
                ("firmware/long.cpp", 1, "function-lines", "too_long"),
                ("tools/long.py", 64, "function-lines", "K.method"),
                ("tools/long.py", 1, "file-lines", "405 lines (limit 400)"),
                ("tools/script", 1, "file-lines", "401 lines (limit 400)"),
                ("gateway/big.cpp", 1, "file-lines", "401 lines (limit 400)"),
            })
            result = run_script("check_sizes.py", root)
            self.assertEqual(result.returncode, 1)
            self.assertIn("firmware/long.cpp:1: [function-lines] too_long: 61 lines (limit 60)", result.stdout)

    def test_b_readme_exceptions_with_a_reason_exempt_and_without_one_fail(self):
        with tempfile.TemporaryDirectory() as root:
            self.plant_tree(root)
            write(root, "firmware/README.md", """
                # firmware
                ## Size exceptions
                - `long.cpp:too_long`: one table, splitting it hides its order
                - `ctor.hpp:Holder`
                ## Other
                - `big.cpp`: not under the heading, so no exception
                """)
            write(root, "tools/README.md", "## Size exceptions\n- `tools/long.py` - generated tables\n"
                  "- script: the command, split by its owner\n- long.py:K.method: reason here\n")
            write(root, "README.md", "## Size exceptions\n- `gateway/big.cpp`: the root README does not count\n")
            found = {(o.path, o.line, o.rule) for o in check_sizes.check_tree(root)}
            self.assertEqual(found, {
                ("firmware/ctor.hpp", 5, "function-lines"),          # listed without a reason: still counted
                ("firmware/README.md", 4, "exception-without-reason"),
                ("gateway/big.cpp", 1, "file-lines"),
            })

    def test_c_a_clean_tree_exits_0(self):
        with tempfile.TemporaryDirectory() as root:
            write(root, "firmware/ok.cpp", cpp_function("fits", 58))
            write(root, "tools/fits.py", "x = 1\n" * 400)
            result = run_script("check_sizes.py", root)
            self.assertEqual(result.returncode, 0, result.stdout + result.stderr)

    def test_d_the_cpp_scan_names_functions_and_skips_classes_and_initialisers(self):
        text = textwrap.dedent("""
            namespace a { namespace {
            struct S { int v{1}; int get() const noexcept { return v; } };
            }  // namespace
            enum class E : int { kA, kB };
            const int table[] = {1, 2, 3};
            bool operator==(const S& x, const S& y) { return x.get() == y.get(); }
            auto S2::call() -> int { return [] { return 1; }(); }
            TEST(Suite, Name) {
              if (true) { }
            }
            extern "C" { int c_fn(void) { return 0; } }
            }
            """)
        names = [(f.name, f.first, f.last) for f in check_sizes.cpp_functions(text)]
        self.assertEqual(names, [("get", 3, 3), ("operator==", 7, 7), ("S2::call", 8, 8),
                                 ("TEST(Suite, Name)", 9, 11), ("c_fn", 12, 12)])


if __name__ == "__main__":
    unittest.main(verbosity=2)
