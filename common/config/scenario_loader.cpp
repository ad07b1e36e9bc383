// The top of the loader: reads the file, applies the overrides, then the sections in file order
// (section_readers.hpp, one translation unit per group of sections), and turns a refusal into the
// one-line ConfigError. The typed readers and the overrides are in yaml_reader.hpp.
#include "common/config/scenario_loader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "common/config/section_readers.hpp"
#include "common/config/yaml_reader.hpp"

namespace flotilla {

using namespace scenario_yaml;  // the loader's own readers (private to this target), in this file only

namespace {

std::string read_name(const Field& field) {
  const std::string expected = "1 to 64 characters of letters, digits, '-', '_' and '.'";
  const std::string name = field.text(expected);
  const bool ok = !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_' || c == '.';
  });
  if (!ok) fail(field.path(), "found " + quoted(name), expected);
  return name;
}

Scenario read_scenario(const YAML::Node& root, const std::string& path) {
  const Section top(Field(root, ""), {"name", "duration_s", "output", "vessel_model", "disturbance",
                                      "reference", "vessels", "formation_changes", "controller", "firmware", "plant",
                                      "fleet", "shore", "faults", "checks"});
  Scenario scenario;
  scenario.source_path = path;
  scenario.name = read_name(top["name"]);
  scenario.duration_s = top["duration_s"].number(positive(86400.0));
  const Section output(top["output"], {"sample_period_s"});
  scenario.sample_period_s = output["sample_period_s"].number(positive(scenario.duration_s));
  scenario.vessel_model = read_vessel_model(top["vessel_model"]);
  scenario.disturbance = read_disturbance(top["disturbance"]);
  scenario.reference = read_reference(top["reference"]);
  scenario.vessels = read_vessels(top["vessels"]);
  const ControllerSection controller =
      read_controller(top["controller"], scenario.vessels, scenario.duration_s);
  scenario.controller = controller.config;
  scenario.theta_hat_initial = controller.theta_hat_start == ThetaHatStart::kModel
                                   ? parameter_vector(scenario.vessel_model)
                                   : ParameterVector::Zero();
  scenario.firmware = read_firmware(top["firmware"], scenario.controller);
  scenario.controller.virtual_speed_limit = scenario.firmware.controller.virtual_speed_limit;
  scenario.plant = read_plant(top["plant"], scenario.firmware.control_rate_hz);
  scenario.firmware.controller.output_limits = scenario.plant.actuators;  // the firmware knows its thrusters
  scenario.formation = read_formation(top, scenario.vessels, scenario.duration_s);
  if (top.has("fleet")) scenario.fleet = read_fleet(top["fleet"], scenario.firmware.control_rate_hz, scenario.vessels.size());
  scenario.shore = read_shore(top["shore"], top["vessels"]);
  if (top.has("faults")) scenario.faults = read_faults(top["faults"], scenario.duration_s, scenario.vessels.size());
  if (scenario.fleet.network == "namespaces") require_namespace_faults(top["faults"], scenario.faults);
  if (top.has("checks")) read_checks(top["checks"], scenario.vessels.size(), scenario);
  return scenario;
}

bool read_file(const std::string& path, std::string& text, std::string& why) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    why = "no such file";
    return false;
  }
  if (!std::filesystem::is_regular_file(status)) {
    why = "not a regular file";
    return false;
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    why = "cannot open it";
    return false;
  }
  std::ostringstream content;
  content << file.rdbuf();
  if (file.bad()) {
    why = "cannot read it";
    return false;
  }
  text = content.str();
  return true;
}

std::string mark_text(const YAML::Mark& mark) {
  if (mark.is_null()) return "";
  return ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

}  // namespace

std::variant<Scenario, ConfigError> load_scenario(const std::string& path,
                                                  const std::vector<std::string>& overrides) {
  std::vector<Override> applied;
  try {
    std::string text;
    std::string why;
    if (!read_file(path, text, why)) {
      return ConfigError{path + ": " + why + "; allowed: a readable YAML scenario file"};
    }
    YAML::Node root;
    try {
      root.reset(YAML::Load(text));
    } catch (const YAML::ParserException& e) {
      throw LocatedFailure{mark_text(e.mark) + ": YAML syntax error: " + e.msg};
    }
    if (!root.IsMap()) {
      fail("", "found " + describe(root),
           "a map with keys name, duration_s, output, vessel_model, disturbance, reference, vessels, "
           "controller, "
           "firmware, plant, checks");
    }
    for (const std::string& text_of_override : overrides) {
      applied.push_back(parse_override(text_of_override));
      apply_override(root, applied.back());
    }
    return read_scenario(root, path);
  } catch (const Failure& f) {
    return ConfigError{path + ": " + key_with_origin(f.key, applied) + ": " + f.problem +
                       "; allowed: " + f.allowed};
  } catch (const LocatedFailure& f) {
    return ConfigError{path + f.message};
  } catch (const YAML::Exception& e) {
    return ConfigError{path + mark_text(e.mark) + ": YAML error: " + e.msg};
  } catch (const std::exception& e) {
    return ConfigError{path + ": cannot load the scenario: " + e.what()};
  }
}

}  // namespace flotilla
