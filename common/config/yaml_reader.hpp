// The scenario loader's typed readers over yaml-cpp (private to flotilla_config: yaml-cpp never
// leaves this target). A refusal is thrown as a Failure {dotted key, what was found, what is
// allowed} and turned into the one-line ConfigError at the boundary (load_scenario), where the
// file name is added. Every section reader (section_readers.hpp) reads through Field and Section.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace flotilla::scenario_yaml {

// ---------------------------------------------------------------------------------------------
// Failures.

struct Failure {
  std::string key;      // dotted key, e.g. "vessels[2].offset_m"
  std::string problem;  // what was found
  std::string allowed;  // the range or values allowed
};

// Throws a Failure; an empty key is the document's top level.
[[noreturn]] void fail(std::string key, std::string problem, std::string allowed);

// A failure that is already a whole line but for the file name (syntax errors).
struct LocatedFailure {
  std::string message;
};

// ---------------------------------------------------------------------------------------------
// Text for messages.

// Shortest text that reads back as the same double, with a compact exponent: 1e+06 -> 1e6.
std::string format_number(double value);
// A derived value (a sum, a ratio, a distance) to 10 significant digits: -6.2, not -6.199999999999999.
std::string format_rounded(double value);
std::string join(const std::vector<std::string>& words);  // "a, b, c"
std::string quoted(const std::string& text);              // 'text', cut after 40 characters
bool is_quoted_scalar(const YAML::Node& node);
std::string describe(const YAML::Node& node);  // what a node is, for "found ..." messages

// ---------------------------------------------------------------------------------------------
// Ranges.

struct Range {
  double lo;
  double hi;
  bool lo_open;
  bool hi_open;

  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  std::string text() const {
    return (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + (hi_open ? ")" : "]");
  }
};

constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }
constexpr Range positive(double hi) { return {0.0, hi, true, false}; }  // (0, hi]
constexpr Range symmetric(double limit) { return closed(-limit, limit); }

// ---------------------------------------------------------------------------------------------
// A node of the document with its dotted key; possibly absent (a key the file lacks). The
// typed readers refuse with the key, what was found and what is allowed.

class Field {
 public:
  Field(YAML::Node node, std::string path) : node_(std::move(node)), path_(std::move(path)), present_(true) {}
  static Field absent(std::string path) { return Field(std::move(path)); }

  bool present() const { return present_; }
  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }

  double number(const Range& range) const;  // a plain, finite number in range
  bool boolean() const;                     // true or false
  std::string text(const std::string& expected) const;  // any scalar

  template <typename T>
  T choice(const std::vector<std::pair<std::string, T>>& choices) const {
    std::vector<std::string> names;
    for (const auto& entry : choices) names.push_back(entry.first);
    const std::string expected = "one of " + join(names);
    const std::string value = text(expected);
    for (const auto& entry : choices) {
      if (entry.first == value) return entry.second;
    }
    fail(path_, "found " + quoted(value), expected);
  }

  // The items of a list of min_count..max_count entries; `expected` describes it.
  std::vector<Field> items(std::size_t min_count, std::size_t max_count, const std::string& expected) const;

  // A list of exactly N numbers in `range`.
  template <int N>
  Eigen::Matrix<double, N, 1> numbers(const Range& range) const {
    const std::size_t count = static_cast<std::size_t>(N);
    const std::vector<Field> list =
        items(count, count, "a list of " + std::to_string(N) + " numbers, each in " + range.text());
    Eigen::Matrix<double, N, 1> out;
    for (int k = 0; k < N; ++k) out(k) = list[static_cast<std::size_t>(k)].number(range);
    return out;
  }

  // One number for all N elements, or a list of N numbers.
  template <int N>
  Eigen::Matrix<double, N, 1> number_or_numbers(const Range& range) const {
    const std::string expected =
        "a number or a list of " + std::to_string(N) + " numbers, each in " + range.text();
    require(expected);
    if (node_.IsSequence()) return numbers<N>(range);
    if (!node_.IsScalar()) fail(path_, "found " + describe(node_), expected);
    return Eigen::Matrix<double, N, 1>::Constant(number(range));
  }

 private:
  explicit Field(std::string path) : path_(std::move(path)), present_(false) {}

  void require(const std::string& expected) const;  // refuses an absent key as missing

  YAML::Node node_;
  std::string path_;
  bool present_;
};

// A map of the document with a fixed set of allowed keys; any other key is refused.
class Section {
 public:
  Section(const Field& field, std::vector<std::string> keys);

  // The value of `key`, or an absent Field whose readers refuse it as missing.
  Field operator[](const std::string& key) const;

  bool has(const std::string& key) const { return operator[](key).present(); }

  // Narrows the allowed keys, e.g. to those of the chosen kind: `reason` says why.
  void restrict_to(const std::vector<std::string>& keys, const std::string& reason) const;

  const std::string& path() const { return path_; }
  std::string child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  std::string path_;
  std::vector<std::string> keys_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;
};

// An optional number: the default when the key is absent.
double optional_number(const Section& section, const std::string& key, const Range& range, double fallback);

// As field.number(range), with `allowed` in place of the bare range in a refusal.
double number_as(const Field& field, const Range& range, const std::string& allowed);

// ---------------------------------------------------------------------------------------------
// Overrides: "dotted.key=yaml_value" (`--set`), applied onto the document before validation.

struct PathStep {
  std::string key;
  std::vector<std::size_t> indices;
};

struct Override {
  std::string text;  // as given
  std::string path;  // the dotted key, as validation names it
  std::vector<PathStep> steps;
  YAML::Node value;
};

// Parses "dotted.key=yaml_value"; a malformed one is refused as "override '<text>'".
Override parse_override(const std::string& text);

// Writes the override's value at its key, adding maps that the file lacks.
void apply_override(YAML::Node& root, const Override& ov);

// The key as the error names it, with the override that set it (or a map around it).
std::string key_with_origin(const std::string& key, const std::vector<Override>& overrides);

}  // namespace flotilla::scenario_yaml
