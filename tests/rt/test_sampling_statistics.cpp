// Sampling statistics (paper eqs. 10-12): over many episodes, a_t = Θ φ_t has mean M φ_t and
// covariance φ_tᵀφ_t (W Wᵀ + diag σ²). Checked entry by entry within 5 standard errors of the
// sample estimates (normal-theory standard errors), with a fixed seed.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "lsps/rt/features.hpp"
#include "lsps/rt/sampling.hpp"

using Cap = lsps::rt::DefaultCapacity;
using lsps::rt::Status;

namespace {

struct Moments {
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
};

Moments sample_action_moments(const lsps::rt::PolicyParams<Cap>& policy,
                              const Eigen::VectorXd& phi, int n, std::uint64_t seed) {
  lsps::rt::Rng rng(seed);
  lsps::rt::EpisodeParams<Cap> ep;
  const int d = policy.size.joints;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d);
  Eigen::MatrixXd sum2 = Eigen::MatrixXd::Zero(d, d);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(lsps::rt::sample_episode(policy, rng, static_cast<std::uint64_t>(i), ep), Status::kOk);
    const Eigen::VectorXd a = Eigen::MatrixXd(ep.theta) * phi;
    // Θ must be exactly M + W Zᵀ + E for the Z and E that travel with the rollout.
    const Eigen::MatrixXd recomposed = Eigen::MatrixXd(policy.mean) +
                                       Eigen::MatrixXd(policy.projection) * Eigen::MatrixXd(ep.latent_z).transpose() +
                                       Eigen::MatrixXd(ep.noise_e);
    EXPECT_LT((recomposed - Eigen::MatrixXd(ep.theta)).cwiseAbs().maxCoeff(), 1e-12);
    sum += a;
    sum2 += a * a.transpose();
  }
  Moments m;
  m.mean = sum / n;
  m.cov = sum2 / n - m.mean * m.mean.transpose();
  return m;
}

void expect_moments_match(const Moments& m, const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                          int n) {
  const int d = static_cast<int>(mean.size());
  for (int i = 0; i < d; ++i) {
    EXPECT_NEAR(m.mean(i), mean(i), 5.0 * std::sqrt(cov(i, i) / n)) << "mean " << i;
    for (int j = 0; j < d; ++j) {
      // Var of a sample covariance entry ≈ (Σii Σjj + Σij²) / n for Gaussian data.
      const double se = std::sqrt((cov(i, i) * cov(j, j) + cov(i, j) * cov(i, j)) / n);
      EXPECT_NEAR(m.cov(i, j), cov(i, j), 5.0 * se) << "cov " << i << "," << j;
    }
  }
}

lsps::rt::PolicyParams<Cap> make_policy(int d, int p, int nlat, bool isotropic) {
  lsps::rt::PolicyParams<Cap> policy;
  EXPECT_EQ(policy.resize({d, p, nlat}), Status::kOk);
  for (int j = 0; j < d; ++j) {
    for (int k = 0; k < p; ++k) policy.mean(j, k) = 0.1 * (j + 1) - 0.05 * k;
    for (int l = 0; l < nlat; ++l) policy.projection(j, l) = std::sin(1.0 + j + 3.0 * l);
    policy.variance(j) = isotropic ? 0.3 : 0.1 + 0.05 * j;
  }
  return policy;
}

}  // namespace

TEST(SamplingStatistics, IsotropicMatchesPaperEq12) {
  lsps::rt::FeatureTable<Cap> features;
  lsps::rt::FeatureSettings fs;
  fs.features = 5;
  fs.steps = 20;
  ASSERT_EQ(features.init(fs), Status::kOk);
  const auto policy = make_policy(6, 5, 2, true);
  const int n = 20000;
  for (int t : {0, 7, 19}) {
    const Eigen::VectorXd phi = features.row(t).transpose();
    const Eigen::MatrixXd w = policy.projection;
    const Eigen::MatrixXd cov =
        phi.squaredNorm() * (w * w.transpose() + 0.3 * Eigen::MatrixXd::Identity(6, 6));
    const Moments m = sample_action_moments(policy, phi, n, 1000 + t);
    expect_moments_match(m, Eigen::MatrixXd(policy.mean) * phi, cov, n);
  }
}

