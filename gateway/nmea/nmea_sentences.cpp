#include "gateway/nmea/nmea_sentences.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>

namespace flotilla::gateway::nmea {
namespace {

// "ddmm.mmmmm,N" (latitude) or "dddmm.mmmmm,E" (longitude).
std::string angle_field(double deg, bool latitude) {
  const char hemisphere = latitude ? (deg < 0 ? 'S' : 'N') : (deg < 0 ? 'W' : 'E');
  const double a = std::fabs(deg);
  int whole = static_cast<int>(a);
  double minutes = (a - whole) * 60.0;
  if (std::round(minutes * 1e5) >= 60.0 * 1e5) {  // 59.999996 would print as 60.00000
    ++whole;
    minutes = 0.0;
  }
  char out[32];
  std::snprintf(out, sizeof out, latitude ? "%02d%08.5f,%c" : "%03d%08.5f,%c", whole, minutes, hemisphere);
  return out;
}

std::string time_field(const UtcTime& t) {
  char out[16];
  std::snprintf(out, sizeof out, "%02d%02d%05.2f", t.hour, t.minute, t.second);
  return out;
}

std::string number(const char* format, double v) {
  char out[32];
  std::snprintf(out, sizeof out, format, v);
  return out;
}

}  // namespace

UtcTime utc_of(double unix_time_s) {
  const double whole = std::floor(unix_time_s);
  const std::time_t t = static_cast<std::time_t>(whole);
  std::tm tm{};
  gmtime_r(&t, &tm);
  UtcTime u;
  u.year = tm.tm_year + 1900;
  u.month = tm.tm_mon + 1;
  u.day = tm.tm_mday;
  u.hour = tm.tm_hour;
  u.minute = tm.tm_min;
  u.second = tm.tm_sec + (unix_time_s - whole);
  return u;
}

std::string iso_utc(const UtcTime& t) {
  char out[32];
  std::snprintf(out, sizeof out, "%04d-%02d-%02dT%02d:%02d:%02dZ", t.year, t.month, t.day, t.hour, t.minute,
                static_cast<int>(t.second));
  return out;
}

std::string sentence(char start, const std::string& body) {
  unsigned char sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X\r\n", sum);
  return std::string(1, start) + body + tail;
}

std::string gga(const UtcTime& utc, const GeoFix& fix) {
  return sentence('$', "GPGGA," + time_field(utc) + "," + angle_field(fix.latitude_deg, true) + "," +
                           angle_field(fix.longitude_deg, false) + ",1,08,0.9,0.0,M,0.0,M,,");
}

std::string rmc(const UtcTime& utc, const GeoFix& fix) {
  char date[8];
  std::snprintf(date, sizeof date, "%02d%02d%02d", utc.day, utc.month, utc.year % 100);
  return sentence('$', "GPRMC," + time_field(utc) + ",A," + angle_field(fix.latitude_deg, true) + "," +
                           angle_field(fix.longitude_deg, false) + "," + number("%.3f", fix.speed_mps * kKnotsPerMps) +
                           "," + number("%.2f", fix.course_deg) + "," + date + ",,,A");
}

std::string hdt(const GeoFix& fix) { return sentence('$', "HEHDT," + number("%.2f", fix.heading_deg) + ",T"); }

std::string vtg(const GeoFix& fix) {
  return sentence('$', "GPVTG," + number("%.2f", fix.course_deg) + ",T,,M," +
                           number("%.3f", fix.speed_mps * kKnotsPerMps) + ",N," + number("%.3f", fix.speed_mps * 3.6) +
                           ",K,A");
}

}  // namespace flotilla::gateway::nmea
