// Embedding lsps in someone else's real-time loop: the stack owns the loop and calls
// Executor::tick() from its control callback (as with libfranka or ros2_control's update()).
// Exits 0 when one full episode ran and its rollout arrived.
#include <cstdio>
#include <memory>

#include <lsps/rt/rt.hpp>

namespace rt = lsps::rt;
using Cap = rt::Capacity<double, 7, 10, 3, 200, 4, 4>;  // a 7-joint arm
using Exec = rt::Executor<Cap>;

int main() {
  auto model = std::make_unique<rt::ExecutorModel<Cap>>();
  rt::FeatureSettings fs;
  fs.features = 10;
  fs.steps = 100;
  if (model->init({7, 10, 3}, fs, 0.001) != rt::Status::kOk) return 1;
  auto params = std::make_unique<Exec::ParamsChannel>();
  auto rollouts = std::make_unique<Exec::RolloutChannel>();
  auto exec = std::make_unique<Exec>();
  if (exec->init(*model, *params, *rollouts, Cap::JointVector::Zero(7)) != rt::Status::kOk) return 2;

  rt::PolicyParams<Cap> policy;
  policy.resize({7, 10, 3});
  policy.variance.setConstant(1e-3);
  rt::Rng rng(42);
  auto episode = std::make_unique<rt::EpisodeParams<Cap>>();
  rt::sample_episode(policy, rng, 1, *episode);
  if (episode->plan_actions(model->features) != rt::Status::kOk) return 2;
  params->try_push(*episode);

  // The stack's own 1 kHz callback, here driven by a plain loop.
  rt::NoReward<Cap> reward;
  Cap::JointVector q = Cap::JointVector::Zero(7), cmd = Cap::JointVector::Zero(7);
  auto control_callback = [&]() noexcept { return exec->tick(q, true, reward, cmd); };
  for (int i = 0; i < 200; ++i) {
    control_callback();
    q = cmd;
  }
  rt::RolloutRecord<Cap>* r = rollouts->try_peek();
  if (r == nullptr || !r->completed || r->steps != 100) return 3;
  std::printf("consumer: episode %llu, %d steps, %llu ticks\n",
              static_cast<unsigned long long>(r->episode_id), r->steps,
              static_cast<unsigned long long>(exec->counters().ticks));
  return 0;
}
