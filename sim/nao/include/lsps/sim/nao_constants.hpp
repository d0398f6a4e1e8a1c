// The NAO's constants an executor model and the one-leg-stand task need (joint and speed limits,
// servo gains, the settled StandInit head height), in two ways:
//  * constants_from_tables(): from the reference tables the plant itself is built from, without
//    Simbody and without building a plant (a controller whose plant is across a CAN bus);
//  * constants_of(plant): from a plant that was built anyway (sim::PlantBus's own plant).
// tests/sim/nao_constants_test.cpp checks that both agree.
#pragma once

#include <array>

#include "lsps/sim/nao_joints.hpp"
#include "lsps/sim/nao_plant.hpp"

namespace lsps::sim {

struct NaoPlantConstants {
  std::array<double, kNaoJoints> lower_rad{}, upper_rad{}, max_velocity_rad_s{};  // bus order
  NaoGains gains{};
  double standinit_head_m = 0.0;  // HeadPitch axis above the floor after the StandInit settle
};

// The settled StandInit head height is a simulation result (contact compliance and servo sag under
// gravity), not a table entry: this is NaoPlant's value with the default NaoPlantConfig, measured
// and written down here so that a controller needs no plant to know it. Other configurations move
// it by micrometres (measured: control periods 2 to 20 ms within 0.04 um, the V6 head +0.6 um, a
// 1 ms integrator step -1.8 um); it only scales the task's head_fraction metric. The unit test
// builds a NaoPlant and fails if the plant and this number part, so it cannot drift silently
// (the composite-rigid-body stepper of 2026-12 moved it by +0.02 um: 0.44541682975277597 before).
inline constexpr double kSettledStandInitHeadHeight_m = 0.44541685135265907;

// Limits and speed limits from the joint table in config.data_dir (V6 or V5 links do not matter:
// the joints are the same), the gains of config.gains, the head height above. Throws
// std::runtime_error as load_nao_reference() does for a missing or broken table.
NaoPlantConstants constants_from_tables(const NaoPlantConfig& config = NaoPlantConfig{});

// The same constants read off a built plant; the head height is its sensors' (call it right after
// construction or reset(), as a stepped plant reports where it is now).
NaoPlantConstants constants_of(const NaoPlant& plant);

}  // namespace lsps::sim
