// Task nao-stand on backend sim: the Simbody NAO (sim::NaoPlant) in its own thread behind a
// hal::JointBus that exchanges commands and replies with the RT thread through lock-free SPSC
// mailboxes, in lockstep: each write() is one control period of the plant, the next read() returns
// its reply (or times out). Simbody allocates on every step, which is why it never runs on the RT
// thread. The reward is sim::OneLegStandReward on the plant's sensors at the episode's end.
//
// This is a thin adapter inside apps/ until sim provides sim::PlantBus (then this file switches to
// it); the RT side is the same either way: a JointBus.
#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <atomic>
#include <cmath>
#include <exception>
#include <thread>

#include "lsps/apps/doorbell.hpp"
#include "lsps/apps/nao_rig.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/rt/spsc_queue.hpp"
#include "lsps/sim/nao_plant.hpp"
#include "lsps/sim/filmstrip.hpp"
#include "lsps/sim/one_leg_stand.hpp"
#include "lsps/sim/plant_bus.hpp"
#ifdef LSPS_APPS_HAVE_HAL
#include <poll.h>

#include "can_rig_parts.hpp"
#include "lsps/hal/can/sensor_protocol.hpp"
#endif

namespace lsps::apps {
namespace {

void short_pause() noexcept {
  timespec ts{0, 2'000};
  ::nanosleep(&ts, nullptr);
}

struct PlantCommand {
  hal::JointCommand command{};
  bool reset = false;  // back to the saved StandInit state first, then step
};
struct PlantReply {
  hal::JointState state{};
  sim::NaoSensors sensors{};
};

// The plant's thread: owns the NaoPlant (one Simbody System per thread), answers every command.
class PlantThread {
 public:
  explicit PlantThread(const sim::NaoPlantConfig& config) {
    thread_ = std::thread([this, config] { run(config); });
    while (!ready_.load(std::memory_order_acquire)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (error_) {
      thread_.join();
      std::rethrow_exception(error_);
    }
  }
  ~PlantThread() {
    stop_.store(true, std::memory_order_release);
    command_bell.ring();
    if (thread_.joinable()) thread_.join();
  }
  PlantThread(const PlantThread&) = delete;
  PlantThread& operator=(const PlantThread&) = delete;

  rt::SpscQueue<PlantCommand, 4> commands;
  rt::SpscQueue<PlantReply, 4> replies;
  Doorbell command_bell, reply_bell;
  // Constant after construction (read by the rig set-up).
  std::array<double, sim::kNaoJoints> lower{}, upper{}, max_velocity{};
  sim::NaoGains gains{};
  double standinit_head_m = 0.0;
  std::uint64_t steps = 0, resets = 0;
  std::atomic<std::uint64_t> failures{0};  // plant steps that threw (state reset)

 private:
  void run(const sim::NaoPlantConfig& config) {
    ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);  // µs-scale polling sleeps, not 50 µs
    std::unique_ptr<sim::NaoPlant> plant;
    try {
      plant = std::make_unique<sim::NaoPlant>(config);
      lower = plant->lower_limits_rad();
      upper = plant->upper_limits_rad();
      max_velocity = plant->max_velocity_rad_s();
      gains = plant->config().gains;
      standinit_head_m = plant->sensors().head_height_m;
      publish(*plant);
    } catch (...) {
      error_ = std::current_exception();
      ready_.store(true, std::memory_order_release);
      return;
    }
    ready_.store(true, std::memory_order_release);
    while (!stop_.load(std::memory_order_acquire)) {
      const std::uint32_t seen = command_bell.count();
      PlantCommand* c = commands.try_peek();
      if (c == nullptr) {
        command_bell.wait(seen, hal::monotonic_ns() + 20'000'000);  // wakes to check stop_ too
        continue;
      }
      bool failed = false;
      try {
        if (c->reset) {
          plant->reset();
          ++resets;
        }
        plant->step(c->command);
        ++steps;
      } catch (const std::exception&) {
        // The integrator gave up (a violent motion drove the state to NaN): the plant goes back
        // to StandInit and this reply reports every joint faulted, so the executor aborts the
        // episode (counted, rejected by the learner) and continues.
        failures.fetch_add(1, std::memory_order_relaxed);
        plant->reset();
        failed = true;
      }
      commands.release();
      publish(*plant, failed);
    }
  }
  void publish(const sim::NaoPlant& plant, bool failed = false) {
    PlantReply* r = nullptr;
    while ((r = replies.try_claim()) == nullptr && !stop_.load(std::memory_order_acquire)) short_pause();
    if (r == nullptr) return;
    plant.read(r->state);
    r->state.stamp_ns = hal::monotonic_ns();
    r->sensors = plant.sensors();
    if (failed)
      for (int j = 0; j < r->state.joints; ++j) r->state.status[static_cast<std::size_t>(j)] = hal::JointStatus::kFault;
    replies.publish();
    reply_bell.ring();
  }

  std::thread thread_;
  std::atomic<bool> ready_{false}, stop_{false};
  std::exception_ptr error_;
};

class NaoPlantBus final : public hal::JointBus {
 public:
  explicit NaoPlantBus(PlantThread& plant) : plant_(plant) {}
  int joints() const noexcept override { return sim::kNaoJoints; }

  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override {
    PlantCommand* slot = plant_.commands.try_claim();
    if (slot == nullptr) return hal::BusStatus::kError;  // the plant fell behind
    slot->command = cmd;
    slot->reset = reset_pending_;
    reset_pending_ = false;
    plant_.commands.publish();
    plant_.command_bell.ring();
    ++outstanding_;
    return hal::BusStatus::kOk;
  }

  hal::BusStatus read(hal::JointState& state, std::int64_t deadline_ns) noexcept override {
    for (;;) {
      const std::uint32_t seen = plant_.reply_bell.count();
      if (PlantReply* r = plant_.replies.try_peek()) {
        latest_ = *r;
        plant_.replies.release();
        if (outstanding_ > 0) --outstanding_;
        if (outstanding_ == 0) break;  // the reply to the newest command
        continue;
      }
      if (outstanding_ == 0 && have_state_) break;  // nothing asked since the last reply
      if (hal::monotonic_ns() > deadline_ns) {
        state = latest_.state;
        for (int j = 0; j < sim::kNaoJoints; ++j) state.status[static_cast<std::size_t>(j)] = hal::JointStatus::kStale;
        return hal::BusStatus::kTimeout;
      }
      plant_.reply_bell.wait(seen, deadline_ns);
    }
    have_state_ = true;
    state = latest_.state;
    return state.any_fault() ? hal::BusStatus::kPartial : hal::BusStatus::kOk;
  }

  void request_reset() noexcept { reset_pending_ = true; }
  const sim::NaoSensors& sensors() const noexcept { return latest_.sensors; }

 private:
  PlantThread& plant_;
  PlantReply latest_{};
  int outstanding_ = 0;
  bool have_state_ = false;
  bool reset_pending_ = false;
};

// What the task needs from the plant beyond the joint bus: the task sensors and the episode reset.
class PlantAccess {
 public:
  virtual ~PlantAccess() = default;
  virtual void refresh() noexcept {}  // once per tick, after the bus read
  virtual const sim::NaoSensors& sensors() const noexcept = 0;
  virtual void request_reset() noexcept = 0;
};

class OwnBusAccess final : public PlantAccess {
 public:
  explicit OwnBusAccess(NaoPlantBus& bus) : bus_(bus) {}
  const sim::NaoSensors& sensors() const noexcept override { return bus_.sensors(); }
  void request_reset() noexcept override { bus_.request_reset(); }

 private:
  NaoPlantBus& bus_;
};

class SimPlantBusAccess final : public PlantAccess {
 public:
  explicit SimPlantBusAccess(sim::PlantBus& bus) : bus_(bus) {}
  void refresh() noexcept override { bus_.read_task_sensors(sensors_); }
  const sim::NaoSensors& sensors() const noexcept override { return sensors_; }
  void request_reset() noexcept override { bus_.request_reset(); }

 private:
  sim::PlantBus& bus_;
  sim::NaoSensors sensors_{};
};

// sim::PlantBus in lockstep answers a read() only for a command written since the last read (a
// second read without a write waits for the deadline). The RT loop reads once at start (the
// silent-bus check) and then once more before its first write: this wrapper answers such a read
// with the last state instead of a timeout.
class LockstepReadOnce final : public hal::JointBus {
 public:
  explicit LockstepReadOnce(std::unique_ptr<sim::PlantBus> inner) : inner_(std::move(inner)) {}
  int joints() const noexcept override { return inner_->joints(); }
  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override {
    const hal::BusStatus st = inner_->write(cmd);
    if (st == hal::BusStatus::kOk) written_ = true;
    return st;
  }
  hal::BusStatus read(hal::JointState& state, std::int64_t deadline_ns) noexcept override {
    if (!written_ && have_state_) {
      state = last_;
      return hal::BusStatus::kOk;
    }
    const hal::BusStatus st = inner_->read(state, deadline_ns);
    if (st == hal::BusStatus::kOk || st == hal::BusStatus::kPartial) {
      last_ = state;
      have_state_ = true;
    }
    written_ = false;
    return st;
  }
  sim::PlantBus& inner() noexcept { return *inner_; }

 private:
  std::unique_ptr<sim::PlantBus> inner_;
  hal::JointState last_{};
  bool written_ = false;
  bool have_state_ = false;
};

#ifdef LSPS_APPS_HAVE_HAL
namespace sensor = hal::can::sensor;

// Counters of the sensor channel (summary.json "bus", prefixed sensor_).
struct SensorCounters {
  std::uint64_t frames = 0;        // valid sensor frames taken
  std::uint64_t sets = 0;          // complete sets (4 frames of one seq) taken, one per answered cycle
  std::uint64_t stale_cycles = 0;  // cycles whose set did not complete by the deadline
  std::uint64_t late_frames = 0;   // frames of an older step (drained before a write, or an abandoned set)
  std::uint64_t duplicates = 0;    // a frame index twice in one set
  std::uint64_t malformed = 0;     // on a sensor id with a wrong DLC / RTR (the filter passes only our ids)
  std::uint64_t seq_gaps = 0;      // a set whose seq is not the previous one + 1
  std::uint64_t resets_sent = 0;
  std::uint64_t reset_send_failures = 0;
  std::uint64_t receive_errors = 0;
};

// nao-stand over SocketCAN: the 25 joints behind the enabling probe (EnablingCanBus, as arm-ik),
// plus the sensor channel of hal/can/sensor_protocol.hpp on a second raw socket of the same
// interface (filtered to the 4 sensor ids, as a robot's IMU / foot boards would be a separate
// node): after each answered write() the read() waits, up to the same deadline, for the 4 frames
// of that step. The episode reset is the documented reset frame, sent right before the first
// command of an episode (the emulator resets the plant before it applies that command).
class NaoCanBus final : public hal::JointBus {
 public:
  NaoCanBus(std::unique_ptr<EnablingCanBus> joints_bus, hal::can::RawCanSocket& sensor_socket, std::uint32_t base_id)
      : joints_(std::move(joints_bus)), socket_(sensor_socket), base_id_(base_id) {}
  int joints() const noexcept override { return joints_->joints(); }

  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override {
    drain_late();
    if (reset_pending_) {
      reset_pending_ = false;
      const hal::can::Frame f = sensor::make_reset_frame(base_id_);
      if (socket_.send(f) == hal::can::IoResult::kOk) {
        ++counters_.resets_sent;
      } else {
        ++counters_.reset_send_failures;  // the episode then starts where the last one ended
      }
    }
    written_ = true;
    return joints_->write(cmd);
  }

  hal::BusStatus read(hal::JointState& state, std::int64_t deadline_ns) noexcept override {
    const hal::BusStatus st = joints_->read(state, deadline_ns);
    if (written_) await_sensors(deadline_ns);  // a probe read (no write) steps nothing: no sensor set
    written_ = false;
    return st;
  }

  void request_reset() noexcept { reset_pending_ = true; }
  // The newest complete set, and whether it is this cycle's.
  const sensor::Readings& readings() const noexcept { return readings_; }
  bool fresh() const noexcept { return fresh_; }
  const SensorCounters& sensor_counters() const noexcept { return counters_; }
  const EnablingCanBus& joint_bus() const noexcept { return *joints_; }
  std::uint64_t sensor_kernel_drops() const noexcept { return socket_.kernel_drops(); }

 private:
  void drain_late() noexcept {
    hal::can::Frame f;
    std::int64_t stamp = 0;
    while (socket_.receive(f, stamp) == hal::can::IoResult::kOk) ++counters_.late_frames;
    counters_.late_frames += static_cast<std::uint64_t>(have_count_);
    reset_set();
  }
  void reset_set() noexcept {
    have_.fill(false);
    have_count_ = 0;
  }
  void await_sensors(std::int64_t deadline_ns) noexcept {
    fresh_ = false;
    for (;;) {
      hal::can::Frame f;
      std::int64_t stamp = 0;
      const hal::can::IoResult r = socket_.receive(f, stamp);
      if (r == hal::can::IoResult::kOk) {
        if (take(f)) return;
        continue;
      }
      if (r != hal::can::IoResult::kWouldBlock) ++counters_.receive_errors;
      const std::int64_t left = deadline_ns - hal::monotonic_ns();
      if (left <= 0 || r != hal::can::IoResult::kWouldBlock) {
        ++counters_.stale_cycles;
        return;
      }
      pollfd p{socket_.fd(), POLLIN, 0};
      const timespec ts = hal::to_timespec(left);
      ::ppoll(&p, 1, &ts, nullptr);
    }
  }
  // True when `f` completed this cycle's set.
  bool take(const hal::can::Frame& f) noexcept {
    const int k = sensor::frame_index(f, base_id_);
    if (k < 0) {
      ++counters_.malformed;
      return false;
    }
    ++counters_.frames;
    const std::uint8_t seq = f.data[0];
    if (have_count_ > 0 && seq != set_seq_) {  // a newer step's frame: the partial older set is lost
      counters_.late_frames += static_cast<std::uint64_t>(have_count_);
      reset_set();
    }
    set_seq_ = seq;
    auto& slot = have_[static_cast<std::size_t>(k)];
    if (slot) {
      ++counters_.duplicates;
      return false;
    }
    slot = true;
    ++have_count_;
    sensor::unpack(f, k, pending_);
    if (have_count_ < sensor::kFrames) return false;
    if (synced_ && seq != static_cast<std::uint8_t>(last_seq_ + 1)) ++counters_.seq_gaps;
    synced_ = true;
    last_seq_ = seq;
    readings_ = pending_;
    fresh_ = true;
    ++counters_.sets;
    reset_set();
    return true;
  }

  std::unique_ptr<EnablingCanBus> joints_;
  hal::can::RawCanSocket& socket_;
  std::uint32_t base_id_;
  sensor::Readings readings_{}, pending_{};
  std::array<bool, sensor::kFrames> have_{};
  int have_count_ = 0;
  std::uint8_t set_seq_ = 0, last_seq_ = 0;
  bool synced_ = false, fresh_ = false, written_ = false, reset_pending_ = false;
  SensorCounters counters_{};
};

// The task's sensors from the CAN sensor frames. A cycle whose set did not arrive gives NaN
// heights, so an episode that ends on one gets a NaN reward (rejected and counted by the learner).
class CanSensorAccess final : public PlantAccess {
 public:
  explicit CanSensorAccess(NaoCanBus& bus) : bus_(bus) {}
  void refresh() noexcept override {
    const sensor::Readings& r = bus_.readings();
    const double nan = std::nan("");
    const bool ok = bus_.fresh();
    sensors_.head_height_m = ok ? r.head_height_m : nan;
    sensors_.com_m[2] = ok ? r.com_height_m : nan;
    sensors_.right_foot_mean_height_m = ok ? r.right_sole_mean_m : nan;
    sensors_.right_foot_height_m = ok ? r.right_sole_min_m : nan;
    sensors_.left_foot_mean_height_m = ok ? r.left_sole_mean_m : nan;
    sensors_.left_foot_height_m = ok ? r.left_sole_min_m : nan;
    sensors_.right_sole_force_N = ok ? r.right_sole_force_N : nan;
    sensors_.left_sole_force_N = ok ? r.left_sole_force_N : nan;
  }
  const sim::NaoSensors& sensors() const noexcept override { return sensors_; }
  void request_reset() noexcept override { bus_.request_reset(); }

 private:
  NaoCanBus& bus_;
  sim::NaoSensors sensors_{};
};

struct NaoCanParts {
  CanParts joints;
  hal::can::RawCanSocket sensors;
};
#endif

class NaoStandTask final : public RtTask {
 public:
  NaoStandTask(std::unique_ptr<PlantAccess> plant, const sim::OneLegStandReward& reward, const sim::NaoGains& gains,
               double standinit_head_m)
      : plant_(std::move(plant)), reward_(reward), gains_(gains), standinit_head_m_(standinit_head_m) {}

  void observe(const hal::JointState&) noexcept override { plant_->refresh(); }

  double step_reward(int t, const JointVector&, const JointVector&) noexcept override {
    const double head = plant_->sensors().head_height_m;
    min_head_m_ = t == 0 ? head : std::min(min_head_m_, head);
    return 0.0;  // episodic task: everything is in the terminal reward (paper eq. 25)
  }
  double terminal_reward(const JointVector&) noexcept override {
    const sim::NaoSensors& s = plant_->sensors();
    last_ = s;
    min_head_m_ = std::min(min_head_m_, s.head_height_m);
    return reward_(s);
  }
  int episode_metrics(double* out, int capacity) noexcept override {
    if (capacity < 7) return 0;
    const double head = last_.head_height_m;
    const double right_min = last_.right_foot_height_m;
    out[0] = head;
    out[1] = sim::right_foot_clearance_m(last_);
    out[2] = sim::left_foot_clearance_m(last_);
    out[3] = right_min;
    out[4] = min_head_m_;
    out[5] = head / standinit_head_m_;
    out[6] = (right_min >= 0.05 && head >= 0.95 * standinit_head_m_) ? 1.0 : 0.0;
    return 7;
  }
  void fill_command(const JointVector& q_cmd_rad, hal::JointCommand& cmd) noexcept override {
    cmd.joints = sim::kNaoJoints;
    for (int j = 0; j < sim::kNaoJoints; ++j) {
      const auto k = static_cast<std::size_t>(j);
      cmd.position_rad[k] = q_cmd_rad(j);
      cmd.velocity_rad_s[k] = 0.0;
      cmd.kp_Nm_per_rad[k] = gains_.kp_Nm_per_rad[k];
      cmd.kd_Nm_s_per_rad[k] = gains_.kd_Nm_s_per_rad[k];
      cmd.torque_ff_Nm[k] = 0.0;
    }
  }
  void episode_started() noexcept override { plant_->request_reset(); }

 private:
  std::unique_ptr<PlantAccess> plant_;
  sim::OneLegStandReward reward_;
  sim::NaoGains gains_;
  double standinit_head_m_;
  double min_head_m_ = 0.0;
  sim::NaoSensors last_{};
};

}  // namespace

sim::OneLegStandReward nao_reward(const Settings& s) {
  sim::OneLegStandReward r;
  if (s.nao.alpha > 0.0) r.alpha_per_m = s.nao.alpha;
  if (s.nao.beta > 0.0) r.beta_per_m = s.nao.beta;
  if (s.nao.gamma > 0.0) r.gamma_per_m = s.nao.gamma;
  if (s.nao.right_foot_max_m > 0.0) r.right_foot_max_m = s.nao.right_foot_max_m;
  return r;
}

TaskRig make_nao_sim_rig(const Settings& s) {
  TaskRig rig;
  sim::NaoPlantConfig pc;
  pc.control_period_s = 1.0 / s.rt.control_rate_hz;
  // The plant's constants (limits, gains, the StandInit head height) from a plant of the same
  // configuration; the bus's plant runs in its own thread.
  auto plant = std::make_shared<PlantThread>(pc);
  rig.model = base_executor_model(s);
  rig.model->action_mode = rt::ActionMode::kIncrement;  // the change of the joint angles (the paper)
  rig.model->reset_mode = rt::ResetMode::kJumpToStart;  // the plant resets itself at each episode start
  for (int j = 0; j < sim::kNaoJoints; ++j) {
    const auto k = static_cast<std::size_t>(j);
    rig.model->position_min_rad(j) = plant->lower[k];
    rig.model->position_max_rad(j) = plant->upper[k];
    rig.model->velocity_max_rad_s(j) = plant->max_velocity[k];
    rig.model->start_posture_rad(j) = sim::kStandInit[k];
  }
  if (const rt::Status st = rig.model->validate(); !rt::ok(st))
    throw std::runtime_error(std::string("NAO executor model: ") + rt::to_string(st));
  rig.shape = task_shape(s);
  const sim::NaoGains gains = plant->gains;
  const double head0 = plant->standinit_head_m;
  if (s.nao.plant_bus == "sim") {
    // sim's own PlantBus (spins, then yields, while it waits).
    sim::PlantBusConfig bc;
    bc.mode = s.rt.clock == "steady" ? sim::PlantBusMode::kPaced : sim::PlantBusMode::kLockstep;
    bc.plant = pc;
    bc.lockstep_timeout_ns = static_cast<std::int64_t>(s.rt.bus_timeout_s * 1e9);
    auto bus = std::make_unique<sim::PlantBus>(bc);
    sim::PlantBus& inner = *bus;
    auto wrapped = std::make_unique<LockstepReadOnce>(std::move(bus));
    rig.task = std::make_unique<NaoStandTask>(std::make_unique<SimPlantBusAccess>(inner), nao_reward(s), gains, head0);
    rig.bus = std::move(wrapped);
    plant.reset();
  } else {
    if (s.rt.clock == "steady")
      throw SettingsError("nao.plant_bus = \"apps\" runs in lockstep only: use rt.clock = \"virtual\", or nao.plant_bus = \"sim\"");
    auto bus = std::make_unique<NaoPlantBus>(*plant);
    rig.task = std::make_unique<NaoStandTask>(std::make_unique<OwnBusAccess>(*bus), nao_reward(s), gains, head0);
    rig.bus = std::move(bus);
    rig.keepalive = plant;
  }
  rig.metric_names = nao_metric_names();
  rig.primary_metric = "right_foot_min_m";
  rig.lockstep = s.rt.clock != "steady";
  const std::string mode = s.nao.filmstrip_mode;
  rig.filmstrip = [s, pc, mode](const Eigen::MatrixXd& theta, const std::string& png) {
    sim::OneLegStandSettings ols;
    ols.steps = task_steps(s);
    ols.features = s.policy.features;
    ols.reward = nao_reward(s);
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
// nao-stand over SocketCAN (HIL against lsps-drive-emu --plant nao --sensor-frames, or a robot
// with such sensor boards): 25 drives, node ids can.first_node_id + j on can.interface in the
// NaoJoint order, the servo gains of NaoGains::standard() in every command, the task sensors from
// the sensor frames (base id 0x100), the plant reset by the reset frame at each episode start.
TaskRig make_nao_can_rig(const Settings& s) {
  if (s.can.first_node_id + sim::kNaoJoints - 1 > 255)
    throw SettingsError("CAN joint map: node ids can.first_node_id .. + 24 must be <= 255");
  TaskRig rig;
  // The model's constants (joint limits, gains, the settled StandInit head height for the
  // head_fraction metric) from a local plant of the same tables; the plant that moves is across
  // the bus. Nothing of this local plant reaches the reward.
  sim::NaoPlantConfig pc;
  pc.control_period_s = 1.0 / s.rt.control_rate_hz;
  std::array<double, sim::kNaoJoints> lower{}, upper{}, vmax{};
  sim::NaoGains gains;
  double head0 = 0.0;
  {
    const sim::NaoPlant constants(pc);
    lower = constants.lower_limits_rad();
    upper = constants.upper_limits_rad();
    vmax = constants.max_velocity_rad_s();
    gains = constants.config().gains;
    head0 = constants.sensors().head_height_m;
  }
  auto parts = std::make_shared<NaoCanParts>();
  auto joints_bus = open_can_joints(s.can.interface, s.can.first_node_id, sim::kNaoJoints, parts->joints);
  if (!parts->sensors.open(s.can.interface.c_str()))
    throw std::runtime_error("cannot open a second socket on CAN interface " + s.can.interface + " for the sensor frames");
  hal::can::ReceiveFilter filter;
  for (int k = 0; k < sensor::kFrames; ++k) filter.ids[filter.id_count++] = sensor::kDefaultBaseId + static_cast<std::uint32_t>(k);
  if (!parts->sensors.set_filter(filter)) throw std::runtime_error("CAN sensor socket: could not set the receive filter");
  auto bus = std::make_unique<NaoCanBus>(std::move(joints_bus), parts->sensors, sensor::kDefaultBaseId);
  rig.model = base_executor_model(s);
  rig.model->action_mode = rt::ActionMode::kIncrement;
  rig.model->reset_mode = rt::ResetMode::kJumpToStart;  // the reset frame puts the plant back
  for (int j = 0; j < sim::kNaoJoints; ++j) {
    const auto k = static_cast<std::size_t>(j);
    rig.model->position_min_rad(j) = lower[k];
    rig.model->position_max_rad(j) = upper[k];
    rig.model->velocity_max_rad_s(j) = vmax[k];
    rig.model->start_posture_rad(j) = sim::kStandInit[k];
  }
  if (const rt::Status st = rig.model->validate(); !rt::ok(st))
    throw std::runtime_error(std::string("NAO executor model: ") + rt::to_string(st));
  rig.shape = task_shape(s);
  rig.task = std::make_unique<NaoStandTask>(std::make_unique<CanSensorAccess>(*bus), nao_reward(s), gains, head0);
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
  rig.metric_names = nao_metric_names();
  rig.primary_metric = "right_foot_min_m";
  rig.lockstep = s.rt.clock != "steady";
  rig.keepalive = parts;
  return rig;
}
#endif

std::vector<std::string> nao_metric_names() {
  return {"head_height_m", "right_foot_m", "left_foot_m", "right_foot_min_m", "min_head_height_m",
          "head_fraction", "success"};
}

}  // namespace lsps::apps
