#include "lsps/sim/plant_bus.hpp"

#include <cmath>

#include "lsps/rt/clock.hpp"

namespace lsps::sim {

namespace {
// Spin, then yield: the RT side never takes a lock or sleeps on a kernel object here.
template <class Ready>
bool wait_until(Ready ready, std::int64_t deadline_ns, int spins) noexcept {
  for (;;) {
    for (int i = 0; i < spins; ++i)
      if (ready()) return true;
    if (rt::SteadyClock::now_ns() >= deadline_ns) return ready();
    std::this_thread::yield();
  }
}
}  // namespace

PlantBus::PlantBus(const PlantBusConfig& config) : config_(config) {
  thread_ = std::thread([this] { plant_main(); });
  while (ready_.load(std::memory_order_acquire) == 0) std::this_thread::yield();
  if (ready_.load(std::memory_order_acquire) < 0) {
    thread_.join();
    closed_.store(true, std::memory_order_release);
    std::rethrow_exception(failure_);
  }
}

PlantBus::~PlantBus() { stop(); }

void PlantBus::stop() {
  stop_.store(true, std::memory_order_release);
  closed_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

void PlantBus::plant_main() {
  std::unique_ptr<NaoPlant> plant;
  try {
    plant = std::make_unique<NaoPlant>(config_.plant);  // built on this thread: its own System
  } catch (...) {
    failure_ = std::current_exception();
    ready_.store(-1, std::memory_order_release);
    return;
  }
  // The StandInit state is readable before the first command.
  publish(*plant, 0);
  ready_.store(1, std::memory_order_release);
  if (config_.mode == PlantBusMode::kLockstep)
    run_lockstep(*plant);
  else
    run_paced(*plant);
  closed_.store(true, std::memory_order_release);
}

void PlantBus::publish(const NaoPlant& plant, std::int64_t stamp_ns) {
  NaoSensors& sensors = task_sensors_.write_buffer();
  sensors = plant.sensors();
  task_sensors_.publish();
  task_sensors_ready_.store(true, std::memory_order_release);
  if (config_.mode == PlantBusMode::kLockstep) {
    StateSlot* slot = replies_.try_claim();
    if (slot == nullptr) {  // the RT side stopped reading: keep the newest, count the loss
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    plant.read(slot->state);
    slot->state.stamp_ns = stamp_ns;
    replies_.publish();
  } else {
    StateSlot& slot = latest_state_.write_buffer();
    plant.read(slot.state);
    slot.state.stamp_ns = stamp_ns;
    latest_state_.publish();
  }
}

void PlantBus::run_lockstep(NaoPlant& plant) {
  const auto period_ns = static_cast<std::int64_t>(std::llround(plant.config().control_period_s * 1e9));
  std::int64_t virtual_ns = 0;  // simulated time since start, across resets
  while (!stop_.load(std::memory_order_acquire)) {
    CommandSlot* slot = commands_.try_peek();
    if (slot == nullptr) {
      std::this_thread::yield();
      continue;
    }
    if (slot->reset) plant.reset();
    plant.step(slot->command);
    commands_.release();
    virtual_ns += period_ns;
    plant_steps_.fetch_add(1, std::memory_order_acq_rel);
    publish(plant, virtual_ns);
  }
}

void PlantBus::run_paced(NaoPlant& plant) {
  const auto period_ns = static_cast<std::int64_t>(std::llround(plant.config().control_period_s * 1e9));
  hal::JointCommand command = plant.hold_command(kStandInit);
  std::int64_t next = rt::SteadyClock::now_ns() + period_ns;
  while (!stop_.load(std::memory_order_acquire)) {
    if (latest_command_.update()) command = latest_command_.read_buffer().command;
    if (reset_requested_.exchange(false, std::memory_order_acq_rel)) plant.reset();
    plant.step(command);
    plant_steps_.fetch_add(1, std::memory_order_acq_rel);
    publish(plant, rt::SteadyClock::now_ns());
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
      return hal::BusStatus::kError;
    }
    slot->command = cmd;
    slot->reset = reset_requested_.exchange(false, std::memory_order_acq_rel);
    commands_.publish();
  } else {
    latest_command_.write_buffer().command = cmd;
    latest_command_.publish();
  }
  return hal::BusStatus::kOk;
}

hal::BusStatus PlantBus::read(hal::JointState& state, std::int64_t deadline_ns) noexcept {
  bool fresh = false;
  if (config_.mode == PlantBusMode::kLockstep) {
    const std::int64_t until = rt::SteadyClock::now_ns() + config_.lockstep_timeout_ns;
    fresh = wait_until(
        [&] {
          StateSlot* slot = replies_.try_peek();
          if (slot == nullptr) return false;
          last_state_ = slot->state;
          replies_.release();
          return true;
        },
        until, config_.spin_iterations);
  } else {
    fresh = wait_until([&] { return latest_state_.update(); }, deadline_ns, config_.spin_iterations);
    if (fresh) last_state_ = latest_state_.read_buffer().state;
  }
  state = last_state_;
  if (fresh) return hal::BusStatus::kOk;
  if (closed_.load(std::memory_order_acquire)) return hal::BusStatus::kClosed;
  timeouts_.fetch_add(1, std::memory_order_relaxed);
  for (int j = 0; j < state.joints; ++j) state.status[j] = hal::JointStatus::kStale;
  return hal::BusStatus::kTimeout;
}

bool PlantBus::read_task_sensors(NaoSensors& out) noexcept {
  if (!task_sensors_ready_.load(std::memory_order_acquire)) return false;
  task_sensors_.update();
  out = task_sensors_.read_buffer();
  return true;
}

}  // namespace lsps::sim
