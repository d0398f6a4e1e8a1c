#include "lsps/sim/plant_bus.hpp"

#include <sys/prctl.h>

#include <cmath>

#include "lsps/rt/clock.hpp"

namespace lsps::sim {

PlantBus::PlantBus(const PlantBusConfig& config) : config_(config) {
  thread_ = std::thread([this] { plant_main(); });
  while (ready_.load(std::memory_order_acquire) == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (ready_.load(std::memory_order_acquire) < 0) {
    thread_.join();
    closed_.store(true, std::memory_order_release);
    std::rethrow_exception(failure_);
  }
  read_task_sensors(sensors_);
}

PlantBus::~PlantBus() { stop(); }

void PlantBus::stop() {
  stop_.store(true, std::memory_order_release);
  closed_.store(true, std::memory_order_release);
  command_bell_.ring();
  if (thread_.joinable()) thread_.join();
}

void PlantBus::plant_main() {
  // The RT side waits in µs on the doorbell; the default 50 µs timer slack would stretch the
  // plant's own short waits too.
  ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
  std::unique_ptr<NaoPlant> plant;
  try {
    plant = std::make_unique<NaoPlant>(config_.plant);  // built on this thread: its own System
    constants_ = constants_of(*plant);
    plant->read(last_state_);  // the StandInit state, readable before the first command
  } catch (...) {
    failure_ = std::current_exception();
    ready_.store(-1, std::memory_order_release);
    return;
  }
  // The StandInit sensors; in paced mode also the first state (in lockstep the first state is
  // last_state_ above: the latest state, not the reply to a command).
  if (config_.mode == PlantBusMode::kPaced)
    publish(*plant, 0, false);
  else
    publish_sensors(*plant);
  ready_.store(1, std::memory_order_release);
  if (config_.mode == PlantBusMode::kLockstep)
    run_lockstep(*plant);
  else
    run_paced(*plant);
  closed_.store(true, std::memory_order_release);
  reply_bell_.ring();
}

bool PlantBus::step_plant(NaoPlant& plant, const hal::JointCommand& cmd, bool reset) {
  try {
    if (reset) plant.reset();
    plant.step(cmd);
    return true;
  } catch (const std::exception&) {
    // The integrator gave up: back to StandInit; this step's reply reports every joint faulted.
    failures_.fetch_add(1, std::memory_order_relaxed);
    plant.reset();
    return false;
  }
}

void PlantBus::publish_sensors(const NaoPlant& plant) {
  NaoSensors& sensors = task_sensors_.write_buffer();
  sensors = plant.sensors();
  task_sensors_.publish();
  task_sensors_ready_.store(true, std::memory_order_release);
}

void PlantBus::publish(const NaoPlant& plant, std::int64_t stamp_ns, bool failed) {
  publish_sensors(plant);
  StateSlot* slot = nullptr;
  StateSlot* paced_slot = nullptr;
  if (config_.mode == PlantBusMode::kLockstep) {
    slot = replies_.try_claim();
    if (slot == nullptr) {  // the RT side stopped reading: keep the newest, count the loss
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  } else {
    paced_slot = &latest_state_.write_buffer();
    slot = paced_slot;
  }
  plant.read(slot->state);
  slot->state.stamp_ns = stamp_ns;
  if (failed)
    for (int j = 0; j < slot->state.joints; ++j) slot->state.status[static_cast<std::size_t>(j)] = hal::JointStatus::kFault;
  if (paced_slot != nullptr)
    latest_state_.publish();
  else
    replies_.publish();
  reply_bell_.ring();
}

void PlantBus::run_lockstep(NaoPlant& plant) {
  const auto period_ns = static_cast<std::int64_t>(std::llround(plant.config().control_period_s * 1e9));
  std::int64_t virtual_ns = 0;  // simulated time since start, across resets
  while (!stop_.load(std::memory_order_acquire)) {
    const std::uint32_t seen = command_bell_.count();
    CommandSlot* slot = commands_.try_peek();
    if (slot == nullptr) {
      // Sleeps until the RT side rings (or 20 ms pass, to look at stop_).
      command_bell_.wait(seen, rt::SteadyClock::now_ns() + 20'000'000);
      continue;
    }
    const bool ok = step_plant(plant, slot->command, slot->reset);
    commands_.release();
    virtual_ns += period_ns;
    plant_steps_.fetch_add(1, std::memory_order_acq_rel);
    publish(plant, virtual_ns, !ok);
  }
}

void PlantBus::run_paced(NaoPlant& plant) {
  const auto period_ns = static_cast<std::int64_t>(std::llround(plant.config().control_period_s * 1e9));
  hal::JointCommand command = plant.hold_command(kStandInit);
  std::int64_t next = rt::SteadyClock::now_ns() + period_ns;
  while (!stop_.load(std::memory_order_acquire)) {
    if (latest_command_.update()) command = latest_command_.read_buffer().command;
    const bool reset = reset_requested_.exchange(false, std::memory_order_acq_rel);
    const bool ok = step_plant(plant, command, reset);
    plant_steps_.fetch_add(1, std::memory_order_acq_rel);
    publish(plant, rt::SteadyClock::now_ns(), !ok);
    rt::SteadyClock::sleep_until_ns(next);
    next += period_ns;
  }
}

hal::BusStatus PlantBus::write(const hal::JointCommand& cmd) noexcept {
  if (closed_.load(std::memory_order_acquire)) return hal::BusStatus::kClosed;
  if (config_.mode == PlantBusMode::kLockstep) {
    CommandSlot* slot = commands_.try_claim();
    if (slot == nullptr) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return hal::BusStatus::kError;  // the plant fell behind
    }
    slot->command = cmd;
    slot->reset = reset_requested_.exchange(false, std::memory_order_acq_rel);
    commands_.publish();
    ++outstanding_;
    command_bell_.ring();
  } else {
    latest_command_.write_buffer().command = cmd;
    latest_command_.publish();
  }
  return hal::BusStatus::kOk;
}

hal::BusStatus PlantBus::read(hal::JointState& state, std::int64_t deadline_ns) noexcept {
  bool fresh = false;
  if (config_.mode == PlantBusMode::kLockstep) {
    for (;;) {
      const std::uint32_t seen = reply_bell_.count();
      if (StateSlot* slot = replies_.try_peek()) {
        last_state_ = slot->state;
        replies_.release();
        if (outstanding_ > 0) --outstanding_;
        if (outstanding_ == 0) {  // the reply to the newest command
          fresh = true;
          break;
        }
        continue;
      }
      if (outstanding_ == 0) {  // nothing written since the last read: the latest state, at once
        fresh = true;
        break;
      }
      if (closed_.load(std::memory_order_acquire) || rt::SteadyClock::now_ns() >= deadline_ns) break;
      reply_bell_.wait(seen, deadline_ns);
    }
  } else {
    for (;;) {
      const std::uint32_t seen = reply_bell_.count();
      if (latest_state_.update()) {
        last_state_ = latest_state_.read_buffer().state;
        fresh = true;
        break;
      }
      if (closed_.load(std::memory_order_acquire) || rt::SteadyClock::now_ns() >= deadline_ns) break;
      reply_bell_.wait(seen, deadline_ns);
    }
  }
  state = last_state_;
  if (fresh) return state.any_fault() ? hal::BusStatus::kPartial : hal::BusStatus::kOk;
  if (closed_.load(std::memory_order_acquire)) return hal::BusStatus::kClosed;
  timeouts_.fetch_add(1, std::memory_order_relaxed);
  for (int j = 0; j < state.joints; ++j) state.status[static_cast<std::size_t>(j)] = hal::JointStatus::kStale;
  return hal::BusStatus::kTimeout;
}

bool PlantBus::read_task_sensors(NaoSensors& out) noexcept {
  if (!task_sensors_ready_.load(std::memory_order_acquire)) return false;
  task_sensors_.update();
  out = task_sensors_.read_buffer();
  return true;
}

}  // namespace lsps::sim
