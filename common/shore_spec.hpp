// The shore side's view of the fleet for chart plotters (the scenario's `shore:`, gateway/README.md,
// NMEA 0183 and AIS): plain data, shared by the scenario (common/config) and the gateway's slice.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace flotilla {

// Optional in the scenario file; these are the defaults.
struct GeodeticOrigin {
  double latitude_deg = 0.0;   // of the local frame's origin (x north, y east, metres)
  double longitude_deg = 0.0;
};

struct VesselIdentity {
  std::uint32_t mmsi = 0;  // 9 digits; default 200000000 + id (MID 200: assigned to no country)
  std::string name;        // AIS name: up to 20 of AIS's six-bit characters; default "FLOTILLA <id>"
};

struct NmeaSpec {
  std::uint16_t udp_port = 10110;   // to 127.0.0.1
  std::uint16_t tcp_port = 0;       // a TCP server on 127.0.0.1 as well; 0: none
  std::int32_t own_ship = 1;        // the vessel whose GGA, RMC, HDT and VTG are sent
  double gps_period_s = 1.0;        // own ship's sentences, mission time
  double ais_position_period_s = 2.0;  // each vessel's AIS message 1
  double ais_static_period_s = 30.0;   // each vessel's AIS message 5 (also at the first report)
};

struct ShoreSpec {
  std::uint16_t view_port = 8090;  // the live web view on 127.0.0.1 (tools/flotilla run --view)
  bool has_origin = false;  // --nmea needs one
  GeodeticOrigin origin;
  NmeaSpec nmea;
  std::vector<VesselIdentity> identities;  // one per vessel, in order
};

}  // namespace flotilla
