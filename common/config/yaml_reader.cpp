#include "common/config/yaml_reader.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <iterator>
#include <limits>
#include <system_error>

namespace flotilla::scenario_yaml {
namespace {

// A YAML scalar as a double: decimal or exponent notation, YAML's .inf / .nan. Locale-free.
struct ParsedNumber {
  bool ok = false;
  double value = 0.0;
  bool too_large = false;  // beyond the range of a double, e.g. 1e400
};

ParsedNumber parse_number(std::string text) {
  std::string lower;
  std::transform(text.begin(), text.end(), std::back_inserter(lower),
                 [](char c) { return static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c); });
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (lower == ".inf" || lower == "+.inf") return {true, kInf};
  if (lower == "-.inf") return {true, -kInf};
  if (lower == ".nan") return {true, std::numeric_limits<double>::quiet_NaN()};
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  if (text.empty() || text[0] == '+') return {};
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value, std::chars_format::general);
  if (result.ptr != end) return {};
  if (result.ec == std::errc::result_out_of_range) {
    const std::size_t e = text.find_first_of("eE");
    const bool underflow = e != std::string::npos && e + 1 < text.size() && text[e + 1] == '-';
    if (underflow) return {true, 0.0};  // e.g. 1e-400: zero to double precision
    return {true, text[0] == '-' ? -kInf : kInf, true};
  }
  if (result.ec != std::errc()) return {};
  return {true, value};
}

}  // namespace

[[noreturn]] void fail(std::string key, std::string problem, std::string allowed) {
  throw Failure{key.empty() ? std::string("(top level)") : std::move(key), std::move(problem),
                std::move(allowed)};
}

// Shortest text that reads back as the same double, with a compact exponent: 1e+06 -> 1e6.
std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), result.ptr);
  const std::size_t e = text.find('e');
  if (e == std::string::npos) return text;
  std::string exponent = text.substr(e + 1);
  std::string sign;
  if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
    if (exponent[0] == '-') sign = "-";
    exponent.erase(0, 1);
  }
  exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
  return text.substr(0, e) + "e" + sign + exponent;
}

// A derived value (a sum, a ratio, a distance) to 10 significant digits: -6.2, not -6.199999999999999.
std::string format_rounded(double value) {
  if (!std::isfinite(value)) return format_number(value);
  std::array<char, 64> buffer{};
  const auto result =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::general, 10);
  double rounded = value;
  std::from_chars(buffer.data(), result.ptr, rounded);
  return format_number(rounded);
}

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& word : words) out += (out.empty() ? "" : ", ") + word;
  return out;
}

std::string quoted(const std::string& text) {
  constexpr std::size_t kMaxShown = 40;
  return "'" + (text.size() > kMaxShown ? text.substr(0, kMaxShown) + "..." : text) + "'";
}

bool is_quoted_scalar(const YAML::Node& node) { return node.Tag() == "!"; }

// What a node is, for "found ..." messages.
std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return (is_quoted_scalar(node) ? "the quoted string " : "") + quoted(node.Scalar());
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size()) + (node.size() == 1 ? " item" : " items");
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

// ---------------------------------------------------------------------------------------------
// Field.

double Field::number(const Range& range) const {
  const std::string expected = "a number in " + range.text();
  require(expected);
  if (!node_.IsScalar() || is_quoted_scalar(node_)) fail(path_, "found " + describe(node_), expected);
  const ParsedNumber parsed = parse_number(node_.Scalar());
  if (!parsed.ok) fail(path_, "found " + quoted(node_.Scalar()) + ", not a number", expected);
  if (parsed.too_large)
    fail(path_, "found " + quoted(node_.Scalar()) + ", beyond the range of a double", expected);
  if (!std::isfinite(parsed.value))
    fail(path_, "found the non-finite number " + quoted(node_.Scalar()), expected);
  if (!range.contains(parsed.value))
    fail(path_, format_number(parsed.value) + " is out of range", range.text());
  return parsed.value;
}

