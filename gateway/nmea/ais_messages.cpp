#include "gateway/nmea/ais_messages.hpp"

#include <algorithm>
#include <cmath>

namespace flotilla::gateway::nmea {
namespace {

class Bits {
 public:
  // The low `n` bits of `value` (two's complement for a negative one), most significant first.
  Bits& put(std::int64_t value, int n) {
    for (int k = n - 1; k >= 0; --k) bits_.push_back(static_cast<bool>((static_cast<std::uint64_t>(value) >> k) & 1u));
    return *this;
  }
  // Six-bit text, padded with '@' (0) to `chars` characters.
  Bits& text(const std::string& s, std::size_t chars) {
    for (std::size_t k = 0; k < chars; ++k) {
      const char c = k < s.size() ? s[k] : '@';
      put(c >= '@' ? c - '@' : c, 6);
    }
    return *this;
  }
  std::size_t size() const { return bits_.size(); }
  // The armoured payload: six bits a character, 0-39 as '0'-'W', 40-63 as '`'-'w'.
  std::string armoured() const {
    std::string out;
    for (std::size_t at = 0; at < bits_.size(); at += 6) {
      int v = 0;
      for (std::size_t k = at; k < at + 6; ++k) v = (v << 1) | (k < bits_.size() && bits_[k] ? 1 : 0);
      out.push_back(static_cast<char>(v < 40 ? v + 48 : v + 56));
    }
    return out;
  }
  int fill_bits() const { return static_cast<int>((6 - bits_.size() % 6) % 6); }

 private:
  std::vector<bool> bits_;
};

long rounded(double v) { return std::lround(v); }

}  // namespace

std::string ais_position_report(std::uint32_t mmsi, const GeoFix& fix, int utc_second) {
  const double rot = fix.rate_of_turn_deg_per_min;
  const long rot_field = std::clamp(rounded(std::copysign(4.733 * std::sqrt(std::fabs(rot)), rot)), -126L, 126L);
  const long sog = std::min(rounded(fix.speed_mps * kKnotsPerMps * 10.0), 1022L);  // 1023: not available
  Bits b;
  b.put(1, 6).put(0, 2).put(mmsi, 30).put(0, 4).put(rot_field, 8).put(sog, 10).put(1, 1)
      .put(rounded(fix.longitude_deg * 600000.0), 28).put(rounded(fix.latitude_deg * 600000.0), 27)
      .put(rounded(fix.course_deg * 10.0) % 3600, 12).put(rounded(fix.heading_deg) % 360, 9).put(utc_second % 60, 6)
      .put(0, 2).put(0, 3).put(0, 1).put(0, 19);
  return sentence('!', "AIVDM,1,1,,A," + b.armoured() + "," + std::to_string(b.fill_bits()));
}

std::vector<std::string> ais_static_data(const AisStatic& d, int sequential_id) {
  Bits b;
  b.put(5, 6).put(0, 2).put(d.mmsi, 30).put(0, 2).put(0, 30).text(d.call_sign, 7).text(d.name, 20)
      .put(d.ship_type, 8).put(d.to_bow_m, 9).put(d.to_stern_m, 9).put(d.to_port_m, 6).put(d.to_starboard_m, 6)
      .put(1, 4).put(0, 4).put(0, 5).put(24, 5).put(60, 6).put(rounded(d.draught_m * 10.0), 8).text("", 20)
      .put(0, 1).put(0, 1);
  const std::string payload = b.armoured();  // 71 characters
  const std::string id = std::to_string(sequential_id % 10);
  constexpr std::size_t kFirst = 60;  // keeps each sentence within NMEA's 82 characters
  return {sentence('!', "AIVDM,2,1," + id + ",A," + payload.substr(0, kFirst) + ",0"),
          sentence('!', "AIVDM,2,2," + id + ",A," + payload.substr(kFirst) + "," + std::to_string(b.fill_bits()))};
}

}  // namespace flotilla::gateway::nmea
