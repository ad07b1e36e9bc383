// AIS messages as a Class A transponder sends them (ITU-R M.1371), as !AIVDM sentences on channel
// A (pure: the standard library only): the bits packed most significant first, armoured six bits
// to a character, the fill bits in the last field, the checksum.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gateway/nmea/nmea_sentences.hpp"

namespace flotilla::gateway::nmea {

// Message 1, the position report (168 bits, one sentence): status 0 (under way using engine),
// rate of turn (4.733 sqrt(deg/min), +-126 at most), speed over ground (0.1 kn), position
// accuracy high, longitude and latitude (1/10000 minute), course (0.1 deg), true heading (whole
// degrees), the UTC second of the fix.
std::string ais_position_report(std::uint32_t mmsi, const GeoFix& fix, int utc_second);

// Message 5, static and voyage data (424 bits, two sentences with the same sequential message
// id 0-9): AIS version 0, no IMO number, call sign, name, ship type, dimensions (bow, stern,
// port, starboard, metres), EPFD 1 (GPS), no ETA, draught, no destination.
struct AisStatic {
  std::uint32_t mmsi = 0;
  std::string call_sign;  // up to 7 characters
  std::string name;       // up to 20
  int ship_type = 0;      // 0: not available
  int to_bow_m = 0, to_stern_m = 0, to_port_m = 0, to_starboard_m = 0;
  double draught_m = 0.0;
};
std::vector<std::string> ais_static_data(const AisStatic& data, int sequential_id);

}  // namespace flotilla::gateway::nmea
