// Compares two record streams' outputs tick by tick, bit for bit: a vessel's kTicks record (the
// outputs it recorded) or a replay's kOutputs stream (e.g. the Cortex-M7's), either way round.
//   compare_outputs A.flrc B.flrc [--json OUT.json]
// Prints whether they are bit-equal; if not, the first differing tick and field, and per output
// the number of differing ticks, the largest relative difference and the largest difference in
// units in the last place. Exit 0 bit-equal, 1 different, 2 unreadable or of different lengths.
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "file_stream.hpp"

namespace flotilla::port_tools {
namespace {

constexpr int kFields = 3 + 3 + kParameterCount;  // publish/mode/reasons, tau, Theta_hat

std::string field_name(int f) {
  static const char* const kHead[6] = {"publish_command", "mode", "mode_reasons", "tau_n[0]", "tau_n[1]", "tau_n[2]"};
  return f < 6 ? kHead[f] : "theta_hat[" + std::to_string(f - 6) + "]";
}

double field_value(const record::TickOutputs& o, int f) {
  switch (f) {
    case 0: return o.publish_command ? 1.0 : 0.0;
    case 1: return static_cast<double>(o.mode);
    case 2: return static_cast<double>(o.mode_reasons);
    default: return f < 6 ? o.tau_n(f - 3) : o.theta_hat(f - 6);
  }
}

std::int64_t ordered_bits(double v) {
  std::int64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  return bits < 0 ? INT64_MIN - bits : bits;  // monotonic in v, so differences count ulps
}

struct FieldStats {
  std::uint64_t differing = 0;
  double max_relative = 0.0;
  std::uint64_t max_ulps = 0;
};

struct Result {
  std::uint64_t ticks = 0;
  std::uint64_t differing_ticks = 0;
  std::uint64_t first_tick = 0;
  int first_field = -1;
  double first_a = 0.0, first_b = 0.0;
  FieldStats fields[kFields];
};

void compare_tick(std::uint64_t tick, const record::TickOutputs& a, const record::TickOutputs& b, Result& r) {
  bool differs = false;
  for (int f = 0; f < kFields; ++f) {
    const double x = field_value(a, f), y = field_value(b, f);
    if (std::memcmp(&x, &y, 8) == 0) continue;
    FieldStats& s = r.fields[f];
    ++s.differing;
    const double scale = std::fmax(std::fabs(x), std::fabs(y));
    const double rel = scale > 0.0 ? std::fabs(x - y) / scale : 0.0;
    s.max_relative = std::fmax(s.max_relative, rel);
    const std::int64_t d = ordered_bits(x) - ordered_bits(y);
    const std::uint64_t ulps = static_cast<std::uint64_t>(d < 0 ? -d : d);
    if (ulps > s.max_ulps) s.max_ulps = ulps;
    if (!differs && r.differing_ticks == 0) {
      r.first_tick = tick;
      r.first_field = f;
      r.first_a = x;
      r.first_b = y;
    }
    differs = true;
  }
  if (differs) ++r.differing_ticks;
}

// The result on stdout and, given a path, as JSON (nlohmann): ticks, differing_ticks, bit_equal and,
// if any differ, first_tick, first_field and per field its differing ticks, largest relative
// difference and ulps.
void print_result(const Result& r, const char* json_path) {
  std::printf("ticks compared: %llu, ticks with any differing bit: %llu\n",
              static_cast<unsigned long long>(r.ticks), static_cast<unsigned long long>(r.differing_ticks));
  nlohmann::ordered_json doc = {{"ticks", r.ticks}, {"differing_ticks", r.differing_ticks}, {"bit_equal", r.differing_ticks == 0}};
  if (r.differing_ticks == 0) {
    std::printf("BIT-EQUAL\n");
  } else {
    std::printf("first difference: tick %llu, %s: %.17g vs %.17g\n", static_cast<unsigned long long>(r.first_tick),
                field_name(r.first_field).c_str(), r.first_a, r.first_b);
    doc["first_tick"] = r.first_tick;
    doc["first_field"] = field_name(r.first_field);
    nlohmann::ordered_json fields = nlohmann::ordered_json::object();
    for (int f = 0; f < kFields; ++f) {
      const FieldStats& s = r.fields[f];
      if (s.differing == 0) continue;
      std::printf("  %-16s differs on %6llu ticks, max relative %.3e, max %llu ulp\n", field_name(f).c_str(),
                  static_cast<unsigned long long>(s.differing), s.max_relative, static_cast<unsigned long long>(s.max_ulps));
      fields[field_name(f)] = {{"differing_ticks", s.differing}, {"max_relative", s.max_relative}, {"max_ulps", s.max_ulps}};
    }
    doc["fields"] = fields;
    std::printf("DIFFERENT\n");
  }
  if (json_path == nullptr) return;
  std::ofstream file(json_path);
  file << doc.dump(2) << '\n';
}

int run(const char* path_a, const char* path_b, const char* json_path) {
  OutputsStream a(path_a), b(path_b);
  if (!a.ok() || !b.ok()) {
    std::fprintf(stderr, "compare_outputs: cannot read %s\n", !a.ok() ? path_a : path_b);
    return 2;
  }
  Result r;
  for (;;) {
    std::uint64_t ta = 0, tb = 0;
    record::TickOutputs oa, ob;
    const record::ReadStatus sa = a.next(ta, oa), sb = b.next(tb, ob);
    if (sa != record::ReadStatus::kOk || sb != record::ReadStatus::kOk) {
      if (sa != sb) {
        std::fprintf(stderr, "compare_outputs: the streams end differently after %llu ticks (%s, %s)\n",
                     static_cast<unsigned long long>(r.ticks), record::read_status_name(sa), record::read_status_name(sb));
        return 2;
      }
      break;
    }
    if (ta != tb) {
      std::fprintf(stderr, "compare_outputs: tick %llu against tick %llu\n", static_cast<unsigned long long>(ta),
                   static_cast<unsigned long long>(tb));
      return 2;
    }
    ++r.ticks;
    compare_tick(ta, oa, ob, r);
  }
  print_result(r, json_path);
  return r.differing_ticks == 0 ? 0 : 1;
}

}  // namespace
}  // namespace flotilla::port_tools

int main(int argc, char** argv) {
  if (argc != 3 && !(argc == 5 && std::strcmp(argv[3], "--json") == 0)) {
    std::fprintf(stderr, "usage: compare_outputs A.flrc B.flrc [--json OUT.json]\n");
    return 2;
  }
  return flotilla::port_tools::run(argv[1], argv[2], argc == 5 ? argv[4] : nullptr);
}
