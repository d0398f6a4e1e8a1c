// sim::PlantBus: the one lockstep (or paced) plant bus — a hal::JointBus whose far side is the
// Simbody NAO in its own thread, like real hardware on the far side of the HAL.
//
// RT side (write, read, request_reset, refresh/sensors): lock-free and allocation-free; it touches
// only rt::SpscQueue / rt::TripleBuffer slots and atomics, and waits for the plant on a futex
// doorbell (hal::Doorbell) up to the read's deadline. A yield-spin would starve a normal-priority
// plant thread on the same core while the RT thread runs SCHED_FIFO; a futex sleep gives it the CPU.
// Plant side: a std::thread that owns the NaoPlant (Simbody allocates on every step, so it never
// runs on the RT thread; one System per thread).
//
// Modes
//   kLockstep — the loop's virtual clock: every write() makes the plant step exactly one control
//               period with that command, and the next read() returns that step's state, waiting
//               for it at most until the read's deadline (CLOCK_MONOTONIC). Runs as fast as the
//               plant can step.
//   kPaced    — real time: the plant steps every control period on CLOCK_MONOTONIC with the newest
//               command; read() returns the newest state, waiting for a fresh one until the deadline.
// The JointBus contract: a read() with no write() since the last read answers the latest state at
// once (before the first write: the settled StandInit, with the standard gains).
// Plant failures: when the integrator gives up (a violent command drove the state to NaN), the plant
// returns to StandInit and that step's reply reports every joint faulted, so the executor aborts
// the episode (counted; the learner rejects it) and the run goes on. Never std::terminate.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <thread>

#include "lsps/hal/doorbell.hpp"
#include "lsps/hal/joint_bus.hpp"
#include "lsps/rt/spsc_queue.hpp"
#include "lsps/rt/triple_buffer.hpp"
#include "lsps/sim/nao_constants.hpp"
#include "lsps/sim/nao_plant.hpp"
#include "lsps/sim/one_leg_stand_task.hpp"

namespace lsps::sim {

enum class PlantBusMode : std::uint8_t { kLockstep, kPaced };

struct PlantBusConfig {
  PlantBusMode mode = PlantBusMode::kLockstep;
  NaoPlantConfig plant;
};

class PlantBus final : public hal::JointBus, public NaoSensorSource {
 public:
  // Starts the plant thread and waits until the plant is built (throws what the plant threw).
  explicit PlantBus(const PlantBusConfig& config = PlantBusConfig{});
  ~PlantBus() override;  // stops and joins the plant thread
  PlantBus(const PlantBus&) = delete;
  PlantBus& operator=(const PlantBus&) = delete;

  int joints() const noexcept override { return kNaoJoints; }
  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override;
  hal::BusStatus read(hal::JointState& state, std::int64_t deadline_ns) noexcept override;

  // NaoSensorSource (RT thread): the newest task sensors (head height, sole heights and forces,
  // CoM, torso orientation), and the episode reset — the plant returns to the saved StandInit State
  // before it applies the next command (lockstep) or at its next period (paced).
  void refresh() noexcept override { read_task_sensors(sensors_); }
  const NaoSensors& sensors() const noexcept override { return sensors_; }
  void request_reset() noexcept override { reset_requested_.store(true, std::memory_order_release); }
  // Newest task sensors, lock-free. Returns false until the plant published a first snapshot.
  bool read_task_sensors(NaoSensors& out) noexcept;

  // The plant's constants (nao_constants.hpp), read once on the plant thread when it is built, so
  // a run builds the Simbody NAO once: joint and speed limits, servo gains, the settled head height.
  const NaoPlantConstants& constants() const noexcept { return constants_; }

  // Stops the plant thread; afterwards write/read return kClosed. Idempotent, not RT.
  void stop();

  std::uint64_t plant_steps() const noexcept { return plant_steps_.load(std::memory_order_acquire); }
  std::uint64_t plant_failures() const noexcept { return failures_.load(std::memory_order_relaxed); }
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
  bool step_plant(NaoPlant& plant, const hal::JointCommand& cmd, bool reset);
  void publish_sensors(const NaoPlant& plant);
  void publish(const NaoPlant& plant, std::int64_t stamp_ns, bool failed);

  PlantBusConfig config_;
  NaoPlantConstants constants_{};
  std::atomic<bool> stop_{false};
  std::atomic<bool> closed_{false};
  std::atomic<bool> reset_requested_{false};
  std::atomic<int> ready_{0};  // 0 building, 1 running, −1 failed
  std::exception_ptr failure_;

  rt::SpscQueue<CommandSlot, 4> commands_;        // lockstep: RT → plant, one step each
  rt::SpscQueue<StateSlot, 4> replies_;           // lockstep: plant → RT, one state per step
  rt::TripleBuffer<CommandSlot> latest_command_;  // paced: newest command
  rt::TripleBuffer<StateSlot> latest_state_;      // paced: newest state
  rt::TripleBuffer<NaoSensors> task_sensors_;
  std::atomic<bool> task_sensors_ready_{false};
  hal::Doorbell command_bell_, reply_bell_;

  std::atomic<std::uint64_t> plant_steps_{0};
  std::atomic<std::uint64_t> failures_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> timeouts_{0};
  // RT side only.
  hal::JointState last_state_{};  // the latest state (returned stale on a timeout)
  NaoSensors sensors_{};
  int outstanding_ = 0;  // lockstep: commands written whose reply was not read yet
  std::thread thread_;
};

}  // namespace lsps::sim
