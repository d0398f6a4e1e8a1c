// run/episode_wire: what a rollout worker in another process receives and sends back. Every field
// survives the trip exactly; the message holds the used sizes only (its length is worked out by
// hand below); every truncation, a foreign message, sizes beyond the capacity and trailing bytes are
// refused with a reason (and, under ASan, without reading out of bounds).
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "lsps/run/episode_wire.hpp"

using namespace lsps;
using run::Bytes;
using Params = rt::EpisodeParams<run::WireCap>;
using Record = rt::RolloutRecord<run::WireCap>;

namespace {

std::unique_ptr<Params> some_episode() {
  auto p = std::make_unique<Params>();
  EXPECT_TRUE(rt::ok(p->resize({5, 4, 2})));
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) {
      p->theta(i, j) = 0.1 * i - 0.37 * j + 1e-17 * (i + 1);
      p->noise_e(i, j) = -0.01 * (i * 4 + j);
    }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j) p->latent_z(i, j) = 3.0 * i - j;
  p->episode_id = 0x1234567890ULL;
  p->policy_version = 77;
  p->evaluation = true;
  return p;
}

std::unique_ptr<Record> some_record(int steps) {
  auto r = std::make_unique<Record>();
  r->size = {3, 4, 2};
  r->episode_id = 991;
  r->policy_version = 12;
  r->completed = true;
  r->reward_nonfinite = true;
  r->steps = steps;
  r->start_q_cmd_rad.resize(3);
  r->start_q_cmd_rad << 0.5, -0.25, 1.0 / 3.0;
  r->q_cmd_rad.resize(steps, 3);
  r->q_meas_rad.resize(steps, 3);
  r->rewards.resize(steps);
  for (int t = 0; t < steps; ++t) {
    for (int j = 0; j < 3; ++j) {
      r->q_cmd_rad(t, j) = 0.01 * t + j;
      r->q_meas_rad(t, j) = -0.02 * t * j;
    }
    r->rewards(t) = 1.0 / (t + 1);
  }
  r->terminal_reward = -2.5;
  r->position_clamps = 3;
  r->velocity_clamps = 4;
  r->nonfinite_actions = 5;
  return r;
}

}  // namespace

TEST(EpisodeWire, AnEpisodeArrivesExactlyWithTheUsedSizesOnly) {
  const auto p = some_episode();
  Bytes b;
  run::encode_episode(*p, b);
  // header 3 × 4, sizes 3 × 4, ids 2 × 8, the flag 1, then Θ (5 × 4), Z (4 × 2), E (5 × 4) doubles.
  EXPECT_EQ(b.size(), 12u + 12u + 16u + 1u + (20u + 8u + 20u) * 8u);
  auto q = std::make_unique<Params>();
  std::string why;
  ASSERT_TRUE(run::decode_episode(b.data(), b.size(), *q, why)) << why;
  EXPECT_EQ(q->size.joints, 5);
  EXPECT_EQ(q->size.features, 4);
  EXPECT_EQ(q->size.latent, 2);
  EXPECT_EQ(q->episode_id, p->episode_id);
  EXPECT_EQ(q->policy_version, 77u);
  EXPECT_TRUE(q->evaluation);
  EXPECT_EQ(q->theta, p->theta);
  EXPECT_EQ(q->latent_z, p->latent_z);
  EXPECT_EQ(q->noise_e, p->noise_e);
  EXPECT_EQ(q->actions.rows(), 0);  // the receiver plans
}

