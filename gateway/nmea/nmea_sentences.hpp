// NMEA 0183 sentences for a chart plotter (pure: the standard library only): each sentence whole,
// with its '$' or '!' start, its checksum (the XOR of every character between the start and '*',
// two upper-case hex digits) and CR LF. Positions in degrees (north and east positive), speeds in
// m/s (written in knots and km/h), angles in degrees true.
#pragma once

#include <cstdint>
#include <string>

namespace flotilla::gateway::nmea {

// A vessel's fix: where it is and how it moves over the ground, and where it points.
struct GeoFix {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double speed_mps = 0.0;    // over ground
  double course_deg = 0.0;   // over ground, [0, 360)
  double heading_deg = 0.0;  // true, [0, 360)
  double rate_of_turn_deg_per_min = 0.0;  // positive: to starboard
};

struct UtcTime {
  int year = 1970, month = 1, day = 1, hour = 0, minute = 0;
  double second = 0.0;  // [0, 60)
};
UtcTime utc_of(double unix_time_s);
std::string iso_utc(const UtcTime& t);  // "2026-12-24T21:50:07Z" (whole seconds)

inline constexpr double kKnotsPerMps = 3600.0 / 1852.0;

// "$" or "!" + body + "*" + checksum + "\r\n".
std::string sentence(char start, const std::string& body);

// The own ship's GPS and heading: GGA (fix quality 1, 8 satellites, HDOP 0.9), RMC (status A,
// mode A), HDT (talker HE: a gyro compass), VTG. Latitude and longitude with 5 decimals of a
// minute (1.9 cm).
std::string gga(const UtcTime& utc, const GeoFix& fix);
std::string rmc(const UtcTime& utc, const GeoFix& fix);
std::string hdt(const GeoFix& fix);
std::string vtg(const GeoFix& fix);

}  // namespace flotilla::gateway::nmea
