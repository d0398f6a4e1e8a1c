#include "lsps/sim/one_leg_stand.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "lsps/hal/control_step.hpp"
#include "lsps/sim/one_leg_stand_task.hpp"

namespace lsps::sim {

double OneLegStandReward::operator()(double head_m, double right_foot_m,
                                     double left_foot_m) const noexcept {
  if (!std::isfinite(head_m) || !std::isfinite(right_foot_m) || !std::isfinite(left_foot_m))
    return std::nan("");
  const double h = std::clamp(head_m, 0.0, head_max_m);
  const double rf = std::clamp(right_foot_m, 0.0, right_foot_max_m);
  const double lf = std::max(left_foot_m, 0.0);
  const double below_low_m = std::max(head_low_m - std::max(head_m, 0.0), 0.0);
  return std::exp(alpha_per_m * h - alpha_low_per_m * below_low_m + beta_per_m * rf - gamma_per_m * lf -
                  lambda_max());
}

double right_foot_clearance_m(const NaoSensors& s) noexcept { return s.right_foot_mean_height_m; }
double left_foot_clearance_m(const NaoSensors& s) noexcept { return s.left_foot_mean_height_m; }

double OneLegStandReward::right_foot_m(const NaoSensors& s) const noexcept {
  const double lowest = std::max(s.right_foot_height_m, 0.0);
  return (1.0 - right_foot_lowest_share) * right_foot_clearance_m(s) + right_foot_lowest_share * lowest;
}

double OneLegStandReward::operator()(const NaoSensors& s) const noexcept {
  const double r = (*this)(s.head_height_m, right_foot_m(s), left_foot_clearance_m(s));
  if (load_share_weight == 0.0) return r;
  return r * std::exp(load_share_weight * (left_load_share(s) - 1.0));  // NaN forces: NaN, rejected
}

double OneLegStandReward::left_load_share(const NaoSensors& s) noexcept {
  if (!std::isfinite(s.left_sole_force_N) || !std::isfinite(s.right_sole_force_N)) return std::nan("");
  const double total_N = s.left_sole_force_N + s.right_sole_force_N;
  return total_N > 0.0 ? std::clamp(s.left_sole_force_N / total_N, 0.0, 1.0) : 0.0;
}

namespace {

// The runner's own plant as the task's sensor source: the plant's sensors as they are, and a
// reset request carried out before the next plant period (as sim::PlantBus does in lockstep).
class DirectSensors final : public NaoSensorSource {
 public:
  explicit DirectSensors(const NaoPlant& plant) : plant_(plant) {}
  const NaoSensors& sensors() const noexcept override { return plant_.sensors(); }
  void request_reset() noexcept override { reset_requested_ = true; }
  bool take_reset() noexcept {
    const bool r = reset_requested_;
    reset_requested_ = false;
    return r;
  }

 private:
  const NaoPlant& plant_;
  bool reset_requested_ = false;
};

}  // namespace

rt::Status set_one_leg_stand_actions(NaoExecutorModel& model, const NaoPlantConstants& k) noexcept {
  if (model.size.joints != kNaoJoints) return rt::Status::kInvalidSize;
  model.action_mode = rt::ActionMode::kIncrement;  // the change of the joint angles (the paper)
  model.reset_mode = rt::ResetMode::kJumpToStart;  // the plant resets itself at each episode start
  for (int j = 0; j < kNaoJoints; ++j) {
    const auto i = static_cast<std::size_t>(j);
    model.position_min_rad(j) = k.lower_rad[i];
    model.position_max_rad(j) = k.upper_rad[i];
    model.velocity_max_rad_s(j) = k.max_velocity_rad_s[i];
    model.start_posture_rad(j) = kStandInit[i];
  }
  return model.validate();
}

static_assert(std::is_same_v<NaoCap, hal::RunCapacity>, "the runner runs the executor the robot runs");

struct OneLegStandRunner::Episode {
  Episode(const NaoPlant& plant, const OneLegStandSettings& settings, const NaoPlantConstants& k)
      : source(plant), task(source, settings.reward, k.gains, k.standinit_head_m, settings.hold_mean_share), step(task, exec, metrics) {}

