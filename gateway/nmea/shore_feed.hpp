// What the shore side sends chart plotters, from the plant's truth (pure: the standard library and
// GeographicLib): each vessel's AIS position report every `ais_position_period_s` of mission time
// and its static data at its first report and every `ais_static_period_s`; the own ship's GGA,
// RMC, HDT and VTG every `gps_period_s`. A sample is reported when its tick is a whole multiple of
// the period (so the reports fall on the ticks trajectory.csv samples, for periods that are whole
// multiples of output.sample_period_s) and is newer than the vessel's last report.
//
// The local frame: x north, y east (metres), heading psi from north towards east; positions to
// latitude and longitude by GeographicLib's LocalCartesian at the scenario's geodetic origin (on
// the WGS84 ellipsoid, height 0). Course and speed over ground from the earth-frame velocity
// R(psi) nu; rate of turn from r. UTC of mission time t: utc_at_mission_start_s + t.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/shore_spec.hpp"
#include "gateway/nmea/nmea_sentences.hpp"
#include "gateway/recording/truth_assembler.hpp"

namespace GeographicLib {
class LocalCartesian;
}

namespace flotilla::gateway::nmea {

// Sentences sent so far, by kind.
enum class SentenceKind : std::uint8_t { kGga, kRmc, kHdt, kVtg, kAisPosition, kAisStatic };
inline constexpr std::size_t kSentenceKinds = 6;

class ShoreFeed {
 public:
  // `shore.has_origin` must be true; identities hold one entry per vessel.
  ShoreFeed(const ShoreSpec& shore, double control_rate_hz);
  ~ShoreFeed();
  ShoreFeed(const ShoreFeed&) = delete;
  ShoreFeed& operator=(const ShoreFeed&) = delete;

  void set_utc_at_mission_start(double unix_time_s) { utc0_s_ = unix_time_s; }

  // The sentences `truth` makes due (none if it is not a reporting tick), appended to `out`.
  void on_truth(const VesselTruth& truth, std::vector<std::string>& out);

  GeoFix fix_of(const VesselTruth& truth) const;
  std::uint64_t sent(SentenceKind kind) const { return sent_[static_cast<std::size_t>(kind)]; }
  std::string counts_text() const;  // "61 GGA, 61 RMC, ..., 12 AIS message 5 (24 sentences)"

 private:
  struct VesselState {
    std::int64_t last_ais_seq = -1, last_static_seq = -1, last_gps_seq = -1;
  };
  bool due(std::uint64_t seq, std::int64_t& last, std::uint64_t period_ticks) const;
  void count(SentenceKind kind) { ++sent_[static_cast<std::size_t>(kind)]; }

  ShoreSpec shore_;
  std::unique_ptr<GeographicLib::LocalCartesian> frame_;
  std::uint64_t ais_ticks_, static_ticks_, gps_ticks_;
  double control_rate_hz_;
  double utc0_s_ = 0.0;
  std::vector<VesselState> vessels_;
  std::array<std::uint64_t, kSentenceKinds> sent_{};
  int static_sequence_ = 0;
};

}  // namespace flotilla::gateway::nmea
