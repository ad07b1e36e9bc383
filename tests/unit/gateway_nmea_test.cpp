// gateway/nmea: the sentences' frames (gpsd decodes their content in tests/system/nmea_test.py):
// checksums, field formats and hemispheres, AIS payload lengths and fill bits, sentence lengths,
// the reporting ticks and the local frame's axes (x north, y east).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "gateway/nmea/ais_messages.hpp"
#include "gateway/nmea/nmea_sentences.hpp"
#include "gateway/nmea/shore_feed.hpp"

namespace {

using namespace flotilla::gateway::nmea;

std::vector<std::string> fields(const std::string& s) {
  std::vector<std::string> out(1);
  for (char c : s.substr(0, s.find('*'))) {
    if (c == ',') out.emplace_back();
    else out.back() += c;
  }
  return out;
}

TEST(NmeaSentences, ChecksumIsTheXorBetweenStartAndStar) {
  // The checksum of the NMEA standard's example GGA body.
  EXPECT_EQ(sentence('$', "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n");
}

TEST(NmeaSentences, PositionsHaveTheirHemispheresAndMinutesNeverReach60) {
  GeoFix fix;
  fix.latitude_deg = -(12.0 + 59.9999999 / 60.0);
  fix.longitude_deg = -0.5;
  const UtcTime utc = utc_of(1798149271.25);  // 2026-12-24 21:54:31.25
  const std::vector<std::string> f = fields(gga(utc, fix));
  EXPECT_EQ(f[1], "215431.25");
  EXPECT_EQ(f[2] + f[3], "1300.00000S");
  EXPECT_EQ(f[4] + f[5], "00030.00000W");
  EXPECT_EQ(fields(rmc(utc, fix))[9], "241226");
  EXPECT_EQ(iso_utc(utc), "2026-12-24T21:54:31Z");
}

TEST(AisMessages, PositionReportIs168BitsInOneSentence) {
  GeoFix fix;
  fix.latitude_deg = 63.44;
  fix.longitude_deg = 10.4;
  const std::string s = ais_position_report(257999001, fix, 7);
  const std::vector<std::string> f = fields(s);
  EXPECT_EQ(f[0] + f[1] + f[2], "!AIVDM11");
  EXPECT_EQ(f[5].size(), 28u);  // 168 / 6
  EXPECT_EQ(f[6], "0");
  EXPECT_EQ(f[5][0], '1');  // message type 1
}

TEST(AisMessages, StaticDataIs424BitsInTwoSentencesOfAtMost82Characters) {
  AisStatic d;
  d.mmsi = 257999001;
  d.name = "CS2 ALPHA";
  const std::vector<std::string> two = ais_static_data(d, 13);
  ASSERT_EQ(two.size(), 2u);
  const std::vector<std::string> a = fields(two[0]), b = fields(two[1]);
  EXPECT_EQ(a[1] + a[2] + a[3], "213");
  EXPECT_EQ(b[1] + b[2] + b[3], "223");
  EXPECT_EQ(a[5].size() + b[5].size(), 71u);  // 424 bits: 70 characters and 4 bits, 2 fill bits
  EXPECT_EQ(a[6] + b[6], "02");
  for (const std::string& s : two) EXPECT_LE(s.size() - 2, 82u) << s;  // without CR LF
}

flotilla::gateway::VesselTruth truth(std::int32_t id, std::uint64_t seq) {
  flotilla::gateway::VesselTruth t;
  t.vessel_id = id;
  t.seq = seq;
  return t;
}

TEST(ShoreFeed, ReportsFallOnWholePeriodsOfTicksOnce) {
  flotilla::ShoreSpec shore;
  shore.has_origin = true;
  shore.origin = {63.44, 10.4};
  shore.identities = {{257999001, "A"}, {257999002, "B"}};
  ShoreFeed feed(shore, 100.0);  // AIS every 200 ticks, static every 3000, GPS of vessel 1 every 100
  std::vector<std::string> out;
  for (std::uint64_t k : {0u, 0u, 50u, 100u, 199u, 200u, 200u}) feed.on_truth(truth(1, k), out);
  feed.on_truth(truth(2, 200), out);
  EXPECT_EQ(feed.sent(SentenceKind::kAisPosition), 3u);  // vessel 1 at 0 and 200, vessel 2 at 200
  EXPECT_EQ(feed.sent(SentenceKind::kAisStatic), 2u);    // each vessel's first report
  EXPECT_EQ(feed.sent(SentenceKind::kGga), 3u);          // vessel 1 at 0, 100, 200
  EXPECT_EQ(out.size(), 3u + 2u * 2u + 3u * 4u);
}

TEST(ShoreFeed, XIsNorthAndYIsEastAndCourseFollowsTheEarthFrameVelocity) {
  flotilla::ShoreSpec shore;
  shore.has_origin = true;
  shore.origin = {63.44, 10.4};
  shore.identities = {{257999001, "A"}};
  const ShoreFeed feed(shore, 100.0);
  flotilla::gateway::VesselTruth t = truth(1, 0);
  t.eta << 100.0, 0.0, M_PI / 2;  // 100 m north, heading east
  t.nu << 1.0, 0.0, 0.0;          // 1 m/s ahead: eastwards
  const GeoFix north = feed.fix_of(t);
  EXPECT_GT(north.latitude_deg, 63.44);
  EXPECT_NEAR(north.longitude_deg, 10.4, 1e-9);
  EXPECT_NEAR(north.course_deg, 90.0, 1e-9);
  EXPECT_NEAR(north.heading_deg, 90.0, 1e-9);
  EXPECT_NEAR(north.speed_mps, 1.0, 1e-12);
  t.eta << 0.0, 100.0, -M_PI / 2;
  const GeoFix east = feed.fix_of(t);
  EXPECT_GT(east.longitude_deg, 10.4);
  EXPECT_NEAR(east.heading_deg, 270.0, 1e-9);
}

}  // namespace