TEST(SamplingStatistics, PerJointVarianceGivesDiagonalNoise) {
  const auto policy = make_policy(5, 4, 3, false);
  Eigen::VectorXd phi(4);
  phi << 0.1, 0.5, 0.3, 0.1;
  const Eigen::MatrixXd w = policy.projection;
  const Eigen::MatrixXd cov =
      phi.squaredNorm() * (w * w.transpose() + Eigen::VectorXd(policy.variance).asDiagonal().toDenseMatrix());
  const int n = 20000;
  const Moments m = sample_action_moments(policy, phi, n, 77);
  expect_moments_match(m, Eigen::MatrixXd(policy.mean) * phi, cov, n);
}

TEST(SamplingStatistics, SameSeedReproducesEpisodes) {
  const auto policy = make_policy(4, 3, 2, true);
  lsps::rt::Rng a(5), b(5);
  lsps::rt::EpisodeParams<Cap> ea, eb;
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(lsps::rt::sample_episode(policy, a, i, ea), Status::kOk);
    ASSERT_EQ(lsps::rt::sample_episode(policy, b, i, eb), Status::kOk);
    EXPECT_EQ(Eigen::MatrixXd(ea.theta), Eigen::MatrixXd(eb.theta));
  }
}

TEST(SamplingStatistics, InvalidPolicyIsRejectedAndOutputUntouched) {
  auto policy = make_policy(4, 3, 2, true);
  policy.variance(1) = -1.0;
  lsps::rt::Rng rng(1);
  lsps::rt::EpisodeParams<Cap> ep;
  ep.episode_id = 123;
  EXPECT_EQ(lsps::rt::sample_episode(policy, rng, 9, ep), Status::kInvalidSetting);
  EXPECT_EQ(ep.episode_id, 123u);
  policy.variance(1) = 0.1;
  policy.mean(0, 0) = std::nan("");
  EXPECT_EQ(lsps::rt::sample_episode(policy, rng, 9, ep), Status::kNonFinite);
}

// mirror_episode: Θ' = M − W Zᵀ − E recomposed from the negated Z and E; a source of another size,
// or the output itself as the source, is refused and leaves the output as it was.
TEST(SamplingStatistics, MirrorEpisodeNegatesTheNoiseAboutTheMeanAndRefusesAMismatchedSource) {
  const auto policy = make_policy(4, 3, 2, false);
  lsps::rt::Rng rng(9);
  lsps::rt::EpisodeParams<Cap> drawn, mirror;
  ASSERT_EQ(lsps::rt::sample_episode(policy, rng, 1, drawn), Status::kOk);
  ASSERT_EQ(lsps::rt::mirror_episode(policy, drawn.latent_z, drawn.noise_e, 2, mirror), Status::kOk);
  EXPECT_EQ(mirror.episode_id, 2u);
  EXPECT_EQ(Eigen::MatrixXd(mirror.latent_z), -Eigen::MatrixXd(drawn.latent_z));
  EXPECT_EQ(Eigen::MatrixXd(mirror.noise_e), -Eigen::MatrixXd(drawn.noise_e));
  const Eigen::MatrixXd expected = Eigen::MatrixXd(policy.mean) -
                                   Eigen::MatrixXd(policy.projection) * Eigen::MatrixXd(drawn.latent_z).transpose() -
                                   Eigen::MatrixXd(drawn.noise_e);
  EXPECT_LT((expected - Eigen::MatrixXd(mirror.theta)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((Eigen::MatrixXd(mirror.theta) - Eigen::MatrixXd(drawn.theta)).norm(), 0.1);

  const auto other = make_policy(4, 3, 1, false);  // another latent size
  lsps::rt::EpisodeParams<Cap> untouched = mirror;
  EXPECT_EQ(lsps::rt::mirror_episode(other, drawn.latent_z, drawn.noise_e, 3, mirror), Status::kInvalidSize);
  EXPECT_EQ(mirror.episode_id, 2u);
  EXPECT_EQ(Eigen::MatrixXd(mirror.theta), Eigen::MatrixXd(untouched.theta));
  EXPECT_EQ(lsps::rt::mirror_episode(policy, mirror.latent_z, mirror.noise_e, 4, mirror), Status::kInvalidSize);
  EXPECT_EQ(lsps::rt::mirror_episode(policy, drawn.latent_z, mirror.noise_e, 5, mirror), Status::kInvalidSize);
  EXPECT_EQ(mirror.episode_id, 2u);
}