  NaoExecutorModel model;
  hal::RunExecutor::ParamsChannel params;
  hal::RunExecutor::RolloutChannel rollouts;
  hal::MetricsChannel metrics;
  hal::RunExecutor exec;
  DirectSensors source;
  OneLegStandTask task;
  hal::ControlStep step;
  rt::RolloutRecord<NaoCap> last;
  std::uint64_t episodes = 0;
};

OneLegStandRunner::OneLegStandRunner(const OneLegStandSettings& settings,
                                     const NaoPlantConfig& plant)
    : settings_(settings), plant_(plant) {
  const NaoPlantConstants k = constants_of(plant_);
  standinit_head_m_ = k.standinit_head_m;
  episode_ = std::make_unique<Episode>(plant_, settings_, k);
  rt::FeatureSettings fs;
  fs.features = settings.features;
  fs.steps = settings.steps;
  fs.width = settings.feature_width;
  if (!rt::ok(episode_->model.init({kNaoJoints, settings.features, 0}, fs, plant_.config().control_period_s)))
    throw std::invalid_argument("OneLegStand: bad feature settings (features, steps, width)");
  if (!rt::ok(set_one_leg_stand_actions(episode_->model, k)))
    throw std::invalid_argument("OneLegStand: the plant's limits do not hold StandInit");
  episode_->model.hold_steps = settings.hold_steps;
  if (!rt::ok(episode_->model.validate())) throw std::invalid_argument("OneLegStand: bad hold_steps");
}

OneLegStandRunner::~OneLegStandRunner() = default;

const rt::FeatureTable<NaoCap>& OneLegStandRunner::features() const { return episode_->model.features; }
const NaoExecutorModel& OneLegStandRunner::executor_model() const { return episode_->model; }
const rt::RolloutRecord<NaoCap>& OneLegStandRunner::last_record() const { return episode_->last; }

OneLegStandResult OneLegStandRunner::score(double min_head_m) const {
  const NaoSensors& s = plant_.sensors();
  OneLegStandResult r;
  r.head_height_m = s.head_height_m;
  r.right_foot_m = right_foot_clearance_m(s);
  r.left_foot_m = left_foot_clearance_m(s);
  r.right_foot_min_m = s.right_foot_height_m;
  r.min_head_height_m = min_head_m;
  r.fallen = s.head_height_m < settings_.fallen_head_fraction * standinit_head_m_;
  r.reward = settings_.reward(s);
  return r;
}

OneLegStandResult OneLegStandRunner::run(const NaoTheta& theta) {
  if (theta.rows() != kNaoJoints || theta.cols() != settings_.features)
    throw std::invalid_argument("OneLegStand: theta must be 25 x features");
  if (!theta.allFinite()) throw std::invalid_argument("OneLegStand: theta must be finite (the executor runs no other)");
  Episode& e = *episode_;
  // A fresh executor per episode (an episode a plant failure cut short leaves nothing behind):
  // empty channels, then Θ queued as the learner would queue it.
  while (e.params.try_peek() != nullptr) e.params.release();
  while (e.rollouts.try_peek() != nullptr) e.rollouts.release();
  while (e.metrics.try_peek() != nullptr) e.metrics.release();
  if (!rt::ok(e.exec.init(e.model, e.params, e.rollouts, e.model.start_posture_rad)))
    throw std::logic_error("OneLegStand: the executor refused its model");
  rt::EpisodeParams<NaoCap>* params = e.params.try_claim();
  params->resize({kNaoJoints, settings_.features, 0});
  params->theta = theta;
  params->episode_id = ++e.episodes;
  if (!rt::ok(params->plan_actions(e.model.features)))
    throw std::logic_error("OneLegStand: the actions of a finite theta could not be planned");
  e.params.publish();

  // Executor and plant take turns, as on the RT loop over a lockstep bus: read the plant, one tick
  // (hal::ControlStep: task.observe, Executor::tick, the task's command), one plant period with
  // that command. The first tick only returns to the start posture (kJumpToStart, nothing to
  // step); the second begins the episode, and the task's reset request returns the plant to
  // StandInit before its first period.
  hal::JointState state;
  hal::JointCommand cmd;
  double min_head = plant_.sensors().head_height_m;
  for (int tick = 0;; ++tick) {
    plant_.read(state);
    const rt::TickStatus ts = e.step.step(state, hal::BusStatus::kOk, cmd);
    if (ts == rt::TickStatus::kEpisodeDone) break;
    if (ts != rt::TickStatus::kEpisodeStarted && ts != rt::TickStatus::kRunning) {
      if (tick >= 2) throw std::logic_error("OneLegStand: the executor did not begin the episode");
      continue;
    }
    if (e.source.take_reset()) {
      plant_.reset();
      min_head = plant_.sensors().head_height_m;
    }
    plant_.step(cmd);
    min_head = std::min(min_head, plant_.sensors().head_height_m);
    if (observer_) observer_(e.exec.step() - 1, plant_);
  }
  const rt::RolloutRecord<NaoCap>* record = e.rollouts.try_peek();
  if (record == nullptr || !record->completed)
    throw std::logic_error("OneLegStand: the executor closed the episode without a record");
  e.last = *record;
  e.rollouts.release();
  while (e.metrics.try_peek() != nullptr) e.metrics.release();  // the result carries them

  OneLegStandResult r = score(min_head);
  r.reward = e.last.terminal_reward;  // the task's eq. 25, as the executor recorded it
  r.position_clamps = e.last.position_clamps;
  r.velocity_clamps = e.last.velocity_clamps;
  return r;
}

OneLegStandResult OneLegStandRunner::run_targets(
    int steps, const std::function<std::array<double, kNaoJoints>(int)>& target) {
  plant_.reset();
  double min_head = plant_.sensors().head_height_m;
  for (int t = 0; t < steps; ++t) {
    plant_.step(plant_.hold_command(target(t)));
    min_head = std::min(min_head, plant_.sensors().head_height_m);
    if (observer_) observer_(t, plant_);
  }
  return score(min_head);
}

// ---- pool -------------------------------------------------------------------------------------

struct OneLegStandPool::Impl {
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::condition_variable work_ready, work_done;
  const std::vector<NaoTheta>* batch = nullptr;
  std::vector<OneLegStandResult>* results = nullptr;
  std::size_t next = 0, finished = 0;
  std::uint64_t generation = 0;
  bool stop = false;
  int ready_workers = 0;
  std::exception_ptr error;

