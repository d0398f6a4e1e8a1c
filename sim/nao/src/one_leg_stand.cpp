#include "lsps/sim/one_leg_stand.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace lsps::sim {

double OneLegStandReward::operator()(double head_m, double right_foot_m,
                                     double left_foot_m) const noexcept {
  if (!std::isfinite(head_m) || !std::isfinite(right_foot_m) || !std::isfinite(left_foot_m))
    return std::nan("");
  const double h = std::clamp(head_m, 0.0, head_max_m);
  const double rf = std::clamp(right_foot_m, 0.0, right_foot_max_m);
  const double lf = std::max(left_foot_m, 0.0);
  return std::exp(alpha_per_m * h + beta_per_m * rf - gamma_per_m * lf - lambda_max());
}

double right_foot_clearance_m(const NaoSensors& s) noexcept { return s.right_foot_mean_height_m; }
double left_foot_clearance_m(const NaoSensors& s) noexcept { return s.left_foot_mean_height_m; }

double OneLegStandReward::operator()(const NaoSensors& s) const noexcept {
  return (*this)(s.head_height_m, right_foot_clearance_m(s), left_foot_clearance_m(s));
}

OneLegStandRunner::OneLegStandRunner(const OneLegStandSettings& settings,
                                     const NaoPlantConfig& plant)
    : settings_(settings), plant_(plant) {
  rt::FeatureSettings fs;
  fs.features = settings.features;
  fs.steps = settings.steps;
  if (!ok(features_.init(fs)))
    throw std::invalid_argument("OneLegStand: bad feature settings (features, steps)");
  standinit_head_m_ = plant_.sensors().head_height_m;
}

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
  plant_.reset();
  const auto& lower = plant_.lower_limits_rad();
  const auto& upper = plant_.upper_limits_rad();
  const double dt = plant_.config().control_period_s;
  std::array<double, kNaoJoints> max_step{};
  for (int j = 0; j < kNaoJoints; ++j)
    max_step[j] = plant_.max_velocity_rad_s()[j] * dt;

  hal::JointCommand cmd = plant_.hold_command(kStandInit);
  std::array<double, kNaoJoints> last = kStandInit;
  OneLegStandResult counts;
  double min_head = plant_.sensors().head_height_m;
  for (int t = 0; t < settings_.steps; ++t) {
    const auto phi = features_.row(t);
    for (int j = 0; j < kNaoJoints; ++j) {
      double a = 0.0;
      for (int k = 0; k < settings_.features; ++k) a += theta(j, k) * phi(k);
      double target = last[j] + a;
      if (!std::isfinite(target)) target = last[j];
      const double lo = last[j] - max_step[j], hi = last[j] + max_step[j];
      if (target < lo || target > hi) ++counts.velocity_clamps;
      target = std::clamp(target, lo, hi);
      if (target < lower[j] || target > upper[j]) ++counts.position_clamps;
      last[j] = std::clamp(target, lower[j], upper[j]);
      cmd.joint[j].position_rad = last[j];
    }
    plant_.step(cmd);
    min_head = std::min(min_head, plant_.sensors().head_height_m);
    if (observer_) observer_(t, plant_);
  }
  OneLegStandResult r = score(min_head);
  r.position_clamps = counts.position_clamps;
  r.velocity_clamps = counts.velocity_clamps;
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
