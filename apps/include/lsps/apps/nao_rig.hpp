// Task nao-stand (sim::OneLegStand's reward on the Simbody NAO). Built only when sim/nao is.
#pragma once

#include <string>
#include <vector>

#include "lsps/apps/rig.hpp"

namespace lsps::sim {
struct OneLegStandReward;
}

namespace lsps::apps {

// backend sim: the plant in its own thread behind a lockstep JointBus.
TaskRig make_nao_sim_rig(const Settings& s);
// backend can: 25 MIT-mode drives on can.interface plus the task-sensor frames (lsps-drive-emu
// --plant nao --sensor-frames; layout in sim/drive_emulator/README.md). Built only with hal.
TaskRig make_nao_can_rig(const Settings& s);
// End-of-episode metrics of nao-stand, in order (success: right foot's lowest corner >= 5 cm and
// head >= 95 % of the StandInit height).
std::vector<std::string> nao_metric_names();
sim::OneLegStandReward nao_reward(const Settings& s);

}  // namespace lsps::apps