  void worker(const OneLegStandSettings& settings, const NaoPlantConfig& plant) {
    std::unique_ptr<OneLegStandRunner> runner;
    try {
      runner = std::make_unique<OneLegStandRunner>(settings, plant);  // this thread's own System
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
    }
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex);
    ++ready_workers;
    work_done.notify_all();
    for (;;) {
      work_ready.wait(lock, [&] { return stop || generation != seen; });
      if (stop) return;
      seen = generation;
      while (next < batch->size()) {
        const std::size_t i = next++;
        lock.unlock();
        OneLegStandResult r;
        std::exception_ptr failure;
        if (runner) {
          try {
            r = runner->run((*batch)[i]);
          } catch (...) {
            failure = std::current_exception();
          }
        }
        lock.lock();
        (*results)[i] = r;
        if (failure && !error) error = failure;
        ++finished;
      }
      work_done.notify_all();
    }
  }
};

OneLegStandPool::OneLegStandPool(int workers, const OneLegStandSettings& settings,
                                 const NaoPlantConfig& plant)
    : impl_(std::make_unique<Impl>()) {
  if (workers < 1) throw std::invalid_argument("OneLegStandPool: need at least one worker");
  for (int w = 0; w < workers; ++w)
    impl_->threads.emplace_back([this, settings, plant] { impl_->worker(settings, plant); });
  std::unique_lock<std::mutex> lock(impl_->mutex);
  impl_->work_done.wait(lock, [&] { return impl_->ready_workers == workers; });
  if (impl_->error) {
    const std::exception_ptr e = impl_->error;
    lock.unlock();
    {
      std::lock_guard<std::mutex> guard(impl_->mutex);
      impl_->stop = true;
    }
    impl_->work_ready.notify_all();
    for (auto& t : impl_->threads) t.join();
    std::rethrow_exception(e);
  }
}

OneLegStandPool::~OneLegStandPool() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stop = true;
  }
  impl_->work_ready.notify_all();
  for (auto& t : impl_->threads) t.join();
}

int OneLegStandPool::workers() const { return static_cast<int>(impl_->threads.size()); }

std::vector<OneLegStandResult> OneLegStandPool::evaluate(const std::vector<NaoTheta>& thetas) {
  std::vector<OneLegStandResult> results(thetas.size());
  std::unique_lock<std::mutex> lock(impl_->mutex);
  impl_->batch = &thetas;
  impl_->results = &results;
  impl_->next = 0;
  impl_->finished = 0;
  ++impl_->generation;
  impl_->work_ready.notify_all();
  impl_->work_done.wait(lock, [&] { return impl_->finished == thetas.size(); });
  impl_->batch = nullptr;
  impl_->results = nullptr;
  if (impl_->error) {
    const std::exception_ptr e = impl_->error;
    impl_->error = nullptr;
    std::rethrow_exception(e);
  }
  return results;
}

// ---- the reference motion -----------------------------------------------------------------------

namespace {
// 0 → 1 with zero slope at both ends.
double smooth_ramp(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return 0.5 - 0.5 * std::cos(x * 3.141592653589793);
}
}  // namespace

std::array<double, kNaoJoints> reference_one_leg_targets(int step, int steps) {
  // geometry.md §4 "Example one-leg stance" (a derived static pose): parallelogram roll of both
  // legs moves the CoM over the left foot, then the right leg folds (hip −0.80, knee 1.40,
  // ankle −0.70). The roll is a little larger than the static 0.273 rad so that the CoM keeps a
  // margin inside the left sole while the right leg's mass moves.
  const double t = static_cast<double>(step) / std::max(1, steps - 1);
  const double shift = smooth_ramp(t / 0.4);
  const double lift = smooth_ramp((t - 0.4) / 0.4);
  std::array<double, kNaoJoints> q = kStandInit;
  const double roll = 0.30 * shift;
  q[kLHipRoll] = -roll;
  q[kRHipRoll] = -roll;
  q[kLAnkleRoll] = roll;
  q[kRAnkleRoll] = roll;
  q[kRHipPitch] = kStandInit[kRHipPitch] + (-0.80 - kStandInit[kRHipPitch]) * lift;
  q[kRKneePitch] = kStandInit[kRKneePitch] + (1.40 - kStandInit[kRKneePitch]) * lift;
  q[kRAnklePitch] = kStandInit[kRAnklePitch] + (-0.70 - kStandInit[kRAnklePitch]) * lift;
  return q;
}

}  // namespace lsps::sim