bool Field::boolean() const {
  const std::string expected = "true or false";
  require(expected);
  if (node_.IsScalar() && !is_quoted_scalar(node_)) {
    const std::string& s = node_.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  fail(path_, "found " + describe(node_), expected);
}

std::string Field::text(const std::string& expected) const {
  require(expected);
  if (!node_.IsScalar()) fail(path_, "found " + describe(node_), expected);
  return node_.Scalar();
}

std::vector<Field> Field::items(std::size_t min_count, std::size_t max_count, const std::string& expected) const {
  require(expected);
  if (!node_.IsSequence() || node_.size() < min_count || node_.size() > max_count) {
    fail(path_, "found " + describe(node_), expected);
  }
  std::vector<Field> out;
  for (std::size_t k = 0; k < node_.size(); ++k)
    out.emplace_back(node_[k], path_ + "[" + std::to_string(k) + "]");
  return out;
}

void Field::require(const std::string& expected) const {
  if (!present_) fail(path_, "missing required key", expected);
}

// ---------------------------------------------------------------------------------------------
// Section.

Section::Section(const Field& field, std::vector<std::string> keys) : path_(field.path()), keys_(std::move(keys)) {
  const std::string expected = "a map with keys " + join(keys_);
  if (!field.present()) fail(path_, "missing required key", expected);
  if (!field.node().IsMap()) fail(path_, "found " + describe(field.node()), expected);
  for (auto it = field.node().begin(); it != field.node().end(); ++it) {
    if (!it->first.IsScalar())
      fail(path_, "found a key that is " + describe(it->first), "keys " + join(keys_));
    const std::string key = it->first.Scalar();
    if (std::find(keys_.begin(), keys_.end(), key) == keys_.end()) {
      fail(child_path(key), "unknown key", join(keys_));
    }
    const bool duplicate = std::any_of(entries_.begin(), entries_.end(),
                                       [&](const auto& entry) { return entry.first == key; });
    if (duplicate) fail(child_path(key), "the key appears twice", "each key once");
    entries_.emplace_back(key, it->second);
  }
}

Field Section::operator[](const std::string& key) const {
  for (const auto& entry : entries_) {
    if (entry.first == key) return Field(entry.second, child_path(key));
  }
  return Field::absent(child_path(key));
}

void Section::restrict_to(const std::vector<std::string>& keys, const std::string& reason) const {
  for (const auto& entry : entries_) {
    if (std::find(keys.begin(), keys.end(), entry.first) == keys.end()) {
      fail(child_path(entry.first), "not used " + reason, join(keys));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Helpers of the section readers.

double optional_number(const Section& section, const std::string& key, const Range& range, double fallback) {
  return section.has(key) ? section[key].number(range) : fallback;
}

double number_as(const Field& field, const Range& range, const std::string& allowed) {
  try {
    return field.number(range);
  } catch (Failure& failure) {
    failure.allowed = allowed;
    throw;
  }
}

// ---------------------------------------------------------------------------------------------
// Overrides: "dotted.key=yaml_value", applied onto the document before validation.

namespace {

constexpr const char* kOverrideForm =
    "dotted.key=yaml_value, e.g. firmware.control_rate_hz=50, "
    "controller.k1_per_s=[5,5,5] or vessels[0].offset_m=[3,2]";

std::string override_key(const std::string& text) { return "override '" + text + "'"; }  // quoted in full

bool is_key_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

}  // namespace

Override parse_override(const std::string& text) {
  const std::string key = override_key(text);
  const std::size_t equals = text.find('=');
  if (equals == std::string::npos) fail(key, "no '=' in it", kOverrideForm);
  Override out;
  out.text = text;
  const std::string dotted = text.substr(0, equals);
  std::size_t pos = 0;
  while (true) {
    PathStep step;
    while (pos < dotted.size() && is_key_char(dotted[pos])) step.key += dotted[pos++];
    if (step.key.empty()) fail(key, quoted(dotted) + " is not a dotted key", kOverrideForm);
    out.path += (out.path.empty() ? "" : ".") + step.key;
    while (pos < dotted.size() && dotted[pos] == '[') {
      const std::size_t close = dotted.find(']', pos);
      const std::string digits = close == std::string::npos ? "" : dotted.substr(pos + 1, close - pos - 1);
      if (digits.empty() || digits.size() > 6 ||
          !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        fail(key, quoted(dotted) + " has a bad list index",
             "an index of digits counting from 0, e.g. vessels[0]");
      }
      step.indices.push_back(static_cast<std::size_t>(std::stoul(digits)));
      out.path += "[" + digits + "]";
      pos = close + 1;
    }
    out.steps.push_back(step);
    if (pos == dotted.size()) break;
    if (dotted[pos] != '.') fail(key, quoted(dotted) + " is not a dotted key", kOverrideForm);
    ++pos;
  }
  const std::string value = text.substr(equals + 1);
  if (value.find_first_not_of(" \t") == std::string::npos) fail(key, "no value after '='", kOverrideForm);
  try {
    out.value = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    fail(key, "the value is not valid YAML (" + e.msg + ")",
         "a YAML value, e.g. 50, true, body or [5, 5, 5]");
  }
  return out;
}

// Writes the override's value at its key, adding maps that the file lacks.
void apply_override(YAML::Node& root, const Override& ov) {
  const std::string key = override_key(ov.text);
  YAML::Node current;
  current.reset(root);  // reset() rebinds; plain assignment would overwrite the node in the tree
  std::string walked;
  for (const PathStep& step : ov.steps) {
    // Only a map (or a key the file lacks) can take a key; indexing anything else with a string
    // would make yaml-cpp convert it to a map.
    if (!(current.IsMap() || current.IsNull() || !current.IsDefined())) {
      fail(key,
           (walked.empty() ? std::string("the document") : walked) + " is " + describe(current) +
               ", not a map",
           "a key that names a map entry, with [index] after a list key");
    }
    const YAML::Node child = current[step.key];
    current.reset(child);
    walked += (walked.empty() ? "" : ".") + step.key;
    for (std::size_t index : step.indices) {
      if (!current.IsSequence() || index >= current.size()) {
        fail(key, walked + " is " + describe(current) + ", it has no element [" + std::to_string(index) + "]",
             current.IsSequence() ? "an index in [0, " + std::to_string(current.size()) + ")"
                                  : "an index into a list");
      }
      const YAML::Node element = current[index];
      current.reset(element);
      walked += "[" + std::to_string(index) + "]";
    }
  }
  current = ov.value;  // assignment through the bound node writes into the tree
}

// The key as the error names it, with the override that set it (or a map around it).
std::string key_with_origin(const std::string& key, const std::vector<Override>& overrides) {
  const auto covers = [](const std::string& outer, const std::string& inner) {
    return inner.compare(0, outer.size(), outer) == 0 &&
           (inner.size() == outer.size() || inner[outer.size()] == '.' || inner[outer.size()] == '[');
  };
  for (auto it = overrides.rbegin(); it != overrides.rend(); ++it) {
    if (covers(it->path, key) || covers(key, it->path)) return key + " (" + override_key(it->text) + ")";
  }
  return key;
}

}  // namespace flotilla::scenario_yaml
