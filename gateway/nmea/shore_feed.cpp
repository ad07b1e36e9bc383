#include "gateway/nmea/shore_feed.hpp"

#include <GeographicLib/LocalCartesian.hpp>

#include <algorithm>
#include <cmath>

#include "gateway/nmea/ais_messages.hpp"

namespace flotilla::gateway::nmea {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;

double degrees_0_360(double rad) {
  const double deg = std::fmod(rad * kDegPerRad, 360.0);
  return deg < 0.0 ? deg + 360.0 : deg;
}

std::uint64_t ticks_of(double period_s, double rate_hz) {
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(period_s * rate_hz)));
}

}  // namespace

ShoreFeed::ShoreFeed(const ShoreSpec& shore, double control_rate_hz)
    : shore_(shore),
      frame_(std::make_unique<GeographicLib::LocalCartesian>(shore.origin.latitude_deg, shore.origin.longitude_deg, 0.0)),
      ais_ticks_(ticks_of(shore.nmea.ais_position_period_s, control_rate_hz)),
      static_ticks_(ticks_of(shore.nmea.ais_static_period_s, control_rate_hz)),
      gps_ticks_(ticks_of(shore.nmea.gps_period_s, control_rate_hz)),
      control_rate_hz_(control_rate_hz),
      vessels_(shore.identities.size()) {}

ShoreFeed::~ShoreFeed() = default;

GeoFix ShoreFeed::fix_of(const VesselTruth& t) const {
  GeoFix fix;
  double height = 0.0;
  frame_->Reverse(t.eta.y(), t.eta.x(), 0.0, fix.latitude_deg, fix.longitude_deg, height);  // east, north, up
  const double psi = t.eta.z();
  const double north_mps = std::cos(psi) * t.nu.x() - std::sin(psi) * t.nu.y();
  const double east_mps = std::sin(psi) * t.nu.x() + std::cos(psi) * t.nu.y();
  fix.speed_mps = std::hypot(north_mps, east_mps);
  fix.course_deg = degrees_0_360(std::atan2(east_mps, north_mps));
  fix.heading_deg = degrees_0_360(psi);
  fix.rate_of_turn_deg_per_min = t.nu.z() * kDegPerRad * 60.0;
  return fix;
}

bool ShoreFeed::due(std::uint64_t seq, std::int64_t& last, std::uint64_t period_ticks) const {
  if (seq % period_ticks != 0 || static_cast<std::int64_t>(seq) <= last) return false;
  last = static_cast<std::int64_t>(seq);
  return true;
}

void ShoreFeed::on_truth(const VesselTruth& t, std::vector<std::string>& out) {
  if (t.vessel_id < 1 || static_cast<std::size_t>(t.vessel_id) > vessels_.size()) return;
  VesselState& v = vessels_[static_cast<std::size_t>(t.vessel_id - 1)];
  const VesselIdentity& id = shore_.identities[static_cast<std::size_t>(t.vessel_id - 1)];
  const bool ais = due(t.seq, v.last_ais_seq, ais_ticks_);
  const bool gps = t.vessel_id == shore_.nmea.own_ship && due(t.seq, v.last_gps_seq, gps_ticks_);
  if (!ais && !gps) return;  // most ticks: nothing to convert
  const double utc_s = utc0_s_ + static_cast<double>(t.seq) / control_rate_hz_;
  const GeoFix fix = fix_of(t);
  if (ais) {
    out.push_back(ais_position_report(id.mmsi, fix, static_cast<int>(std::fmod(std::floor(utc_s), 60.0))));
    count(SentenceKind::kAisPosition);
    if (v.last_static_seq < 0 || t.seq >= static_cast<std::uint64_t>(v.last_static_seq) + static_ticks_) {
      v.last_static_seq = static_cast<std::int64_t>(t.seq);
      AisStatic data;  // CyberShip II, the paper's model ship: 1.255 m long, 0.29 m wide
      data.mmsi = id.mmsi;
      data.name = id.name;
      data.call_sign = "FLT" + std::to_string(t.vessel_id);
      data.ship_type = 37;  // pleasure craft: the nearest AIS has to a model ship
      data.to_bow_m = 1;
      data.to_port_m = data.to_starboard_m = 0;
      data.draught_m = 0.1;
      const std::vector<std::string> two = ais_static_data(data, static_sequence_++);
      out.insert(out.end(), two.begin(), two.end());
      count(SentenceKind::kAisStatic);
    }
  }
  if (gps) {
    const UtcTime utc = utc_of(utc_s);
    out.push_back(gga(utc, fix));
    out.push_back(rmc(utc, fix));
    out.push_back(hdt(fix));
    out.push_back(vtg(fix));
    for (SentenceKind k : {SentenceKind::kGga, SentenceKind::kRmc, SentenceKind::kHdt, SentenceKind::kVtg}) count(k);
  }
}

std::string ShoreFeed::counts_text() const {
  const auto n = [this](SentenceKind k) { return std::to_string(sent(k)); };
  return n(SentenceKind::kGga) + " GGA, " + n(SentenceKind::kRmc) + " RMC, " + n(SentenceKind::kHdt) + " HDT, " +
         n(SentenceKind::kVtg) + " VTG, " + n(SentenceKind::kAisPosition) + " AIS message 1, " +
         n(SentenceKind::kAisStatic) + " AIS message 5 (" + std::to_string(2 * sent(SentenceKind::kAisStatic)) +
         " sentences)";
}

}  // namespace flotilla::gateway::nmea
