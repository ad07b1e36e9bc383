// The fault timeline (faults; fault_timeline.hpp): a list of {kind, start_s, end_s, targets,
// params}; the kinds and their keys are in README.md. Faults at overlapping times that would
// collide are refused here, once, at load.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/config/section_readers.hpp"

namespace flotilla::scenario_yaml {
namespace {

static_assert(static_cast<std::int32_t>(kVesselCapacity) <= kMaxFaultVessels, "fault endpoints must cover every vessel");

constexpr std::int32_t kEveryVessel = -1;  // the link endpoint wildcard `vessels`
constexpr std::size_t kMaxLinkEntries =
    static_cast<std::size_t>(kFaultEndpointCount) * static_cast<std::size_t>(kFaultEndpointCount - 1);
constexpr double kMaxLinkDelayMs = 10000.0;  // as dds::faults::validate()
constexpr double kMaxThrustLimit = 1e6;      // N or N m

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

// The parameters of a network kind, into the link's spec (partition has none).
void read_link_params(const Field& field, FaultKind kind, dds::faults::LinkFaultSpec& link) {
  const Range probability = closed(0.0, 1.0);
  switch (kind) {
    case FaultKind::kLoss:
    case FaultKind::kDuplicate: {
      const Section params(field, {"probability"});
      (kind == FaultKind::kLoss ? link.loss_probability : link.duplicate_probability) =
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
    default:
      break;  // partition has no parameters
  }
}

// The parameters of a sensor or thruster kind (dropout and freeze have none).
void read_vessel_params(const Field& field, FaultSpec& spec) {
  switch (spec.kind) {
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
      break;  // dropout and freeze have no parameters
  }
}

void read_fault_params(const Section& fault, FaultSpec& spec) {
  const Field field = fault["params"];
  if (fault_class(spec.kind) != FaultClass::kNetwork) {
    read_vessel_params(field, spec);
    return;
  }
  read_link_params(field, spec.kind, spec.link);
  std::string error;  // every field is checked above; this is the link model's own word on it
  if (!dds::faults::validate(spec.link, error)) fail(field.path(), error, "the ranges of harness/README.md");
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

}  // namespace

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

}  // namespace flotilla::scenario_yaml
