// The vessel model (vessel_model: CyberShip II's rigid body, added mass and damping) and the
// disturbance (disturbance: the earth-frame force of eq. (37)).
#include <array>
#include <string>
#include <vector>

#include "common/config/section_readers.hpp"

namespace flotilla::scenario_yaml {
namespace {

constexpr Range kCoefficient = symmetric(1e9);  // hydrodynamic coefficients, SI

struct CoefficientKey {
  const char* key;
  double VesselParameters::*member;
  Range range;
};

const std::array<CoefficientKey, 23> kVesselKeys{{
    {"mass_kg", &VesselParameters::mass_kg, positive(1e8)},
    {"yaw_inertia_kg_m2", &VesselParameters::yaw_inertia_kgm2, positive(1e12)},
    {"x_g_m", &VesselParameters::x_g_m, symmetric(100.0)},
    {"x_udot_kg", &VesselParameters::x_udot, kCoefficient},
    {"y_vdot_kg", &VesselParameters::y_vdot, kCoefficient},
    {"y_rdot_kg_m", &VesselParameters::y_rdot, kCoefficient},
    {"n_vdot_kg_m", &VesselParameters::n_vdot, kCoefficient},
    {"n_rdot_kg_m2", &VesselParameters::n_rdot, kCoefficient},
    {"x_u_kg_per_s", &VesselParameters::x_u, kCoefficient},
    {"x_absu_u_kg_per_m", &VesselParameters::x_absu_u, kCoefficient},
    {"x_uuu_kg_s_per_m2", &VesselParameters::x_uuu, kCoefficient},
    {"y_v_kg_per_s", &VesselParameters::y_v, kCoefficient},
    {"y_absv_v_kg_per_m", &VesselParameters::y_absv_v, kCoefficient},
    {"y_absr_v_kg", &VesselParameters::y_absr_v, kCoefficient},
    {"y_r_kg_m_per_s", &VesselParameters::y_r, kCoefficient},
    {"y_absv_r_kg", &VesselParameters::y_absv_r, kCoefficient},
    {"y_absr_r_kg_m", &VesselParameters::y_absr_r, kCoefficient},
    {"n_v_kg_m_per_s", &VesselParameters::n_v, kCoefficient},
    {"n_absv_v_kg", &VesselParameters::n_absv_v, kCoefficient},
    {"n_absr_v_kg_m", &VesselParameters::n_absr_v, kCoefficient},
    {"n_r_kg_m2_per_s", &VesselParameters::n_r, kCoefficient},
    {"n_absv_r_kg_m", &VesselParameters::n_absv_r, kCoefficient},
    {"n_absr_r_kg_m2", &VesselParameters::n_absr_r, kCoefficient},
}};

}  // namespace

VesselParameters read_vessel_model(const Field& field) {
  std::vector<std::string> keys;
  for (const CoefficientKey& entry : kVesselKeys) keys.emplace_back(entry.key);
  const Section section(field, keys);
  VesselParameters p;
  for (const CoefficientKey& entry : kVesselKeys) p.*entry.member = section[entry.key].number(entry.range);

  // M (rigid body plus added mass) must be symmetric positive definite.
  const double m11 = p.mass_kg - p.x_udot;
  const double m22 = p.mass_kg - p.y_vdot;
  const double m23 = p.mass_kg * p.x_g_m - p.y_rdot;
  const double m33 = p.yaw_inertia_kgm2 - p.n_rdot;
  if (!(m11 > 0.0 && m22 > 0.0 && m33 > 0.0 && m22 * m33 - m23 * m23 > 0.0)) {
    fail(section.path(),
         "the mass matrix is not positive definite (m11 = " + format_rounded(m11) + ", m22 = " +
             format_rounded(m22) + ", m23 = " + format_rounded(m23) + ", m33 = " + format_rounded(m33) + ")",
         "mass_kg - x_udot_kg > 0, mass_kg - y_vdot_kg > 0, yaw_inertia_kg_m2 - n_rdot_kg_m2 > 0 and "
         "m22 m33 > m23^2 with m23 = mass_kg x_g_m - y_rdot_kg_m");
  }
  return p;
}

DisturbanceSpec read_disturbance(const Field& field) {
  const Section section(field, {"earth_force_x_terms"});
  const std::vector<Field> terms =
      section["earth_force_x_terms"].items(0, DisturbanceSpec::kMaxTerms,
                                           "a list of 0 to " + std::to_string(DisturbanceSpec::kMaxTerms) +
                                               " maps with keys bias_n, amplitude_n, frequency_radps");
  DisturbanceSpec spec;
  for (const Field& item : terms) {
    const Section term(item, {"bias_n", "amplitude_n", "frequency_radps"});
    DisturbanceTerm& out = spec.earth_force_x_terms[static_cast<std::size_t>(spec.term_count++)];
    out.bias_n = term["bias_n"].number(symmetric(1e6));
    out.amplitude_n = term["amplitude_n"].number(symmetric(1e6));
    out.frequency_radps = term["frequency_radps"].number(closed(0.0, 1e3));
  }
  return spec;
}

}  // namespace flotilla::scenario_yaml
