// Compile-time checks that the IDL's bounded arrays (idl/flotilla.idl, generated into flotilla.h)
// hold exactly the capacities of common/fleet_capacity.hpp, and that the IDL's count and id
// fields can carry them. A change on one side only fails the build of flotilla_dds here.
#include <array>
#include <cstdint>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>

#include "common/fleet_capacity.hpp"
#include "flotilla.h"

namespace flotilla::dds {
namespace {

namespace msg = ::flotilla::msg;

// The std::array size and element type of what a generated accessor returns.
template <typename T>
using Accessed = std::remove_cv_t<std::remove_reference_t<T>>;
template <typename Member>
constexpr std::size_t extent_of() {
  return std::tuple_size<Accessed<Member>>::value;
}
template <typename Member>
using Element = typename Accessed<Member>::value_type;

using PhasesArray = decltype(std::declval<const msg::FormationCommand&>().phases());
using OffsetsArray = decltype(std::declval<const msg::FormationPhase&>().offsets_m());
using NeighbourIdsArray = decltype(std::declval<const msg::Telemetry&>().neighbour_ids());
using NeighbourAgesArray = decltype(std::declval<const msg::Telemetry&>().neighbour_age_s());
using VesselCountField = decltype(std::declval<const msg::FormationCommand&>().vessel_count());
using PhaseCountField = decltype(std::declval<const msg::FormationCommand&>().phase_count());
using NeighbourCountField = decltype(std::declval<const msg::Telemetry&>().neighbour_count());
using ObstacleCountField = decltype(std::declval<const msg::Telemetry&>().obstacle_count());
using SensorVesselIdField = decltype(std::declval<const msg::SensorState&>().vessel_id());
using NavVesselIdField = decltype(std::declval<const msg::NavState&>().vessel_id());

template <typename Field>
constexpr bool holds(long long value) {
  using T = Accessed<Field>;
  return value >= 0 && static_cast<unsigned long long>(value) <= static_cast<unsigned long long>(std::numeric_limits<T>::max());
}

static_assert(extent_of<PhasesArray>() == static_cast<std::size_t>(kMaxFormationPhases),
              "FormationCommand.phases[] of the IDL differs from kMaxFormationPhases");
static_assert(extent_of<OffsetsArray>() == static_cast<std::size_t>(kMaxVessels),
              "FormationPhase.offsets_m[] of the IDL differs from kMaxVessels");
static_assert(extent_of<Element<OffsetsArray>>() == 2, "FormationPhase.offsets_m[][2]: an (x, y) offset");
static_assert(extent_of<NeighbourIdsArray>() == static_cast<std::size_t>(kMaxNeighbours),
              "Telemetry.neighbour_ids[] of the IDL differs from kMaxNeighbours");
static_assert(extent_of<NeighbourAgesArray>() == static_cast<std::size_t>(kMaxNeighbours),
              "Telemetry.neighbour_age_s[] of the IDL differs from kMaxNeighbours");
static_assert(std::is_same_v<Element<NeighbourIdsArray>, std::int32_t>, "Telemetry.neighbour_ids[]: vessel ids (long)");

static_assert(holds<VesselCountField>(kMaxVessels), "FormationCommand.vessel_count cannot carry kMaxVessels");
static_assert(holds<PhaseCountField>(kMaxFormationPhases), "FormationCommand.phase_count cannot carry kMaxFormationPhases");
static_assert(holds<NeighbourCountField>(kMaxNeighbours), "Telemetry.neighbour_count cannot carry kMaxNeighbours");
static_assert(holds<ObstacleCountField>(kMaxNeighbours), "Telemetry.obstacle_count cannot carry kMaxNeighbours");
static_assert(holds<SensorVesselIdField>(kMaxVessels) && holds<NavVesselIdField>(kMaxVessels),
              "the vessel_id keys cannot carry kMaxVessels");

}  // namespace
}  // namespace flotilla::dds
