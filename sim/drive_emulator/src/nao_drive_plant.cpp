// The Simbody NAO (sim::NaoPlant) as a plant of lsps-drive-emu: plant "nao", 25 drives in the bus
// joint order of sim/nao (NaoJoint), one control period per lockstep cycle (--dt = the period).
// Linked into the lsps-drive-emu program only (the emulator library does not depend on Simbody);
// it registers itself before main() runs. One NaoPlant, one Simbody System, in the emulator's own
// thread: Simbody allocates per step, which is fine here, on the far side of the bus.
#include <cmath>
#include <exception>
#include <memory>
#include <string>

#include "lsps/hal/joint_bus.hpp"
#include "lsps/sim/drive_emulator/plant_factory.hpp"
#include "lsps/sim/nao_plant.hpp"

namespace lsps::sim {
namespace {

class NaoDrivePlant final : public Plant {
 public:
  explicit NaoDrivePlant(const NaoPlantConfig& config) : plant_(config) { refresh(); }

  int joints() const noexcept override { return kNaoJoints; }

  void step(const ServoTarget* targets, double /*dt_s: the plant's control period, checked at construction*/) override {
    hal::JointCommand cmd;
    cmd.joints = kNaoJoints;
    for (int j = 0; j < kNaoJoints; ++j) {
      const auto k = static_cast<std::size_t>(j);
      const ServoTarget& t = targets[j];
      // A disabled drive applies no torque: the servo law with zero gains and no feed-forward.
      // NaoPlant clamps the torque to the joint's own (URDF) effort, which is inside any drive
      // range; the drive's wider range is not applied twice.
      cmd.joint[k] = t.enabled ? t.command : hal::MitCommand{state_.position_rad[k], 0.0, 0.0, 0.0, 0.0};
    }
    try {
      plant_.step(cmd);
      failed_ = false;
    } catch (const std::exception&) {
      // The integrator gave up (a violent motion drove the state to NaN): back to StandInit, and
      // the sensor frames of this step carry NaN, so the controller rejects the episode (counted).
      plant_.reset();
      failed_ = true;
    }
    refresh();
  }

  double position_rad(int j) const noexcept override { return state_.position_rad[static_cast<std::size_t>(j)]; }
  double velocity_rad_s(int j) const noexcept override { return state_.velocity_rad_s[static_cast<std::size_t>(j)]; }
  double effort_Nm(int j) const noexcept override { return state_.effort_Nm[static_cast<std::size_t>(j)]; }

  bool reset() override {
    plant_.reset();
    failed_ = false;
    refresh();
    return true;
  }

  bool sensor_readings(sensor::Readings& r) const override {
    const NaoSensors& s = plant_.sensors();
    const double nan = std::nan("");
    r.head_height_m = failed_ ? nan : s.head_height_m;
    r.com_height_m = failed_ ? nan : s.com_m[2];
    r.right_sole_mean_m = failed_ ? nan : s.right_foot_mean_height_m;
    r.right_sole_min_m = failed_ ? nan : s.right_foot_height_m;
    r.left_sole_mean_m = failed_ ? nan : s.left_foot_mean_height_m;
    r.left_sole_min_m = failed_ ? nan : s.left_foot_height_m;
    r.right_sole_force_N = failed_ ? nan : s.right_sole_force_N;
    r.left_sole_force_N = failed_ ? nan : s.left_sole_force_N;
    return true;
  }

 private:
  void refresh() { plant_.read(state_); }

  NaoPlant plant_;
  hal::JointState state_{};
  bool failed_ = false;
};

std::unique_ptr<Plant> make_nao_drive_plant(const PlantOptions& o, std::string& error) {
  if (o.joints != kNaoJoints) {
    error = "nao: the NAO has " + std::to_string(kNaoJoints) + " bus joints; map exactly that many drives (got " +
            std::to_string(o.joints) + ")";
    return nullptr;
  }
  // The NAO steps whole control periods; --dt must be one of them.
  if (!(o.dt_s >= 0.002) || std::fabs(std::remainder(o.dt_s, 0.002)) > 1e-9) {
    error = "nao: --dt must be the control period, a multiple of the 2 ms integrator step (e.g. 0.01)";
    return nullptr;
  }
  NaoPlantConfig config;
  config.control_period_s = o.dt_s;
  if (!o.model_file.empty()) config.data_dir = o.model_file;
  try {
    return std::make_unique<NaoDrivePlant>(config);
  } catch (const std::exception& e) {
    error = std::string("nao: ") + e.what();
    return nullptr;
  }
}

[[maybe_unused]] const bool registered = (register_plant("nao", make_nao_drive_plant), true);

}  // namespace
}  // namespace lsps::sim
