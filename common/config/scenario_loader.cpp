#include "common/config/scenario_loader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>

#include "firmware/control/neighbour_table.hpp"

namespace flotilla {
namespace {

// ---------------------------------------------------------------------------------------------
// Failures. Inside the loader a refusal is thrown as a Failure and turned into the one-line
// ConfigError at the boundary (load_scenario), where the file name is added.

struct Failure {
  std::string key;      // dotted key, e.g. "vessels[2].offset_m"
  std::string problem;  // what was found
  std::string allowed;  // the range or values allowed
};

[[noreturn]] void fail(std::string key, std::string problem, std::string allowed) {
  throw Failure{key.empty() ? std::string("(top level)") : std::move(key), std::move(problem),
                std::move(allowed)};
}

// A failure that is already a whole line but for the file name (syntax errors).
struct LocatedFailure {
  std::string message;
};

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

constexpr double kTwoPi = 2.0 * kPi;
constexpr Range kGain = positive(1e4);          // every controller gain
constexpr Range kAngle = symmetric(kTwoPi);     // headings and courses, rad
constexpr Range kPosition = symmetric(1e6);     // earth-frame positions, m
constexpr Range kOffset = symmetric(1e4);       // formation offsets, m
constexpr Range kBodySpeed = symmetric(100.0);  // initial body velocities, m/s or rad/s
constexpr Range kCoefficient = symmetric(1e9);  // hydrodynamic coefficients, SI
constexpr Range kBound = symmetric(1e12);       // acceptance bounds on metrics

constexpr double kSameSpotM = 1e-9;         // two offsets or start points closer are the same
constexpr double kWholeMultipleTol = 1e-9;  // step_hz / control_rate_hz must be this close to an integer
constexpr double kMaxExponent = 700.0;      // e^700 is still a finite double
constexpr std::size_t kVesselCapacity = static_cast<std::size_t>(kMaxNeighbours) + 1;

// Defaults of the sections a scenario may leave out (control-law.md section 6, plant/README.md):
// CyberShip II's thrusters at about twice the largest |tau| of the formed paper run (7.8 N surge,
// 9.5 N sway, 2.4 N m yaw), the adaptation projected onto a ball of twice the largest |Theta_hat|
// of that run and frozen while saturated, a re-entry ramp at 0.5 m/s.
const ActuatorLimits kDefaultActuators{true, Vector3(20.0, 20.0, 5.0), Vector3::Zero()};
const AdaptationSpec kFirmwareAdaptation{120.0, true};
const ReentrySpec kFirmwareReentry{true, 0.5, 0.1, 0.5, 0.5, 1.0, 20.0};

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

