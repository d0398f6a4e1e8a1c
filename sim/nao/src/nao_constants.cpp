// The NAO's constants from the tables (no Simbody, no plant) or from a built plant.
#include "lsps/sim/nao_constants.hpp"

#include "lsps/sim/nao_data.hpp"

namespace lsps::sim {

NaoPlantConstants constants_from_tables(const NaoPlantConfig& config) {
  // The rows the plant's model reads (nao_model.cpp): the bus joint of each name, in bus order.
  const NaoReferenceData data = load_nao_reference(config.data_dir, config.v6_head);
  NaoPlantConstants k;
  for (int j = 0; j < kNaoJoints; ++j) {
    const NaoJointRow& row = data.joint(kNaoJointNames[static_cast<std::size_t>(j)]);
    k.lower_rad[static_cast<std::size_t>(j)] = row.lower_rad;
    k.upper_rad[static_cast<std::size_t>(j)] = row.upper_rad;
    k.max_velocity_rad_s[static_cast<std::size_t>(j)] = row.max_velocity_rad_s;
  }
  k.gains = config.gains;
  k.standinit_head_m = kSettledStandInitHeadHeight_m;
  return k;
}

NaoPlantConstants constants_of(const NaoPlant& plant) {
  NaoPlantConstants k;
  k.lower_rad = plant.lower_limits_rad();
  k.upper_rad = plant.upper_limits_rad();
  k.max_velocity_rad_s = plant.max_velocity_rad_s();
  k.gains = plant.config().gains;
  // The settled StandInit head height: the plant's sensors hold it right after construction or
  // reset() (a stepped plant reports where it is now).
  k.standinit_head_m = plant.sensors().head_height_m;
  return k;
}

}  // namespace lsps::sim
