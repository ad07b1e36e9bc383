// The shore side's view for chart plotters (shore: the local frame's geodetic origin, the NMEA
// 0183 output; each vessel's AIS identity from its entry of vessels:). Every key is optional.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/config/section_readers.hpp"

namespace flotilla::scenario_yaml {
namespace {

constexpr const char* kWholePort = "a whole number in [1, 65535]";

std::uint16_t read_port(const Section& section, const std::string& key, std::uint16_t fallback, bool zero_allowed) {
  if (!section.has(key)) return fallback;
  const std::string allowed = zero_allowed ? "0 (none) or a whole number in [1, 65535]" : kWholePort;
  const double port = number_as(section[key], closed(zero_allowed ? 0.0 : 1.0, 65535.0), allowed);
  if (port != std::floor(port)) fail(section.child_path(key), "not a whole number", allowed);
  return static_cast<std::uint16_t>(port);
}

NmeaSpec read_nmea(const Field& field, std::size_t vessel_count) {
  NmeaSpec spec;
  const Section section(field, {"udp_port", "tcp_port", "own_ship", "gps_period_s", "ais_position_period_s",
                                "ais_static_period_s"});
  spec.udp_port = read_port(section, "udp_port", spec.udp_port, false);
  spec.tcp_port = read_port(section, "tcp_port", spec.tcp_port, true);
  if (section.has("own_ship")) {
    const std::string allowed = "a vessel id, a whole number in [1, " + std::to_string(vessel_count) + "]";
    const double id = number_as(section["own_ship"], closed(1.0, static_cast<double>(vessel_count)), allowed);
    if (id != std::floor(id)) fail(section.child_path("own_ship"), "not a whole number", allowed);
    spec.own_ship = static_cast<std::int32_t>(id);
  }
  spec.gps_period_s = optional_number(section, "gps_period_s", closed(0.1, 60.0), spec.gps_period_s);
  spec.ais_position_period_s = optional_number(section, "ais_position_period_s", closed(0.1, 180.0),
                                               spec.ais_position_period_s);
  spec.ais_static_period_s = optional_number(section, "ais_static_period_s", closed(1.0, 360.0), spec.ais_static_period_s);
  return spec;
}

// AIS's six-bit text: '@', 'A'-'Z', '[', '\', ']', '^', '_', space and '!'-'?' (no lower case).
bool ais_text(const std::string& s) {
  for (char c : s) {
    if (c < ' ' || c > '_') return false;
  }
  return true;
}

VesselIdentity default_identity(std::int32_t id) {
  return {200000000u + static_cast<std::uint32_t>(id), "FLOTILLA " + std::to_string(id)};
}

VesselIdentity read_identity(const Field& field, std::int32_t id) {
  VesselIdentity identity = default_identity(id);
  const Section section(field, kVesselEntryKeys);
  if (section.has("mmsi")) {
    const std::string allowed = "a whole number of 9 digits, in [100000000, 999999999]";
    const double mmsi = number_as(section["mmsi"], closed(100000000.0, 999999999.0), allowed);
    if (mmsi != std::floor(mmsi)) fail(section.child_path("mmsi"), "not a whole number", allowed);
    identity.mmsi = static_cast<std::uint32_t>(mmsi);
  }
  if (section.has("name")) {
    const std::string allowed = "1 to 20 characters of AIS's six-bit text: A-Z, 0-9, space and !\"#$%&'()*+,-./:;<=>?@[\\]^_";
    identity.name = section["name"].text(allowed);
    if (identity.name.empty() || identity.name.size() > 20 || !ais_text(identity.name))
      fail(section.child_path("name"), "found " + quoted(identity.name), allowed);
  }
  return identity;
}

}  // namespace

ShoreSpec read_shore(const Field& shore, const Field& vessels) {
  ShoreSpec spec;
  const std::vector<Field> items = vessels.items(1, kVesselCapacity, "the vessels");  // read_vessels checked them
  for (std::size_t i = 0; i < items.size(); ++i) {
    spec.identities.push_back(read_identity(items[i], static_cast<std::int32_t>(i + 1)));
    for (std::size_t j = 0; j < i; ++j) {
      if (spec.identities[i].mmsi == spec.identities[j].mmsi)
        fail(items[i].path() + ".mmsi", "found the MMSI of vessel " + std::to_string(j + 1) + " again", "an MMSI per vessel");
    }
  }
  if (!shore.present()) return spec;
  const Section section(shore, {"view_port", "geodetic_origin", "nmea"});
  spec.view_port = read_port(section, "view_port", spec.view_port, false);
  if (section.has("geodetic_origin")) {
    const Section origin(section["geodetic_origin"], {"latitude_deg", "longitude_deg"});
    spec.origin.latitude_deg = origin["latitude_deg"].number(closed(-89.0, 89.0));
    spec.origin.longitude_deg = origin["longitude_deg"].number(closed(-180.0, 180.0));
    spec.has_origin = true;
  }
  if (section.has("nmea")) spec.nmea = read_nmea(section["nmea"], items.size());
  return spec;
}

}  // namespace flotilla::scenario_yaml
