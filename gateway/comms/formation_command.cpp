#include "gateway/comms/formation_command.hpp"

#include <algorithm>

namespace flotilla::gateway {

std::uint8_t reference_kind_code(ReferenceKind kind) {
  switch (kind) {
    case ReferenceKind::kSinusoid:
      return 0;
    case ReferenceKind::kStraightLine:
      return 1;
    case ReferenceKind::kCircle:
      return 2;
  }
  return 0;
}

msg::FormationCommand make_formation_command(const GatewayConfig& config, std::uint32_t epoch,
                                             std::uint8_t mission_state) {
  msg::FormationCommand command;  // value-initialised: every unused slot is zero
  command.epoch(epoch);
  command.mission_state(mission_state);
  const std::size_t vessel_count = std::min<std::size_t>(static_cast<std::size_t>(std::max(config.vessel_count, 0)),
                                                         command.phases()[0].offsets_m().size());
  command.vessel_count(static_cast<std::uint16_t>(vessel_count));
  command.duration_s(config.duration_s);

  const ReferenceSpec& ref = config.reference;
  command.reference_kind(reference_kind_code(ref.kind));
  command.reference_origin_m({ref.origin_m(0), ref.origin_m(1)});
  command.reference_speed_mps(ref.speed_mps);
  command.reference_amplitude_m(ref.amplitude_m);
  command.reference_angular_frequency_radps(ref.angular_frequency_radps);
  command.reference_course_rad(ref.course_rad);
  command.reference_radius_m(ref.radius_m);

  const std::size_t phase_count = std::min<std::size_t>(
      static_cast<std::size_t>(std::max(config.formation.phase_count, 0)), command.phases().size());
  command.phase_count(static_cast<std::uint16_t>(phase_count));
  for (std::size_t k = 0; k < phase_count; ++k) {
    const FormationPhase& phase = config.formation.phases[k];
    msg::FormationPhase& out = command.phases()[k];
    out.effective_from_s(phase.effective_from_s);
    for (std::size_t i = 0; i < vessel_count; ++i) {
      out.offsets_m()[i][0] = phase.offsets_m[i](0);
      out.offsets_m()[i][1] = phase.offsets_m[i](1);
    }
  }
  return command;
}

}  // namespace flotilla::gateway
