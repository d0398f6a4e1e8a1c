// sim::PlantBus: a hal::JointBus whose far side is a NaoPlant in its own thread.
//
// RT side (write, read, request_reset, read_task_sensors): lock-free and allocation-free; it only
// touches rt::SpscQueue / rt::TripleBuffer slots and atomics, and waits by spinning then yielding.
// Plant side: a std::thread that owns the NaoPlant (Simbody allocates every step, so it never runs
// on the RT thread; one System per thread).
//
// Modes
//   kLockstep — the loop's virtual clock: every write() makes the plant step exactly one control
//               period with that command, and the next read() waits for that step's state. The
//               wait is bounded by lockstep_timeout_ns of wall time (a virtual deadline cannot bound
//               a wall-clock wait). Runs as fast as the plant can step.
//   kPaced    — real time: the plant steps every control period on CLOCK_MONOTONIC with the newest
//               command; read() returns the newest state, waiting for a fresh one until deadline_ns
//               (CLOCK_MONOTONIC).
// Before the first write the plant holds StandInit with the standard gains; read() returns the
// StandInit state at once.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <thread>

#include "lsps/hal/joint_bus.hpp"
#include "lsps/rt/spsc_queue.hpp"
#include "lsps/rt/triple_buffer.hpp"
#include "lsps/sim/nao_plant.hpp"

namespace lsps::sim {

enum class PlantBusMode : std::uint8_t { kLockstep, kPaced };

struct PlantBusConfig {
  PlantBusMode mode = PlantBusMode::kLockstep;
  NaoPlantConfig plant;
  std::int64_t lockstep_timeout_ns = 1'000'000'000;
  int spin_iterations = 2000;  // busy polls before each yield while waiting
};

class PlantBus final : public hal::JointBus {
 public:
  // Starts the plant thread and waits until the plant is built (throws what the plant threw).
  explicit PlantBus(const PlantBusConfig& config = PlantBusConfig{});
  ~PlantBus() override;  // stops and joins the plant thread
  PlantBus(const PlantBus&) = delete;
  PlantBus& operator=(const PlantBus&) = delete;

  int joints() const noexcept override { return kNaoJoints; }
  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override;
  hal::BusStatus read(hal::JointState& state, std::int64_t deadline_ns) noexcept override;

  // Episode reset (RT-safe): the plant returns to the saved StandInit State before it applies the
  // next command (lockstep) or at its next period (paced).
  void request_reset() noexcept { reset_requested_.store(true, std::memory_order_release); }
  // Newest task sensors (head height, sole heights and forces, CoM, torso orientation), lock-free.
  // Returns false until the plant published a first snapshot. One reader thread (the RT thread).
  bool read_task_sensors(NaoSensors& out) noexcept;

  // Stops the plant thread; afterwards write/read return kClosed. Idempotent, not RT.
  void stop();

  std::uint64_t plant_steps() const noexcept { return plant_steps_.load(std::memory_order_acquire); }
  std::uint64_t dropped_commands() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t timeouts() const noexcept { return timeouts_.load(std::memory_order_relaxed); }

 private:
  struct CommandSlot {
    hal::JointCommand command;
    bool reset = false;
  };
  struct StateSlot {
    hal::JointState state;
  };

  void plant_main();
  void run_lockstep(NaoPlant& plant);
  void run_paced(NaoPlant& plant);
  void publish(const NaoPlant& plant, std::int64_t stamp_ns);

  PlantBusConfig config_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> closed_{false};
  std::atomic<bool> reset_requested_{false};
  std::atomic<int> ready_{0};  // 0 building, 1 running, −1 failed
  std::exception_ptr failure_;

  rt::SpscQueue<CommandSlot, 4> commands_;     // lockstep: RT → plant, one step each
  rt::SpscQueue<StateSlot, 4> replies_;        // lockstep: plant → RT, one state per step
  rt::TripleBuffer<CommandSlot> latest_command_;  // paced: newest command
  rt::TripleBuffer<StateSlot> latest_state_;      // paced: newest state
  rt::TripleBuffer<NaoSensors> task_sensors_;
  std::atomic<bool> task_sensors_ready_{false};

  std::atomic<std::uint64_t> plant_steps_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> timeouts_{0};
  hal::JointState last_state_{};  // RT side: returned (stale) on a timeout
  std::thread thread_;
};

}  // namespace lsps::sim