  double number(const Range& range) const {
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

  bool boolean() const {
    const std::string expected = "true or false";
    require(expected);
    if (node_.IsScalar() && !is_quoted_scalar(node_)) {
      const std::string& s = node_.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
    }
    fail(path_, "found " + describe(node_), expected);
  }

  std::string text(const std::string& expected) const {
    require(expected);
    if (!node_.IsScalar()) fail(path_, "found " + describe(node_), expected);
    return node_.Scalar();
  }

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
  std::vector<Field> items(std::size_t min_count, std::size_t max_count, const std::string& expected) const {
    require(expected);
    if (!node_.IsSequence() || node_.size() < min_count || node_.size() > max_count) {
      fail(path_, "found " + describe(node_), expected);
    }
    std::vector<Field> out;
    for (std::size_t k = 0; k < node_.size(); ++k)
      out.emplace_back(node_[k], path_ + "[" + std::to_string(k) + "]");
    return out;
  }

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

  void require(const std::string& expected) const {
    if (!present_) fail(path_, "missing required key", expected);
  }

  YAML::Node node_;
  std::string path_;
  bool present_;
};

// A map of the document with a fixed set of allowed keys; any other key is refused.
class Section {
 public:
  Section(const Field& field, std::vector<std::string> keys) : path_(field.path()), keys_(std::move(keys)) {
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

  // The value of `key`, or an absent Field whose readers refuse it as missing.
  Field operator[](const std::string& key) const {
    for (const auto& entry : entries_) {
      if (entry.first == key) return Field(entry.second, child_path(key));
    }
    return Field::absent(child_path(key));
  }

  bool has(const std::string& key) const { return operator[](key).present(); }

  // Narrows the allowed keys, e.g. to those of the chosen kind: `reason` says why.
  void restrict_to(const std::vector<std::string>& keys, const std::string& reason) const {
    for (const auto& entry : entries_) {
      if (std::find(keys.begin(), keys.end(), entry.first) == keys.end()) {
        fail(child_path(entry.first), "not used " + reason, join(keys));
      }
    }
  }

  const std::string& path() const { return path_; }
  std::string child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  std::string path_;
  std::vector<std::string> keys_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;
};

// ---------------------------------------------------------------------------------------------
// The sections of a scenario file, in file order.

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

struct CoefficientKey {
  const char* key;
  double VesselParameters::*member;
  Range range;
};

const std::array<CoefficientKey, 23> kVesselKeys{{
    {"mass_kg", &VesselParameters::mass_kg, positive(1e8)},
    {"yaw_inertia_kg_m2", &VesselParameters::yaw_inertia_kgm2, positive(1e12)},
    {"x_g_m", &VesselParameters::x_g_m, symmetric(100.0)},
    {"x_udot_kg", &VesselParameters::x_udot, kCoefficient},
    {"y_vdot_kg", &VesselParameters::y_vdot, kCoefficient},
    {"y_rdot_kg_m", &VesselParameters::y_rdot, kCoefficient},
    {"n_vdot_kg_m", &VesselParameters::n_vdot, kCoefficient},
    {"n_rdot_kg_m2", &VesselParameters::n_rdot, kCoefficient},
    {"x_u_kg_per_s", &VesselParameters::x_u, kCoefficient},
    {"x_absu_u_kg_per_m", &VesselParameters::x_absu_u, kCoefficient},
    {"x_uuu_kg_s_per_m2", &VesselParameters::x_uuu, kCoefficient},
    {"y_v_kg_per_s", &VesselParameters::y_v, kCoefficient},
    {"y_absv_v_kg_per_m", &VesselParameters::y_absv_v, kCoefficient},
    {"y_absr_v_kg", &VesselParameters::y_absr_v, kCoefficient},
    {"y_r_kg_m_per_s", &VesselParameters::y_r, kCoefficient},
    {"y_absv_r_kg", &VesselParameters::y_absv_r, kCoefficient},
    {"y_absr_r_kg_m", &VesselParameters::y_absr_r, kCoefficient},
    {"n_v_kg_m_per_s", &VesselParameters::n_v, kCoefficient},
    {"n_absv_v_kg", &VesselParameters::n_absv_v, kCoefficient},
    {"n_absr_v_kg_m", &VesselParameters::n_absr_v, kCoefficient},
    {"n_r_kg_m2_per_s", &VesselParameters::n_r, kCoefficient},
    {"n_absv_r_kg_m", &VesselParameters::n_absv_r, kCoefficient},
    {"n_absr_r_kg_m2", &VesselParameters::n_absr_r, kCoefficient},
}};

VesselParameters read_vessel_model(const Field& field) {
  std::vector<std::string> keys;
  for (const CoefficientKey& entry : kVesselKeys) keys.emplace_back(entry.key);
  const Section section(field, keys);
  VesselParameters p;
  for (const CoefficientKey& entry : kVesselKeys) p.*entry.member = section[entry.key].number(entry.range);

  // M (rigid body plus added mass) must be symmetric positive definite.
  const double m11 = p.mass_kg - p.x_udot;
  const double m22 = p.mass_kg - p.y_vdot;
  const double m23 = p.mass_kg * p.x_g_m - p.y_rdot;
  const double m33 = p.yaw_inertia_kgm2 - p.n_rdot;
  if (!(m11 > 0.0 && m22 > 0.0 && m33 > 0.0 && m22 * m33 - m23 * m23 > 0.0)) {
    fail(section.path(),
         "the mass matrix is not positive definite (m11 = " + format_rounded(m11) + ", m22 = " +
             format_rounded(m22) + ", m23 = " + format_rounded(m23) + ", m33 = " + format_rounded(m33) + ")",
         "mass_kg - x_udot_kg > 0, mass_kg - y_vdot_kg > 0, yaw_inertia_kg_m2 - n_rdot_kg_m2 > 0 and "
         "m22 m33 > m23^2 with m23 = mass_kg x_g_m - y_rdot_kg_m");
  }
  return p;
}

DisturbanceSpec read_disturbance(const Field& field) {
  const Section section(field, {"earth_force_x_terms"});
  const std::vector<Field> terms =
      section["earth_force_x_terms"].items(0, DisturbanceSpec::kMaxTerms,
                                           "a list of 0 to " + std::to_string(DisturbanceSpec::kMaxTerms) +
                                               " maps with keys bias_n, amplitude_n, frequency_radps");
  DisturbanceSpec spec;
  for (const Field& item : terms) {
    const Section term(item, {"bias_n", "amplitude_n", "frequency_radps"});
    DisturbanceTerm& out = spec.earth_force_x_terms[static_cast<std::size_t>(spec.term_count++)];
    out.bias_n = term["bias_n"].number(symmetric(1e6));
    out.amplitude_n = term["amplitude_n"].number(symmetric(1e6));
    out.frequency_radps = term["frequency_radps"].number(closed(0.0, 1e3));
  }
  return spec;
}

ReferenceSpec read_reference(const Field& field) {
  const Section section(field, {"kind", "origin_m", "speed_mps", "amplitude_m", "angular_frequency_radps",
                                "course_rad", "radius_m"});
  ReferenceSpec spec;
  spec.kind = section["kind"].choice<ReferenceKind>({{"sinusoid", ReferenceKind::kSinusoid},
                                                     {"straight_line", ReferenceKind::kStraightLine},
                                                     {"circle", ReferenceKind::kCircle}});
  spec.origin_m = section["origin_m"].numbers<2>(kPosition);
  // The heading atan2(y', x') needs a path velocity that never vanishes: speeds and radii > 0.
  switch (spec.kind) {
    case ReferenceKind::kSinusoid:
      section.restrict_to({"kind", "origin_m", "speed_mps", "amplitude_m", "angular_frequency_radps"},
                          "with kind sinusoid");
      spec.speed_mps = section["speed_mps"].number(positive(100.0));
      spec.amplitude_m = section["amplitude_m"].number(closed(0.0, 1e5));
      spec.angular_frequency_radps = section["angular_frequency_radps"].number(closed(0.0, 100.0));
      break;
    case ReferenceKind::kStraightLine:
      section.restrict_to({"kind", "origin_m", "speed_mps", "course_rad"}, "with kind straight_line");
      spec.speed_mps = section["speed_mps"].number(positive(100.0));
      spec.course_rad = section["course_rad"].number(kAngle);
      break;
    case ReferenceKind::kCircle: {
      section.restrict_to({"kind", "origin_m", "radius_m", "angular_frequency_radps"}, "with kind circle");
      spec.radius_m = section["radius_m"].number(positive(1e5));
      const Field omega = section["angular_frequency_radps"];
      spec.angular_frequency_radps = omega.number(symmetric(100.0));
      if (spec.angular_frequency_radps == 0.0) {
        fail(omega.path(), "0 is out of range (the circle would stand still)",
             "[-100, 0) or (0, 100] (negative: clockwise)");
      }
      break;
    }
  }
  return spec;
}

// The first pair of `points` closer than kSameSpotM, refused as the same spot.
void refuse_same_spot(const std::vector<Field>& items, const std::vector<Vector2>& points,
                      const std::string& key, const std::string& what) {
  for (std::size_t j = 1; j < points.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if ((points[j] - points[i]).norm() <= kSameSpotM) {
        fail(items[j].path() + "." + key,
             "[" + format_number(points[j].x()) + ", " + format_number(points[j].y()) + "] is the same " +
                 what + " as " + items[i].path(),
             "every " + what + " more than " + format_number(kSameSpotM) + " m from the others");
      }
    }
  }
}

std::vector<VesselSpec> read_vessels(const Field& field) {
  const std::vector<Field> items =
      field.items(1, kVesselCapacity,
                  "a list of 1 to " + std::to_string(kVesselCapacity) + " vessels (the neighbour table holds " +
                      std::to_string(kMaxNeighbours) + " neighbours)");
  std::vector<VesselSpec> vessels;
  std::vector<Vector2> offsets, starts;
  for (const Field& item : items) {
    const Section section(item,
                          {"offset_m", "initial_position_m", "initial_heading_rad", "initial_velocity_body"});
    VesselSpec vessel;
    vessel.id = static_cast<std::int32_t>(vessels.size() + 1);
    vessel.offset_m = section["offset_m"].numbers<2>(kOffset);
    const Vector2 start = section["initial_position_m"].numbers<2>(kPosition);
    // Read every value before building a vector: a refusal must not unwind through an Eigen
    // comma initializer.
    const double heading_rad = section["initial_heading_rad"].number(kAngle);
    vessel.initial_pose = Pose(start.x(), start.y(), heading_rad);
    if (section.has("initial_velocity_body")) {
      const Section velocity(section["initial_velocity_body"], {"surge_mps", "sway_mps", "yaw_rate_radps"});
      const double surge_mps = velocity["surge_mps"].number(kBodySpeed);
      const double sway_mps = velocity["sway_mps"].number(kBodySpeed);
      const double yaw_rate_radps = velocity["yaw_rate_radps"].number(kBodySpeed);
      vessel.initial_velocity = BodyVelocity(surge_mps, sway_mps, yaw_rate_radps);
    }
    offsets.push_back(vessel.offset_m);
    starts.push_back(start);
    vessels.push_back(vessel);
  }
  refuse_same_spot(items, offsets, "offset_m", "offset");
  refuse_same_spot(items, starts, "initial_position_m", "initial position");
  return vessels;
}

// The smallest |p_i - p_j| over the pairs of vessels (+inf for one vessel), and that pair.
struct ClosestPair {
  double distance_m = std::numeric_limits<double>::infinity();
  std::size_t i = 0;
  std::size_t j = 0;
};

template <typename PointOf>
ClosestPair closest_pair(const std::vector<VesselSpec>& vessels, PointOf point_of) {
  ClosestPair best;
  for (std::size_t j = 1; j < vessels.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const double d = (point_of(vessels[j]) - point_of(vessels[i])).norm();
      if (d < best.distance_m) best = {d, i, j};
    }
  }
  return best;
}

std::string vessel_pair(const ClosestPair& pair) {
  return "vessels[" + std::to_string(pair.i) + "] and vessels[" + std::to_string(pair.j) + "]";
}

enum class ThetaHatStart { kZero, kModel };

struct ControllerSection {
  ControllerConfig config;
  ThetaHatStart theta_hat_start = ThetaHatStart::kZero;
};

PotentialSpec read_potential(const Field& field, const std::vector<VesselSpec>& vessels) {
  const Section section(field, {"kind", "include_heading", "sensing_radius_m"});
  PotentialSpec spec;
  spec.kind = section["kind"].choice<PotentialKind>(
      {{"global", PotentialKind::kGlobal}, {"local", PotentialKind::kLocal}});
  if (spec.kind == PotentialKind::kGlobal) {
    section.restrict_to({"kind", "include_heading"}, "with kind global");
  }
  spec.include_heading = section["include_heading"].boolean();
  if (spec.kind == PotentialKind::kLocal) {
    const Field radius = section["sensing_radius_m"];
    spec.sensing_radius_m = radius.number(positive(1e4));
    // The local potential is flat beyond R: every desired distance |l_i - l_j| must be >= R.
    const ClosestPair pair = closest_pair(vessels, [](const VesselSpec& v) { return v.offset_m; });
    if (spec.sensing_radius_m > pair.distance_m) {
      fail(radius.path(),
           format_number(spec.sensing_radius_m) + " is greater than the smallest offset distance " +
               format_rounded(pair.distance_m) + " m (" + vessel_pair(pair) + ")",
           "(0, " + format_rounded(pair.distance_m) + "]");
    }
  }
  return spec;
}

RobustTermSpec read_robust_term(const Field& field, double duration_s) {
  const Section section(field,
                        {"enabled", "epsilon_w", "alpha_per_s", "gain_cap_enabled", "gain_cap", "chi_n"});
  RobustTermSpec spec;
  spec.enabled = section["enabled"].boolean();
  spec.epsilon_w = section["epsilon_w"].number(positive(1e6));
  const Field alpha = section["alpha_per_s"];
  spec.alpha_per_s = alpha.number(positive(100.0));
  spec.cap_enabled = section["gain_cap_enabled"].boolean();
  spec.gain_cap = section["gain_cap"].number(closed(1.0, 1e12));
  spec.chi_n = section["chi_n"].numbers<3>(closed(0.0, 1e6));
  if (!spec.cap_enabled && spec.alpha_per_s * duration_s > kMaxExponent) {
    fail(alpha.path(),
         "e^(alpha_per_s duration_s) overflows without the gain cap (alpha_per_s duration_s = " +
             format_rounded(spec.alpha_per_s * duration_s) + ")",
         "alpha_per_s <= " + format_rounded(kMaxExponent / duration_s) + " with gain_cap_enabled false");
  }
  return spec;
}

InputLimits read_input_limits(const Field& field, const std::vector<VesselSpec>& vessels) {
  const Section section(field,
                        {"max_speed_mps", "max_yaw_rate_radps", "max_abs_position_m", "min_separation_m"});
  InputLimits limits;
  limits.max_speed_mps = section["max_speed_mps"].number(positive(1e4));
  limits.max_yaw_rate_radps = section["max_yaw_rate_radps"].number(positive(1e4));
  limits.max_abs_position_m = section["max_abs_position_m"].number(positive(1e9));
  const Field separation = section["min_separation_m"];
  limits.min_separation_m = separation.number(positive(1.0));
  // Below min_separation_m the controller sees contact: neither the formation nor the start may be.
  const ClosestPair offsets = closest_pair(vessels, [](const VesselSpec& v) { return v.offset_m; });
  const ClosestPair starts =
      closest_pair(vessels, [](const VesselSpec& v) { return Vector2(v.initial_pose.head<2>()); });
  for (const auto& [pair, what] : {std::pair{offsets, "offsets"}, std::pair{starts, "initial positions"}}) {
    if (limits.min_separation_m >= pair.distance_m) {
      fail(separation.path(),
           format_number(limits.min_separation_m) + " m is not below the distance " +
               format_rounded(pair.distance_m) + " m of the " + what + " of " + vessel_pair(pair),
           "(0, " + format_rounded(pair.distance_m) + ")");
    }
  }
  return limits;
}

ControllerSection read_controller(const Field& field, const std::vector<VesselSpec>& vessels,
                                  double duration_s) {
  const Section section(field, {"k1_per_s", "w_n_s_per_m", "k_sigma_n", "gamma", "delta_per_s", "sigma_form",
                                "potential", "robust_term", "theta_hat_initial", "input_limits"});
  ControllerSection out;
  ControllerConfig& config = out.config;
  config.gains.k1_per_s = section["k1_per_s"].numbers<3>(kGain);
  config.gains.w_n_s_per_m = section["w_n_s_per_m"].numbers<3>(kGain);
  config.gains.k_sigma_n = section["k_sigma_n"].numbers<3>(kGain);
  config.gains.gamma = section["gamma"].number_or_numbers<kParameterCount>(kGain);
  config.gains.delta_per_s = section["delta_per_s"].number(kGain);
  config.sigma_form = section["sigma_form"].choice<SigmaForm>(
      {{"body", SigmaForm::kBody}, {"faithful", SigmaForm::kFaithful}});
  config.potential = read_potential(section["potential"], vessels);
  config.robust = read_robust_term(section["robust_term"], duration_s);
  out.theta_hat_start = section["theta_hat_initial"].choice<ThetaHatStart>(
      {{"zero", ThetaHatStart::kZero}, {"model", ThetaHatStart::kModel}});
  config.limits = read_input_limits(section["input_limits"], vessels);
  config.virtual_control = VirtualControl::kUnbounded;  // the paper's continuous-time law
  return out;
}

// An optional number: the default when the key is absent.
double optional_number(const Section& section, const std::string& key, const Range& range, double fallback) {
  return section.has(key) ? section[key].number(range) : fallback;
}

// firmware.realtime or plant.realtime (the plant has no warm-up: it records from the first tick).
RealtimeSpec read_realtime(const Field& field, bool vessel) {
  std::vector<std::string> keys = {"lock_memory", "fifo_priority", "comms_fifo_priority", "cpu", "comms_cpu",
                                   "prefault_stack_kib"};
  if (vessel) keys.push_back("warmup_cycles");
  const Section section(field, keys);
  RealtimeSpec spec;
  if (section.has("lock_memory")) spec.lock_memory = section["lock_memory"].boolean();
  auto whole = [&](const std::string& key, double lo, double hi, int fallback) {
    if (!section.has(key)) return fallback;
    const double value = section[key].number(closed(lo, hi));
    if (value != std::floor(value)) fail(section.child_path(key), format_number(value) + " is not a whole number",
                                         "a whole number in " + closed(lo, hi).text());
    return static_cast<int>(value);
  };
  spec.fifo_priority = whole("fifo_priority", 0, 99, spec.fifo_priority);
  spec.comms_fifo_priority = whole("comms_fifo_priority", 0, 99, spec.comms_fifo_priority);
  spec.cpu = whole("cpu", -1, 1023, spec.cpu);
  spec.comms_cpu = whole("comms_cpu", -1, 1023, spec.comms_cpu);
  spec.warmup_cycles = whole("warmup_cycles", 0, 1e6, spec.warmup_cycles);
  spec.prefault_stack_kib = optional_number(section, "prefault_stack_kib", closed(0.0, 65536.0), spec.prefault_stack_kib);
  return spec;
}

TimingBudget read_timing_budget(const Field& field) {
  const Section section(field, {"wakeup_p99_vs_cyclictest", "sensor_to_actuator_p99_periods",
                                "sensor_to_actuator_p50_vs_dds", "max_overruns", "max_allocations", "max_page_faults"});
  TimingBudget spec;
  spec.wakeup_p99_vs_cyclictest = optional_number(section, "wakeup_p99_vs_cyclictest", positive(1000.0), spec.wakeup_p99_vs_cyclictest);
  spec.sensor_to_actuator_p99_periods =
      optional_number(section, "sensor_to_actuator_p99_periods", positive(1000.0), spec.sensor_to_actuator_p99_periods);
  spec.sensor_to_actuator_p50_vs_dds =
      optional_number(section, "sensor_to_actuator_p50_vs_dds", positive(1000.0), spec.sensor_to_actuator_p50_vs_dds);
  auto count = [&](const std::string& key, int fallback) {
    if (!section.has(key)) return fallback;
    const double value = section[key].number(closed(0.0, 1e9));
    if (value != std::floor(value)) fail(section.child_path(key), format_number(value) + " is not a whole number",
                                         "a whole number in " + closed(0.0, 1e9).text());
    return static_cast<int>(value);
  };
  spec.max_overruns = count("max_overruns", spec.max_overruns);
  spec.max_allocations = count("max_allocations", spec.max_allocations);
  spec.max_page_faults = count("max_page_faults", spec.max_page_faults);
  return spec;
}

// The firmware's anti-windup (firmware.adaptation); every key optional.
AdaptationSpec read_adaptation(const Field& field) {
  const Section section(field, {"theta_hat_max_norm", "freeze_when_saturated"});
  AdaptationSpec spec = kFirmwareAdaptation;
  spec.theta_hat_max_norm = optional_number(section, "theta_hat_max_norm", closed(0.0, 1e6), spec.theta_hat_max_norm);
  if (section.has("freeze_when_saturated")) spec.freeze_when_saturated = section["freeze_when_saturated"].boolean();
  return spec;
}

// The firmware's re-entry ramp (firmware.reentry); every key optional.
ReentrySpec read_reentry(const Field& field) {
  const Section section(field, {"enabled", "max_speed_mps", "max_accel_mps2", "max_yaw_rate_radps", "max_yaw_accel_radps2",
                                "min_duration_s", "max_duration_s"});
  ReentrySpec spec = kFirmwareReentry;
  if (section.has("enabled")) spec.enabled = section["enabled"].boolean();
  spec.max_speed_mps = optional_number(section, "max_speed_mps", positive(100.0), spec.max_speed_mps);
  spec.max_accel_mps2 = optional_number(section, "max_accel_mps2", positive(100.0), spec.max_accel_mps2);
  spec.max_yaw_rate_radps = optional_number(section, "max_yaw_rate_radps", positive(100.0), spec.max_yaw_rate_radps);
  spec.max_yaw_accel_radps2 = optional_number(section, "max_yaw_accel_radps2", positive(100.0), spec.max_yaw_accel_radps2);
  spec.min_duration_s = optional_number(section, "min_duration_s", closed(0.0, 600.0), spec.min_duration_s);
  spec.max_duration_s = optional_number(section, "max_duration_s", closed(0.0, 600.0), spec.max_duration_s);
  if (spec.max_duration_s < spec.min_duration_s)
    fail(section.child_path("max_duration_s"),
         format_number(spec.max_duration_s) + " s is shorter than min_duration_s " + format_number(spec.min_duration_s),
         "[min_duration_s, 600]");
  return spec;
}

// plant.actuators: the thrusters' limits (N, N, N m) and optional rate limits (per second).
ActuatorLimits read_actuators(const Field& field) {
  const Section section(field, {"enabled", "max_abs", "max_rate_per_s"});
  ActuatorLimits spec = kDefaultActuators;
  spec.enabled = section["enabled"].boolean();
  if (!spec.enabled) {
    section.restrict_to({"enabled"}, "with enabled false (unbounded actuators)");
    return spec;
  }
  spec.max_abs = section["max_abs"].numbers<3>(positive(1e6));
  if (section.has("max_rate_per_s")) spec.max_rate_per_s = section["max_rate_per_s"].numbers<3>(closed(0.0, 1e9));
  return spec;
}

StateBounds read_state_bounds(const Field& field) {
  const Section section(field, {"max_speed_mps", "max_yaw_rate_radps", "max_abs_position_m"});
  StateBounds spec;
  spec.max_speed_mps = optional_number(section, "max_speed_mps", positive(1e4), spec.max_speed_mps);
  spec.max_yaw_rate_radps = optional_number(section, "max_yaw_rate_radps", positive(1e4), spec.max_yaw_rate_radps);
  spec.max_abs_position_m = optional_number(section, "max_abs_position_m", positive(1e9), spec.max_abs_position_m);
  return spec;
}

FirmwareSpec read_firmware(const Field& field, const ControllerConfig& controller) {
  const Section section(field, {"control_rate_hz", "virtual_control", "virtual_speed_limit", "realtime", "timing_budget",
                                "adaptation", "reentry", "checkpoint_max_age_s"});
  FirmwareSpec spec;
  if (section.has("realtime")) spec.realtime = read_realtime(section["realtime"], true);
  if (section.has("timing_budget")) spec.timing_budget = read_timing_budget(section["timing_budget"]);
  spec.control_rate_hz = section["control_rate_hz"].number(closed(1.0, 2000.0));
  spec.controller = controller;
  spec.controller.virtual_control = section["virtual_control"].choice<VirtualControl>(
      {{"bounded", VirtualControl::kBounded}, {"unbounded", VirtualControl::kUnbounded}});
  const Section limit(section["virtual_speed_limit"], {"x_mps", "y_mps", "heading_radps"});
  const double x_mps = limit["x_mps"].number(positive(100.0));
  const double y_mps = limit["y_mps"].number(positive(100.0));
  const double heading_radps = limit["heading_radps"].number(positive(100.0));
  spec.controller.virtual_speed_limit = Vector3(x_mps, y_mps, heading_radps);
  spec.controller.adaptation = section.has("adaptation") ? read_adaptation(section["adaptation"]) : kFirmwareAdaptation;
  spec.controller.reentry = section.has("reentry") ? read_reentry(section["reentry"]) : kFirmwareReentry;
  spec.checkpoint_max_age_s = optional_number(section, "checkpoint_max_age_s", closed(0.0, 86400.0), spec.checkpoint_max_age_s);
  return spec;
}

SensorNoiseSpec read_sensor_noise(const Field& field) {
  const Section section(field, {"seed", "position_std_m", "heading_std_rad", "velocity_std_mps", "yaw_rate_std_radps"});
  SensorNoiseSpec spec;
  spec.seed = static_cast<std::uint32_t>(optional_number(section, "seed", closed(0.0, 4294967295.0), spec.seed));
  spec.position_std_m = optional_number(section, "position_std_m", closed(0.0, 10.0), 0.0);
  spec.heading_std_rad = optional_number(section, "heading_std_rad", closed(0.0, 1.0), 0.0);
  spec.velocity_std_mps = optional_number(section, "velocity_std_mps", closed(0.0, 10.0), 0.0);
  spec.yaw_rate_std_radps = optional_number(section, "yaw_rate_std_radps", closed(0.0, 10.0), 0.0);
  return spec;
}

PlantSpec read_plant(const Field& field, double control_rate_hz) {
  const Section section(field, {"step_hz", "actuator_watchdog_ms", "sensor_noise", "realtime", "actuators", "state_bounds"});
  const Field step = section["step_hz"];
  PlantSpec spec;
  spec.step_hz = step.number(closed(100.0, 1e5));
  spec.actuator_watchdog_ms = optional_number(section, "actuator_watchdog_ms", closed(1.0, 60000.0), spec.actuator_watchdog_ms);
  if (section.has("sensor_noise")) spec.sensor_noise = read_sensor_noise(section["sensor_noise"]);
  if (section.has("realtime")) spec.realtime = read_realtime(section["realtime"], false);
  spec.actuators = section.has("actuators") ? read_actuators(section["actuators"]) : kDefaultActuators;
  if (section.has("state_bounds")) spec.state_bounds = read_state_bounds(section["state_bounds"]);
  const double ratio = spec.step_hz / control_rate_hz;
  if (ratio < 1.0 - kWholeMultipleTol || std::abs(ratio - std::round(ratio)) > kWholeMultipleTol) {
    fail(step.path(),
         format_number(spec.step_hz) + " is not a whole multiple of firmware.control_rate_hz " +
             format_number(control_rate_hz) + " (ratio " + format_rounded(ratio) + ")",
         "k * " + format_number(control_rate_hz) + " for a whole k >= 1, within [100, 100000]");
  }
  return spec;
}

FleetSpec read_fleet(const Field& field, double control_rate_hz, std::size_t vessel_count) {
  const Section section(field, {"domain_id", "transport", "network", "telemetry_rate_hz", "nav_timeout_ms", "sensor_timeout_ms",
                                "sensor_stale_action", "hold_last_command_ms", "neighbour_predict_ms", "neighbour_forget_s",
                                "sensor_recovery_ms", "nav_recovery_ms",
                                "obstacle_radius_m",
                                "lockstep_timeout_ms", "startup_timeout_s", "phase_lock", "phase_lock_lead_ms",
                                "phase_lock_stagger_ms", "max_sample_wait_ms", "fault_seed"});
  FleetSpec spec;
  const double period_ms = 1000.0 / control_rate_hz;
  spec.domain_id = static_cast<std::uint32_t>(optional_number(section, "domain_id", closed(0.0, 232.0), spec.domain_id));
  if (section.has("domain_id") && std::floor(static_cast<double>(spec.domain_id)) != section["domain_id"].number(closed(0.0, 232.0)))
    fail(section.child_path("domain_id"), "not a whole number", "a whole number in [0, 232]");
  if (section.has("transport")) {
    spec.transport = section["transport"].choice<std::string>({{"shm", "shm"}, {"udp", "udp"}, {"both", "both"}});
  }
  if (section.has("network")) {
    spec.network = section["network"].choice<std::string>({{"loopback", "loopback"}, {"namespaces", "namespaces"}});
    if (spec.network == "namespaces" && spec.transport == "shm") {
      fail(section.child_path("transport"), "shared memory would bypass the namespaces' network",
           "udp or both (both means udp in namespaces) with fleet.network namespaces");
    }
  }
  spec.telemetry_rate_hz = optional_number(section, "telemetry_rate_hz", closed(0.1, control_rate_hz), spec.telemetry_rate_hz);
  spec.nav_timeout_ms = optional_number(section, "nav_timeout_ms", closed(2.0 * period_ms, 60000.0), std::max(spec.nav_timeout_ms, 2.0 * period_ms));
  spec.sensor_timeout_ms = optional_number(section, "sensor_timeout_ms", closed(2.0 * period_ms, 60000.0), std::max(spec.sensor_timeout_ms, 2.0 * period_ms));
  if (section.has("sensor_stale_action")) {
    spec.sensor_stale_action = section["sensor_stale_action"].choice<std::string>(
        {{"zero_thrust", "zero_thrust"}, {"hold_last_command", "hold_last_command"}});
  }
  spec.hold_last_command_ms = optional_number(section, "hold_last_command_ms", closed(0.0, 10000.0), spec.hold_last_command_ms);
  spec.neighbour_predict_ms = optional_number(section, "neighbour_predict_ms", closed(0.0, 60000.0), spec.neighbour_predict_ms);
  spec.neighbour_forget_s = optional_number(section, "neighbour_forget_s", closed(0.0, 3600.0), spec.neighbour_forget_s);
  spec.obstacle_radius_m = optional_number(section, "obstacle_radius_m", closed(0.1, 100.0), spec.obstacle_radius_m);
  if (spec.neighbour_forget_s * 1000.0 < spec.nav_timeout_ms) {
    fail(section.child_path("neighbour_forget_s"),
         format_number(spec.neighbour_forget_s) + " s is shorter than fleet.nav_timeout_ms " + format_number(spec.nav_timeout_ms),
         "[nav_timeout_ms / 1000, 3600]");
  }
  spec.sensor_recovery_ms = optional_number(section, "sensor_recovery_ms", closed(0.0, 10000.0), spec.sensor_recovery_ms);
  spec.nav_recovery_ms = optional_number(section, "nav_recovery_ms", closed(0.0, 10000.0), spec.nav_recovery_ms);
  spec.lockstep_timeout_ms = optional_number(section, "lockstep_timeout_ms", closed(10.0, 600000.0), spec.lockstep_timeout_ms);
  spec.startup_timeout_s = optional_number(section, "startup_timeout_s", closed(1.0, 3600.0), spec.startup_timeout_s);
  if (section.has("phase_lock")) spec.phase_lock = section["phase_lock"].boolean();
  spec.phase_lock_lead_ms =
      optional_number(section, "phase_lock_lead_ms", closed(-0.25 * period_ms, 0.25 * period_ms), spec.phase_lock_lead_ms);
  spec.phase_lock_stagger_ms =
      optional_number(section, "phase_lock_stagger_ms", closed(0.0, 0.1 * period_ms), spec.phase_lock_stagger_ms);
  spec.max_sample_wait_ms = optional_number(section, "max_sample_wait_ms", closed(0.0, 0.5 * period_ms), spec.max_sample_wait_ms);
  if (section.has("fault_seed")) {
    const double seed = section["fault_seed"].number(closed(0.0, 4294967295.0));
    if (seed != std::floor(seed)) fail(section.child_path("fault_seed"), "not a whole number", "a whole number in [0, 4294967295]");
    spec.fault_seed = static_cast<std::uint64_t>(seed);
  }
  // A vessel waking before the plant's send must still be waiting when its sample comes, and
  // the last one must wake within a quarter period of the send.
  const double latest_ms = spec.phase_lock_lead_ms + static_cast<double>(vessel_count - 1) * spec.phase_lock_stagger_ms;
  if (spec.phase_lock && spec.phase_lock_lead_ms < 0.0 && -spec.phase_lock_lead_ms >= spec.max_sample_wait_ms) {
    fail(section.child_path("phase_lock_lead_ms"),
         "vessels would wake " + format_number(-spec.phase_lock_lead_ms) +
             " ms before the plant's send, beyond fleet.max_sample_wait_ms " + format_number(spec.max_sample_wait_ms),
         "phase_lock_lead_ms > -max_sample_wait_ms");
  }
  if (spec.phase_lock && latest_ms > 0.25 * period_ms) {
    fail(section.child_path("phase_lock_stagger_ms"),
         "vessel " + std::to_string(vessel_count) + " would wake " + format_number(latest_ms) + " ms after the plant's send",
         "phase_lock_lead_ms + (vessels - 1) * phase_lock_stagger_ms <= a quarter period (" +
             format_number(0.25 * period_ms) + " ms)");
  }
  return spec;
}

// The initial formation (the vessels' offsets) and the scheduled changes.
FormationSchedule read_formation(const Section& top, const std::vector<VesselSpec>& vessels, double duration_s) {
  FormationSchedule schedule;
  schedule.vessel_count = static_cast<int>(vessels.size());
  schedule.phase_count = 1;
  for (std::size_t i = 0; i < vessels.size(); ++i) schedule.phases[0].offsets_m[i] = vessels[i].offset_m;
  if (!top.has("formation_changes")) return schedule;
  const std::vector<Field> changes = top["formation_changes"].items(
      0, kMaxFormationPhases - 1, "a list of 0 to " + std::to_string(kMaxFormationPhases - 1) + " changes {at_s, offsets_m}");
  double previous_s = 0.0;
  for (const Field& change : changes) {
    const Section section(change, {"at_s", "offsets_m"});
    FormationPhase& phase = schedule.phases[static_cast<std::size_t>(schedule.phase_count++)];
    phase.effective_from_s = section["at_s"].number(positive(duration_s));
    if (phase.effective_from_s <= previous_s)
      fail(section.child_path("at_s"), format_number(phase.effective_from_s) + " is not after the previous phase",
           "times increasing, after " + format_number(previous_s));
    previous_s = phase.effective_from_s;
    const std::vector<Field> offsets = section["offsets_m"].items(
        vessels.size(), vessels.size(), "a list of " + std::to_string(vessels.size()) + " offsets [x_m, y_m], one per vessel");
    std::vector<Vector2> points;
    for (std::size_t i = 0; i < offsets.size(); ++i) {
      phase.offsets_m[i] = offsets[i].numbers<2>(kOffset);
      points.push_back(phase.offsets_m[i]);
    }
    for (std::size_t j = 1; j < points.size(); ++j) {
      for (std::size_t i = 0; i < j; ++i) {
        if ((points[j] - points[i]).norm() <= kSameSpotM)
          fail(offsets[j].path(), "the same offset as " + offsets[i].path(), "every offset of a phase distinct");
      }
    }
  }
  return schedule;
}

MetricCheck read_check(const Field& field, const KnownMetric& metric, std::size_t vessel_count) {
  std::vector<std::string> keys = {"min", "max"};
  if (metric.is_list) keys.insert(keys.end(), {"target", "tolerance"});
  const Section section(field, keys);
  MetricCheck check;
  check.metric = std::string(metric.name);
  if (section.has("min")) check.min = section["min"].number(kBound);
  if (section.has("max")) check.max = section["max"].number(kBound);
  if (check.min && check.max && *check.max < *check.min) {
    fail(section.child_path("max"), format_number(*check.max) + " is below min " + format_number(*check.min),
         "max >= min");
  }
  if (metric.is_list && (section.has("target") || section.has("tolerance"))) {
    if (vessel_count < 2)
      fail(field.path(), "the scenario has a single vessel", "a scenario of 2 or more vessels");
    const std::size_t count = vessel_count - 1;
    const std::vector<Field> target = section["target"].items(
        count, count,
        "a list of " + std::to_string(count) + " numbers (vessels 2.." + std::to_string(vessel_count) + ")");
    for (const Field& item : target) check.target.push_back(item.number(kBound));
    check.tolerance = section["tolerance"].number(closed(0.0, 1e12));
  }
  if (!check.min && !check.max && check.target.empty()) {
    fail(field.path(), "no bound given",
         metric.is_list ? "min and/or max, or target with tolerance" : "min and/or max");
  }
  return check;
}

std::vector<MetricCheck> read_checks_of_mode(const Field& field, std::size_t vessel_count) {
  std::vector<std::string> names;
  for (const KnownMetric& metric : kKnownMetrics) names.emplace_back(metric.name);
  const Section section(field, names);
  std::vector<MetricCheck> checks;
  // In file order, as they will be reported.
  for (auto it = field.node().begin(); it != field.node().end(); ++it) {
    const std::string name = it->first.Scalar();
    const auto metric = std::find_if(kKnownMetrics.begin(), kKnownMetrics.end(),
                                     [&](const KnownMetric& m) { return m.name == name; });
    checks.push_back(read_check(section[name], *metric, vessel_count));
  }
  return checks;
}

// ---------------------------------------------------------------------------------------------
// The fault timeline (fault_timeline.hpp): `faults`, a list of {kind, start_s, end_s, targets,
// params}; the kinds and their keys are in README.md.

static_assert(static_cast<std::int32_t>(kVesselCapacity) <= kMaxFaultVessels, "fault endpoints must cover every vessel");

constexpr std::int32_t kEveryVessel = -1;  // the link endpoint wildcard `vessels`
constexpr std::size_t kMaxLinkEntries =
    static_cast<std::size_t>(kFaultEndpointCount) * static_cast<std::size_t>(kFaultEndpointCount - 1);
constexpr double kMaxLinkDelayMs = 10000.0;  // as dds::faults::validate()
constexpr double kMaxThrustLimit = 1e6;      // N or N m

// As field.number(range), with `allowed` in place of the bare range in a refusal.
double number_as(const Field& field, const Range& range, const std::string& allowed) {
  try {
    return field.number(range);
  } catch (Failure& failure) {
    failure.allowed = allowed;
    throw;
  }
}

std::int32_t read_fault_vessel(const Field& field, std::size_t vessel_count) {
  const Range range = closed(1.0, static_cast<double>(vessel_count));
  const std::string allowed = "a vessel id of this scenario, a whole number in " + range.text();
  const double id = number_as(field, range, allowed);
  if (id != std::floor(id)) fail(field.path(), format_number(id) + " is not a whole number", allowed);
  return static_cast<std::int32_t>(id);
}

std::string endpoint_name(std::int32_t endpoint) {
  if (endpoint == kEveryVessel) return "vessels";
  if (endpoint == kFaultEndpointPlant) return "plant";
  if (endpoint == kFaultEndpointGateway) return "gateway";
  return "vessel_" + std::to_string(endpoint - fault_endpoint_of_vessel(0));
}

std::string vessel_endpoints(std::size_t vessel_count) {
  return vessel_count == 1 ? std::string("vessel_1") : "vessel_1 to vessel_" + std::to_string(vessel_count);
}

// vessel_<i>, plant, gateway, or (if `wildcard`) vessels.
std::int32_t read_endpoint(const Field& field, std::size_t vessel_count, bool wildcard) {
  const std::string expected =
      vessel_endpoints(vessel_count) + (wildcard ? ", vessels (every vessel), plant or gateway" : "");
  const std::string name = field.text(expected);
  if (wildcard && name == "plant") return kFaultEndpointPlant;
  if (wildcard && name == "gateway") return kFaultEndpointGateway;
  if (wildcard && name == "vessels") return kEveryVessel;
  const std::string prefix = "vessel_";
  const std::string digits = name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : std::string();
  if (!digits.empty() && digits.size() <= 6 &&
      std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const std::size_t id = std::stoul(digits);
    if (id < 1 || id > vessel_count) {
      fail(field.path(), "found " + quoted(name) + ", not a vessel of this scenario (ids 1.." +
                             std::to_string(vessel_count) + ")", expected);
    }
    return fault_endpoint_of_vessel(static_cast<std::int32_t>(id));
  }
  fail(field.path(), "found " + quoted(name), expected);
}

// The endpoints an endpoint (or the wildcard) stands for.
std::vector<std::int32_t> expand_endpoint(std::int32_t endpoint, std::size_t vessel_count) {
  if (endpoint != kEveryVessel) return {endpoint};
  std::vector<std::int32_t> out;
  for (std::size_t id = 1; id <= vessel_count; ++id) out.push_back(fault_endpoint_of_vessel(static_cast<std::int32_t>(id)));
  return out;
}

LinkSet read_links(const Field& field, std::size_t vessel_count) {
  const std::vector<Field> items = field.items(
      1, kMaxLinkEntries,
      "a list of 1 to " + std::to_string(kMaxLinkEntries) + " directed links {from, to}, each " +
          vessel_endpoints(vessel_count) + ", vessels, plant or gateway");
  LinkSet links;
  for (const Field& item : items) {
    const Section link(item, {"from", "to"});
    const std::int32_t from = read_endpoint(link["from"], vessel_count, true);
    const std::int32_t to = read_endpoint(link["to"], vessel_count, true);
    if (from == to && from != kEveryVessel) {
      fail(item.path(), endpoint_name(from) + " -> " + endpoint_name(to) + " is a link from a participant to itself",
           "two different endpoints (vessels -> vessels leaves out each vessel's link to itself)");
    }
    for (std::int32_t source : expand_endpoint(from, vessel_count)) {
      for (std::int32_t destination : expand_endpoint(to, vessel_count)) {
        if (source != destination) links.add(source, destination);
      }
    }
  }
  if (links.empty()) {
    fail(field.path(), "selects no link (the scenario has a single vessel)", "at least one link between two participants");
  }
  return links;
}

// isolate: vessel_<i>, both directions between it and the other vessels (isolate_from: vessels,
// the default) or every other participant (all: the other vessels, the plant and the gateway).
LinkSet read_isolate(const Section& fault, std::size_t vessel_count) {
  const std::int32_t isolated = read_endpoint(fault["isolate"], vessel_count, false);
  bool with_plant_and_gateway = false;
  if (fault.has("isolate_from")) {
    with_plant_and_gateway = fault["isolate_from"].choice<bool>({{"vessels", false}, {"all", true}});
  }
  std::vector<std::int32_t> others = expand_endpoint(kEveryVessel, vessel_count);
  if (with_plant_and_gateway) others.insert(others.end(), {kFaultEndpointPlant, kFaultEndpointGateway});
  LinkSet links;
  for (std::int32_t other : others) {
    if (other == isolated) continue;
    links.add(isolated, other);
    links.add(other, isolated);
  }
  if (links.empty()) {
    fail(fault.child_path("isolate"), endpoint_name(isolated) + " has no other vessel to be isolated from",
         "isolate_from: all, or a scenario of 2 or more vessels");
  }
  return links;
}

// A map of optional keys of which at least one is given.
void require_some_key(const Section& section, const std::vector<std::string>& keys) {
  if (std::none_of(keys.begin(), keys.end(), [&](const std::string& key) { return section.has(key); }))
    fail(section.path(), "none of its keys given", "one or more of " + join(keys));
}

void read_fault_params(const Section& fault, FaultSpec& spec) {
  const Field field = fault["params"];
  dds::faults::LinkFaultSpec& link = spec.link;
  const Range probability = closed(0.0, 1.0);
  switch (spec.kind) {
    case FaultKind::kLoss:
    case FaultKind::kDuplicate: {
      const Section params(field, {"probability"});
      (spec.kind == FaultKind::kLoss ? link.loss_probability : link.duplicate_probability) =
          params["probability"].number(probability);
      break;
    }
    case FaultKind::kBurstyLoss: {
      const Section params(field, {"p_good_to_bad", "p_bad_to_good", "loss_in_good", "loss_in_bad"});
      link.gilbert_elliott = true;
      link.p_good_to_bad = params["p_good_to_bad"].number(probability);
      link.p_bad_to_good = params["p_bad_to_good"].number(positive(1.0));
      link.loss_in_good = optional_number(params, "loss_in_good", probability, 0.0);
      link.loss_in_bad = optional_number(params, "loss_in_bad", probability, 1.0);
      break;
    }
    case FaultKind::kDelay: {
      const Section params(field, {"delay_ms", "jitter_ms"});
      link.delay_ms = params["delay_ms"].number(closed(0.0, kMaxLinkDelayMs));
      if (params.has("jitter_ms")) {
        const Range jitter = closed(0.0, link.delay_ms);
        link.jitter_ms = number_as(params["jitter_ms"], jitter, jitter.text() + ": at most delay_ms");
      }
      break;
    }
    case FaultKind::kReorder: {
      const Section params(field, {"probability", "delay_ms"});
      link.reorder_probability = params["probability"].number(probability);
      link.reorder_delay_ms = params["delay_ms"].number(positive(kMaxLinkDelayMs));
      break;
    }
    case FaultKind::kSensorNoiseBurst: {
      const std::vector<std::string> keys = {"position_std_m", "heading_std_rad", "velocity_std_mps", "yaw_rate_std_radps"};
      const Section params(field, keys);
      require_some_key(params, keys);
      spec.noise.position_std_m = optional_number(params, "position_std_m", closed(0.0, 10.0), 0.0);
      spec.noise.heading_std_rad = optional_number(params, "heading_std_rad", closed(0.0, 1.0), 0.0);
      spec.noise.velocity_std_mps = optional_number(params, "velocity_std_mps", closed(0.0, 10.0), 0.0);
      spec.noise.yaw_rate_std_radps = optional_number(params, "yaw_rate_std_radps", closed(0.0, 10.0), 0.0);
      break;
    }
    case FaultKind::kSensorBias: {
      const std::vector<std::string> keys = {"x_m", "y_m", "heading_rad"};
      const Section params(field, keys);
      require_some_key(params, keys);
      spec.bias.x_m = optional_number(params, "x_m", kOffset, 0.0);
      spec.bias.y_m = optional_number(params, "y_m", kOffset, 0.0);
      spec.bias.heading_rad = optional_number(params, "heading_rad", symmetric(kPi), 0.0);
      break;
    }
    case FaultKind::kThrusterLost:
    case FaultKind::kThrusterLimit: {
      const bool limit = spec.kind == FaultKind::kThrusterLimit;
      const Section params(field, limit ? std::vector<std::string>{"axis", "max_abs_n", "max_abs_nm"}
                                        : std::vector<std::string>{"axis"});
      spec.axis = params["axis"].choice<ThrusterAxis>(
          {{"surge", ThrusterAxis::kSurge}, {"sway", ThrusterAxis::kSway}, {"yaw", ThrusterAxis::kYaw}});
      if (limit) {
        const bool yaw = spec.axis == ThrusterAxis::kYaw;
        const std::string key = yaw ? "max_abs_nm" : "max_abs_n";  // a moment in N m, a force in N
        params.restrict_to({"axis", key}, yaw ? "with axis yaw (a moment: max_abs_nm)" : "with axis surge or sway (a force: max_abs_n)");
        spec.max_abs_n_or_nm = params[key].number(closed(0.0, kMaxThrustLimit));
      }
      break;
    }
    default:
      break;  // partition and the process kinds, dropout and freeze have no parameters
  }
  if (fault_class(spec.kind) == FaultClass::kNetwork) {
    std::string error;  // every field is checked above; this is the link model's own word on it
    if (!dds::faults::validate(link, error)) fail(field.path(), error, "the ranges of harness/README.md");
  }
}

bool has_params(FaultKind kind) {
  switch (kind) {
    case FaultKind::kPartition:
    case FaultKind::kKillVessel:
    case FaultKind::kFreezeVessel:
    case FaultKind::kKillPlant:
    case FaultKind::kFreezePlant:
    case FaultKind::kStopGateway:
    case FaultKind::kSensorDropout:
    case FaultKind::kSensorFreeze:
      return false;
    default:
      return true;
  }
}

bool has_vessel_target(FaultKind kind) {
  return kind == FaultKind::kKillVessel || kind == FaultKind::kFreezeVessel ||
         fault_class(kind) == FaultClass::kSensorActuator;
}

FaultSpec read_fault(const Field& item, double duration_s, std::size_t vessel_count) {
  const Section fault(item, {"kind", "start_s", "end_s", "links", "isolate", "isolate_from", "vessel", "params"});
  std::vector<std::pair<std::string, FaultKind>> kinds;
  for (std::size_t k = 0; k < kFaultKindCount; ++k) {
    const FaultKind kind = static_cast<FaultKind>(k);
    kinds.emplace_back(fault_kind_name(kind), kind);
  }
  FaultSpec spec;
  spec.kind = fault["kind"].choice<FaultKind>(kinds);
  const std::string name = fault_kind_name(spec.kind);
  const bool network = fault_class(spec.kind) == FaultClass::kNetwork;
  std::vector<std::string> keys = {"kind", "start_s", "end_s"};
  if (network) keys.insert(keys.end(), {"links", "isolate", "isolate_from"});
  if (has_vessel_target(spec.kind)) keys.emplace_back("vessel");
  if (has_params(spec.kind)) keys.emplace_back("params");
  fault.restrict_to(keys, "with kind " + name);

  spec.start_s = number_as(fault["start_s"], Range{0.0, duration_s, false, true},
                           Range{0.0, duration_s, false, true}.text() + ": mission seconds, before duration_s");
  if (fault.has("end_s") || fault_needs_end(spec.kind)) {
    const Range end{spec.start_s, duration_s, true, false};
    const std::string allowed = end.text() + ": after start_s, at most duration_s" +
                                (fault_needs_end(spec.kind) ? " (required: a " + name + " must end)" : "");
    spec.end_s = number_as(fault["end_s"], end, allowed);
  }
  if (network) {
    if (fault.has("links") == fault.has("isolate")) {
      fail(item.path(), fault.has("links") ? "both links and isolate given" : "no links or isolate given",
           "exactly one of links: [{from, to}, ...] and isolate: vessel_<i>");
    }
    if (fault.has("isolate_from") && !fault.has("isolate"))
      fail(fault.child_path("isolate_from"), "given without isolate", "isolate_from only with isolate");
    spec.links = fault.has("links") ? read_links(fault["links"], vessel_count) : read_isolate(fault, vessel_count);
  }
  if (spec.kind == FaultKind::kPartition) spec.link.partition = true;
  if (has_vessel_target(spec.kind)) spec.vessel = read_fault_vessel(fault["vessel"], vessel_count);
  if (has_params(spec.kind)) read_fault_params(fault, spec);
  return spec;
}

std::string fault_interval(const FaultSpec& f) {
  return f.end_s ? "in [" + format_number(f.start_s) + ", " + format_number(*f.end_s) + ") s"
                 : "from " + format_number(f.start_s) + " s to the end of the run";
}

// The process a process fault acts on: a vessel id, or 0 plant, -1 gateway.
std::int32_t fault_process(const FaultSpec& f) {
  if (f.kind == FaultKind::kKillPlant || f.kind == FaultKind::kFreezePlant) return 0;
  if (f.kind == FaultKind::kStopGateway) return -1;
  return f.vessel;
}

std::string process_name(std::int32_t process) {
  return process == 0 ? "the plant" : process < 0 ? "the gateway" : "vessel " + std::to_string(process);
}

const char* axis_name(ThrusterAxis axis) {
  return axis == ThrusterAxis::kSurge ? "surge" : axis == ThrusterAxis::kSway ? "sway" : "yaw";
}

// Why faults `a` (earlier in the file) and `b`, active at overlapping times, cannot both be in the
// timeline ("" if they can), with what they share in `target`.
std::string fault_conflict(const FaultSpec& a, const FaultSpec& b, std::string& target) {
  const FaultClass kind_class = fault_class(b.kind);
  if (fault_class(a.kind) != kind_class) return "";
  const std::string replaces = "the second would silently replace the first";
  switch (kind_class) {
    case FaultClass::kNetwork:
      if (a.kind != b.kind) return "";  // different kinds set different fields of the link: they merge
      for (std::int32_t s = 0; s < kFaultEndpointCount; ++s) {
        for (std::int32_t d = 0; d < kFaultEndpointCount; ++d) {
          if (a.links.contains(s, d) && b.links.contains(s, d)) {
            target = "on " + endpoint_name(s) + " -> " + endpoint_name(d);
            return replaces;
          }
        }
      }
      return "";
    case FaultClass::kProcess: {
      if (fault_process(a) != fault_process(b)) return "";
      target = "of " + process_name(fault_process(b));
      if (a.kind == b.kind) return replaces;
      return "a killed process cannot be frozen, nor a frozen one killed";  // kill and freeze of one process
    }
    case FaultClass::kSensorActuator: {
      if (a.vessel != b.vessel) return "";
      target = "on vessel " + std::to_string(b.vessel);
      const auto thruster = [](FaultKind k) { return k == FaultKind::kThrusterLost || k == FaultKind::kThrusterLimit; };
      if (thruster(a.kind) && thruster(b.kind)) {
        if (a.axis != b.axis) return "";
        target += " axis " + std::string(axis_name(b.axis));
        return a.kind == b.kind ? replaces : "a lost thruster axis cannot also be limited";
      }
      if (a.kind == b.kind) return replaces;
      const auto silent = [](FaultKind k) { return k == FaultKind::kSensorDropout || k == FaultKind::kSensorFreeze; };
      if (silent(a.kind) && silent(b.kind)) return "a sensor cannot both send nothing and repeat a frozen sample";
      return "";  // noise and bias add up, and neither touches the thrusters
    }
  }
  return "";
}

FaultTimeline read_faults(const Field& field, double duration_s, std::size_t vessel_count) {
  const std::vector<Field> items = field.items(
      0, kMaxFaults, "a list of 0 to " + std::to_string(kMaxFaults) + " faults {kind, start_s, end_s, targets, params}");
  FaultTimeline timeline;
  for (const Field& item : items) timeline.faults[timeline.count++] = read_fault(item, duration_s, vessel_count);
  for (std::size_t k = 1; k < timeline.count; ++k) {
    const FaultSpec& b = timeline.faults[k];
    for (std::size_t j = 0; j < k; ++j) {
      const FaultSpec& a = timeline.faults[j];
      const bool overlap = a.start_s < b.effective_end_s(duration_s) && b.start_s < a.effective_end_s(duration_s);
      std::string target;
      const std::string why = overlap ? fault_conflict(a, b, target) : std::string();
      if (why.empty()) continue;
      fail(items[k].path(),
           std::string(fault_kind_name(b.kind)) + " " + target + " " + fault_interval(b) + " overlaps " + items[j].path() +
               " (" + fault_kind_name(a.kind) + " " + fault_interval(a) + "): " + why,
           "such faults at disjoint times (one's end_s at or before the other's start_s)");
    }
  }
  return timeline;
}

// In network namespaces the network faults are applied to real packets by nftables (loss,
// partition) and tc netem (delay); the other network kinds exist only in the DDS transport.
void require_namespace_faults(const Field& field, const FaultTimeline& timeline) {
  for (std::size_t k = 0; k < timeline.count; ++k) {
    const FaultKind kind = timeline[k].kind;
    if (kind == FaultKind::kBurstyLoss || kind == FaultKind::kDuplicate || kind == FaultKind::kReorder) {
      fail(field.path() + "[" + std::to_string(k) + "].kind",
           std::string(fault_kind_name(kind)) + " is applied by the DDS transport only, not with fleet.network namespaces",
           "loss, delay or partition (or any kind with fleet.network loopback)");
    }
  }
}

Scenario read_scenario(const YAML::Node& root, const std::string& path) {
  const Section top(Field(root, ""), {"name", "duration_s", "output", "vessel_model", "disturbance",
                                      "reference", "vessels", "formation_changes", "controller", "firmware", "plant",
                                      "fleet", "faults", "checks"});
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
  if (top.has("faults")) scenario.faults = read_faults(top["faults"], scenario.duration_s, scenario.vessels.size());
  if (scenario.fleet.network == "namespaces") require_namespace_faults(top["faults"], scenario.faults);
  if (top.has("checks")) {
    const Section checks(top["checks"], {"continuous", "sampled", "fleet"});
    if (checks.has("fleet")) scenario.fleet_checks = read_checks_of_mode(checks["fleet"], scenario.vessels.size());
    if (checks.has("continuous"))
      scenario.continuous_checks = read_checks_of_mode(checks["continuous"], scenario.vessels.size());
    if (checks.has("sampled"))
      scenario.sampled_checks = read_checks_of_mode(checks["sampled"], scenario.vessels.size());
  }
  return scenario;
}

// ---------------------------------------------------------------------------------------------
// Overrides: "dotted.key=yaml_value", applied onto the document before validation.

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

constexpr const char* kOverrideForm =
    "dotted.key=yaml_value, e.g. firmware.control_rate_hz=50, "
    "controller.k1_per_s=[5,5,5] or vessels[0].offset_m=[3,2]";

std::string override_key(const std::string& text) { return "override '" + text + "'"; }  // quoted in full

bool is_key_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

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
