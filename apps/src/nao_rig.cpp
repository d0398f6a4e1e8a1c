// Task nao-stand: sim::OneLegStandTask on the Simbody NAO in-process (sim::PlantBus, lockstep with
// a virtual clock, or paced in real time) or over SocketCAN (lsps-drive-emu --plant nao
// --sensor-frames, or a robot with such sensor boards).
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "lsps/apps/rig.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/sim/filmstrip.hpp"
#include "lsps/sim/nao_constants.hpp"
#include "lsps/sim/one_leg_stand.hpp"
#include "lsps/sim/one_leg_stand_task.hpp"
#include "lsps/sim/plant_bus.hpp"
#ifdef LSPS_APPS_HAVE_HAL
#include <poll.h>

#include "can_rig_parts.hpp"
#include "lsps/sim/drive_emulator/sensor_protocol.hpp"
#include "lsps/sim/nao_can_bus.hpp"
#endif

namespace lsps::apps {
namespace {

#ifdef LSPS_APPS_HAVE_HAL
namespace sensor = sim::sensor;
using sim::CanSensorAccess;
using sim::NaoCanBus;
using sim::SensorCounters;

struct NaoCanParts {
  hal::can::RawCanSocket sensors;
  std::unique_ptr<CanSensorAccess> source;  // the task's sensors, read from the bus
};
#endif

sim::OneLegStandReward nao_reward(const Settings& s) {
  sim::OneLegStandReward r;
  if (s.nao.alpha > 0.0) r.alpha_per_m = s.nao.alpha;
  if (s.nao.beta > 0.0) r.beta_per_m = s.nao.beta;
  if (s.nao.gamma > 0.0) r.gamma_per_m = s.nao.gamma;
  if (s.nao.right_foot_max_m > 0.0) r.right_foot_max_m = s.nao.right_foot_max_m;
  if (s.nao.head_max_m > 0.0) r.head_max_m = s.nao.head_max_m;
  if (s.nao.head_low_m > 0.0) r.head_low_m = s.nao.head_low_m;
  r.alpha_low_per_m = s.nao.alpha_low;
  r.right_foot_lowest_share = s.nao.right_foot_lowest_share;
  r.load_share_weight = s.nao.load_share_weight;
  return r;
}

// The executor's model with the NAO's limits and StandInit, increments as actions (the paper):
// sim::set_one_leg_stand_actions, the same the offline runner (filmstrip, benchmarks) uses.
Rig nao_rig_base(const Settings& s, const sim::NaoPlantConstants& k) {
  Rig rig;
  rig.model = base_executor_model(s);
  if (const rt::Status st = sim::set_one_leg_stand_actions(*rig.model, k); !rt::ok(st))
    throw std::runtime_error(std::string("NAO executor model: ") + rt::to_string(st));
  rig.model->hold_steps = hold_steps(s);
  rig.shape = task_shape(s);
  rig.metric_names.assign(std::begin(sim::kOneLegStandMetricNames), std::end(sim::kOneLegStandMetricNames));
  rig.primary_metric = "right_foot_min_m";
  rig.lockstep = s.rt.clock != "steady";
  return rig;
}

sim::NaoPlantConfig plant_config(const Settings& s) {
  sim::NaoPlantConfig pc;
  pc.control_period_s = 1.0 / s.rt.control_rate_hz;
  return pc;
}

}  // namespace

Rig make_nao_sim_rig(const Settings& s) {
  sim::PlantBusConfig bc;
  bc.mode = s.rt.clock == "steady" ? sim::PlantBusMode::kPaced : sim::PlantBusMode::kLockstep;
  bc.plant = plant_config(s);
  auto bus = std::make_shared<sim::PlantBus>(bc);  // the run's one Simbody NAO
  Rig rig = nao_rig_base(s, bus->constants());
  const sim::NaoPlantConstants& k = bus->constants();
  rig.task = std::make_shared<sim::OneLegStandTask>(*bus, nao_reward(s), k.gains, k.standinit_head_m,
                                                      s.nao.hold_mean_share);
  const sim::PlantBus* probe = bus.get();
  rig.bus_counters = [probe]() -> std::vector<std::pair<std::string, std::uint64_t>> {
    return {{"plant_steps", probe->plant_steps()},
            {"plant_failures", probe->plant_failures()},
            {"dropped_commands", probe->dropped_commands()},
            {"timeouts", probe->timeouts()}};
  };
  rig.bus = std::move(bus);
  const std::string mode = s.nao.filmstrip_mode;
  const sim::NaoPlantConfig pc = bc.plant;
  rig.filmstrip = [s, pc, mode](const Eigen::MatrixXd& theta, const std::string& png) {
    sim::OneLegStandSettings ols;
    ols.steps = task_steps(s);
    ols.features = s.policy.features;
    ols.feature_width = s.policy.feature_width;  // the run's features: the same episode as in training
    ols.hold_steps = hold_steps(s);
    ols.reward = nao_reward(s);
    ols.hold_mean_share = s.nao.hold_mean_share;
    sim::OneLegStandRunner runner(ols, pc);
    sim::FilmstripOptions fo;
    fo.mode = mode == "visualizer" ? sim::FilmstripMode::kVisualizer : sim::FilmstripMode::kHeadless;
    fo.output_png = png;
    sim::NaoTheta th = theta;
    sim::FilmstripResult r = sim::write_filmstrip(runner, th, fo);
    if (!r.ok && fo.mode == sim::FilmstripMode::kVisualizer) {
      // No X server / visualizer here: the headless stick figures instead of nothing.
      std::fprintf(stderr, "lsps: warning: visualizer filmstrip failed (%s); drawing the headless one\n",
                   r.message.c_str());
      fo.mode = sim::FilmstripMode::kHeadless;
      r = sim::write_filmstrip(runner, th, fo);
    }
    if (!r.ok) throw std::runtime_error(r.message);
  };
  return rig;
}

#ifdef LSPS_APPS_HAVE_HAL
// nao-stand over SocketCAN: 25 drives, node ids can.first_node_id + j on can.interface in the
// NaoJoint order, the servo gains of NaoGains::standard() in every command, the task sensors from
// the sensor frames (base id 0x100), the plant reset by the reset frame at each episode start.
Rig make_nao_can_rig(const Settings& s) {
  if (s.can.first_node_id + sim::kNaoJoints - 1 > 255)
    throw SettingsError("CAN joint map: node ids can.first_node_id .. + 24 must be <= 255");
  // The model's constants (joint limits, gains, the settled StandInit head height for the
  // head_fraction metric) from the NAO's data tables: the plant that moves is across the bus, and
  // no Simbody plant is built here.
  const sim::NaoPlantConstants k = sim::constants_from_tables(plant_config(s));
  auto parts = std::make_shared<NaoCanParts>();
  auto joints_bus = open_can_joints(s.can.interface, s.can.first_node_id, sim::kNaoJoints);
  if (!parts->sensors.open(s.can.interface.c_str()))
    throw std::runtime_error("cannot open a second socket on CAN interface " + s.can.interface + " for the sensor frames");
  hal::can::ReceiveFilter filter;
  for (int f = 0; f < sensor::kFrames; ++f) filter.ids[filter.id_count++] = sensor::kDefaultBaseId + static_cast<std::uint32_t>(f);
  if (!parts->sensors.set_filter(filter)) throw std::runtime_error("CAN sensor socket: could not set the receive filter");
  auto bus = std::make_shared<NaoCanBus>(std::move(joints_bus), parts->sensors, sensor::kDefaultBaseId);
  parts->source = std::make_unique<CanSensorAccess>(*bus);
  Rig rig = nao_rig_base(s, k);
  rig.task = std::make_shared<sim::OneLegStandTask>(*parts->source, nao_reward(s), k.gains, k.standinit_head_m,
                                                      s.nao.hold_mean_share);
  const NaoCanBus* probe = bus.get();
  rig.bus_counters = [probe] {
    auto c = can_bus_counters(probe->joint_bus());
    const SensorCounters& sc = probe->sensor_counters();
    c.insert(c.end(), {{"sensor_frames", sc.frames},
                       {"sensor_sets", sc.sets},
                       {"sensor_stale_cycles", sc.stale_cycles},
                       {"sensor_late_frames", sc.late_frames},
                       {"sensor_duplicates", sc.duplicates},
                       {"sensor_malformed", sc.malformed},
                       {"sensor_seq_gaps", sc.seq_gaps},
                       {"sensor_receive_errors", sc.receive_errors},
                       {"sensor_kernel_drops", probe->sensor_kernel_drops()},
                       {"resets_sent", sc.resets_sent},
                       {"reset_send_failures", sc.reset_send_failures}});
    return c;
  };
  rig.bus = std::move(bus);
  rig.keepalive = parts;
  return rig;
}
#else
Rig make_nao_can_rig(const Settings&) { throw SettingsError("nao-stand over CAN needs hal/ in this build"); }
#endif

}  // namespace lsps::apps