TEST(EpisodeWire, AResultArrivesExactlyWithItsMetrics) {
  const auto r = some_record(7);
  hal::EpisodeMetrics m;
  m.episode_id = 991;
  m.count = 2;
  m.values[0] = 0.125;
  m.values[1] = -9.0;
  Bytes b;
  run::encode_result(*r, &m, b);
  // header 12, sizes 12, ids 16, flags 1, steps 4, counts 12, terminal 8, start q 3 × 8,
  // q_cmd and q_meas 2 × 7 × 3 × 8, rewards 7 × 8, metric count 4 and 2 × 8.
  EXPECT_EQ(b.size(), 12u + 12u + 16u + 1u + 4u + 12u + 8u + 24u + 2u * 168u + 56u + 4u + 16u);
  auto q = std::make_unique<Record>();
  hal::EpisodeMetrics n;
  bool has = false;
  std::string why;
  ASSERT_TRUE(run::decode_result(b.data(), b.size(), *q, n, has, why)) << why;
  EXPECT_EQ(q->episode_id, 991u);
  EXPECT_EQ(q->policy_version, 12u);
  EXPECT_TRUE(q->completed);
  EXPECT_FALSE(q->aborted);
  EXPECT_FALSE(q->evaluation);
  EXPECT_TRUE(q->reward_nonfinite);
  EXPECT_EQ(q->steps, 7);
  EXPECT_EQ(q->start_q_cmd_rad, r->start_q_cmd_rad);
  EXPECT_EQ(q->q_cmd_rad, r->q_cmd_rad);
  EXPECT_EQ(q->q_meas_rad, r->q_meas_rad);
  EXPECT_EQ(q->rewards, r->rewards);
  EXPECT_EQ(q->terminal_reward, -2.5);
  EXPECT_EQ(q->position_clamps, 3u);
  EXPECT_EQ(q->velocity_clamps, 4u);
  EXPECT_EQ(q->nonfinite_actions, 5u);
  EXPECT_DOUBLE_EQ(q->total_return(), r->total_return());
  ASSERT_TRUE(has);
  EXPECT_EQ(n.episode_id, 991u);
  ASSERT_EQ(n.count, 2);
  EXPECT_EQ(n.values[0], 0.125);
  EXPECT_EQ(n.values[1], -9.0);

  // An aborted episode without metrics: none arrive.
  auto cut = some_record(2);
  cut->completed = false;
  cut->aborted = true;
  run::encode_result(*cut, nullptr, b);
  ASSERT_TRUE(run::decode_result(b.data(), b.size(), *q, n, has, why)) << why;
  EXPECT_FALSE(has);
  EXPECT_TRUE(q->aborted);
  EXPECT_EQ(q->steps, 2);
}

TEST(EpisodeWire, EveryTruncationAndForeignMessageIsRefusedWithAReason) {
  const auto p = some_episode();
  Bytes ep;
  run::encode_episode(*p, ep);
  auto q = std::make_unique<Params>();
  std::string why;
  for (std::size_t n = 0; n < ep.size(); ++n) {
    Bytes cut(ep.begin(), ep.begin() + static_cast<std::ptrdiff_t>(n));  // its own buffer: ASan sees an over-read
    why.clear();
    EXPECT_FALSE(run::decode_episode(cut.data(), cut.size(), *q, why)) << n;
    EXPECT_FALSE(why.empty()) << n;
  }
  Bytes longer = ep;
  longer.push_back(0);
  EXPECT_FALSE(run::decode_episode(longer.data(), longer.size(), *q, why));
  EXPECT_NE(why.find("after its end"), std::string::npos) << why;

  const auto r = some_record(5);
  Bytes res;
  run::encode_result(*r, nullptr, res);
  auto rec = std::make_unique<Record>();
  hal::EpisodeMetrics m;
  bool has = false;
  for (std::size_t n = 0; n < res.size(); ++n) {
    Bytes cut(res.begin(), res.begin() + static_cast<std::ptrdiff_t>(n));
    why.clear();
    EXPECT_FALSE(run::decode_result(cut.data(), cut.size(), *rec, m, has, why)) << n;
    EXPECT_FALSE(why.empty()) << n;
  }
  // A result is not an episode, and the other way round.
  EXPECT_FALSE(run::decode_episode(res.data(), res.size(), *q, why));
  EXPECT_NE(why.find("not an lsps episode"), std::string::npos) << why;
  EXPECT_FALSE(run::decode_result(ep.data(), ep.size(), *rec, m, has, why));
  // Another format version: the peers run different builds.
  Bytes other = ep;
  other[4] = 9;
  EXPECT_FALSE(run::decode_episode(other.data(), other.size(), *q, why));
  EXPECT_NE(why.find("different lsps builds"), std::string::npos) << why;
  // Sizes beyond the capacity (64 joints).
  Bytes big = ep;
  big[12] = 64;
  EXPECT_FALSE(run::decode_episode(big.data(), big.size(), *q, why));
  EXPECT_NE(why.find("capacity"), std::string::npos) << why;
  // More steps than the capacity.
  Bytes steps = res;
  const std::int32_t too_many = run::WireCap::kMaxSteps + 1;
  std::memcpy(steps.data() + 41, &too_many, sizeof too_many);
  EXPECT_FALSE(run::decode_result(steps.data(), steps.size(), *rec, m, has, why));
  EXPECT_NE(why.find("steps"), std::string::npos) << why;
}
