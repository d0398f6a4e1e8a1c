// lsps-experiment: the paper's inverse-kinematics experiments, one subcommand each.
//   lsps-experiment fig3 --out DIR [--seeds N --iterations N ...]
//   lsps-experiment fig4 --out DIR [--seeds N --iterations N --max-latent 12 ...]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <map>

#include "lsps/apps/circle_task.hpp"
#include "lsps/learner/experiments/figures.hpp"

using namespace lsps::learner::experiments;

namespace {

std::string g_residual = "new";
std::string g_eigensolver =
    lsps::learner::default_eigensolver() == lsps::learner::Eigensolver::kLapack ? "lapack" : "eigen";

void add_common(CLI::App& app, ArmConfig& c, std::string& out, std::string& weighting, std::string& transform) {
  app.add_option("--residual-mean", g_residual, "W/variance steps about the new mean (new) or the sampling mean (old)")
      ->check(CLI::IsMember({"new", "old"}));
  AlgorithmSettings& s = c.algorithm;
  app.add_option("--out", out, "output folder (CSV, PNG, gnuplot script)")->required();
  app.add_option("--seeds", c.seeds, "independent runs per setting")->check(CLI::PositiveNumber);
  app.add_option("--first-seed", c.first_seed, "seed of the first run");
  app.add_option("--iterations", c.iterations, "policy updates per run")->check(CLI::PositiveNumber);
  app.add_option("--threads", c.threads, "worker threads")->check(CLI::PositiveNumber);
  app.add_option("--links", c.links, "arm links d")->check(CLI::PositiveNumber);
  app.add_option("--features", c.features, "time-dependent Gaussians P")->check(CLI::PositiveNumber);
  app.add_option("--feature-width", c.feature_width, "Gaussian width in phase units (0: centre spacing)");
  app.add_option("--rollouts", s.rollouts, "rollouts per iteration (the budget of every algorithm)")->check(CLI::PositiveNumber);
  app.add_option("--cmaes-lambda", s.cmaes_lambda, "lambda of cmaes_lambda and sep_cmaes (cmaes: Hansen's default)")
      ->check(CLI::PositiveNumber);
  app.add_option("--power-best-k", s.power_best_k, "power_adaptive: importance sampling, best k rollouts (0 = off)");
  app.add_option("--latent", s.latent, "PePPcEr latent dimensions n")->check(CLI::PositiveNumber);
  app.add_option("--sigma", s.initial_sigma, "initial exploration sigma of E (PePPcEr, adaptive PoWER)");
  app.add_option("--power-sigma", s.power_static_sigma, "sigma of static PoWER");
  app.add_option("--w-scale", s.w_scale, "std of the random initial W entries");
  app.add_option("--cmaes-sigma", s.cmaes_sigma0, "CMA-ES sigma0");
  app.add_option("--cmaes-eigensolver", g_eigensolver,
                 "CMA-ES eigendecomposition: lapack (dsyevd; the default where built) or eigen (Eigen's solver)")
      ->check(CLI::IsMember({"lapack", "eigen"}));
  app.add_option("--cmaes-decomposition-gap", s.cmaes_decomposition_gap,
                 "CMA-ES lazy eigendecomposition: redo it after kappa*lambda/((c1+cmu)N) evaluations "
                 "(0.5: purecma.py, the default here; 0.1: pycma, the library's default; 0: every generation)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--floor", s.variance_floor, "variance floor");
  app.add_option("--ceiling", s.variance_ceiling, "variance ceiling");
  app.add_option("--weighting", weighting, "rtg (reward-to-go Q_t) or return")->check(CLI::IsMember({"rtg", "return"}));
  app.add_option("--transform", transform, "none, shift or exp")->check(CLI::IsMember({"none", "shift", "exp"}));
  app.add_option("--beta", s.weighting.beta, "exp transform: beta");
  app.add_option("--best-k", s.weighting.importance_best_k, "importance sampling: best k rollouts (0 = off)");
  app.add_flag("--ard", s.ard, "PePPcEr: ARD prior on W's columns, prunes latent directions from n = --latent");
  app.add_option("--ard-prune", s.ard_prune, "ARD: prune a direction when alpha_k * mean variance exceeds this")
      ->check(CLI::Range(1.0, 1e300));
  app.add_option("--ard-data-scale", s.ard_data_scale, "ARD: read the batch as this times N samples (< 1: stronger prior)")
      ->check(CLI::PositiveNumber);
}

void apply_strings(ArmConfig& c, const std::string& weighting, const std::string& transform) {
  using lsps::learner::RewardTransform;
  using lsps::learner::WeightMode;
  c.algorithm.residual_mean =
      g_residual == "old" ? lsps::learner::ResidualMean::kSampling : lsps::learner::ResidualMean::kUpdated;
  c.algorithm.weighting.mode = weighting == "return" ? WeightMode::kReturn : WeightMode::kRewardToGo;
  c.algorithm.cmaes_eigensolver =
      g_eigensolver == "lapack" ? lsps::learner::Eigensolver::kLapack : lsps::learner::Eigensolver::kEigen;
  c.algorithm.weighting.transform = transform == "exp"     ? RewardTransform::kExponential
                                    : transform == "shift" ? RewardTransform::kShiftMin
                                                           : RewardTransform::kNone;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lsps-experiment: the paper's Fig. 3 and Fig. 4 on the planar arm"};
  app.require_subcommand(1);

  ArmConfig c3 = default_fig3_config();
  c3.make_task = lsps::apps::circle_task;  // the paper's planar arm (sim/arm)
  std::string out3, weighting3 = "rtg", transform3 = "exp";
  std::vector<std::string> algs3 = {"peppcer_iso",          "peppcer_diag", "power_static", "power_adaptive",
                                    "power_adaptive_joint", "cmaes",        "cmaes_lambda"};
  const std::string all_names =
      "peppcer_iso peppcer_diag power_static power_adaptive power_adaptive_joint cmaes cmaes_lambda sep_cmaes";
  CLI::App* fig3 = app.add_subcommand("fig3", "PePPcEr vs PoWER vs CMA-ES, 20-link arm");
  add_common(*fig3, c3, out3, weighting3, transform3);
  fig3->add_option("--algorithms", algs3, all_names);

  ArmConfig c4 = default_fig4_config();
  c4.make_task = lsps::apps::circle_task;
  std::string out4, weighting4 = "rtg", transform4 = "exp", variant4 = "peppcer_diag";
  int max_latent = 12, min_latent = 1, window = 50;
  std::vector<std::string> baselines4;
  CLI::App* fig4 = app.add_subcommand("fig4", "PePPcEr over latent dimensions n, 12-link arm");
  add_common(*fig4, c4, out4, weighting4, transform4);
  fig4->add_option("--variant", variant4, "peppcer_diag or peppcer_iso");
  fig4->add_option("--max-latent", max_latent, "n = min..max")->check(CLI::PositiveNumber);
  fig4->add_option("--min-latent", min_latent, "n = min..max (with --ard: --min-latent 12 --max-latent 12 runs n_max = 12 only)")
      ->check(CLI::PositiveNumber);
  fig4->add_option("--window", window, "average the metric over the last window iterations");
  fig4->add_option("--baselines", baselines4, "algorithms drawn as reference lines (same window): " + all_names);

  CLI11_PARSE(app, argc, argv);
  try {
    if (*fig3) {
      apply_strings(c3, weighting3, transform3);
      std::vector<Algorithm> algs;
      for (const std::string& s : algs3) {
        Algorithm a;
        if (!parse_algorithm(s, a)) throw std::invalid_argument("unknown algorithm " + s);
        algs.push_back(a);
      }
      const Fig3Result r = run_fig3(c3, algs, out3);
      std::printf("%-28s %14s %14s %14s %14s\n", "algorithm", "it 50", "it 100", "it 200", "last");
      for (const Curve& cv : r.curves) {
        std::printf("%-28s", cv.name.c_str());
        for (std::size_t it : {std::size_t{50}, std::size_t{100}, std::size_t{200}, cv.mean.size() - 1})
          if (it < cv.mean.size()) std::printf(" %6.3f +- %5.3f", cv.mean[it], cv.stddev[it]);
        int failed = 0;
        for (int f : cv.update_failures) failed += f;
        if (cv.effective_latent.front() >= 0) {
          std::printf("  effective n:");
          for (int e : cv.effective_latent) std::printf(" %d", e);
        }
        if (failed > 0) std::printf("  failed updates %d (policy kept)", failed);
        std::printf("\n");
      }
      std::printf("wall time %.1f s on %d threads; output in %s\n", r.wall_s, c3.threads, out3.c_str());
    } else {
      apply_strings(c4, weighting4, transform4);
      Algorithm v;
      if (!parse_algorithm(variant4, v)) throw std::invalid_argument("unknown variant " + variant4);
      std::vector<Algorithm> base;
      for (const std::string& s : baselines4) {
        Algorithm a;
        if (!parse_algorithm(s, a)) throw std::invalid_argument("unknown algorithm " + s);
        base.push_back(a);
      }
      const Fig4Result r = run_fig4(c4, v, max_latent, window, out4, base, min_latent);
      for (const Fig4Point& p : r.points)
        std::printf("n = %2d: %7.3f +- %6.3f   effective n %.1f [%d, %d]   failed updates %d\n", p.latent, p.mean,
                    p.stddev, p.effective_latent_mean, p.effective_latent_min, p.effective_latent_max, p.update_failures);
      for (const Fig4Baseline& b : r.baselines)
        std::printf("%-32s %7.3f +- %6.3f   failed updates %d\n", b.name.c_str(), b.mean, b.stddev, b.update_failures);
      std::printf("wall time %.1f s on %d threads; output in %s\n", r.wall_s, c4.threads, out4.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lsps-experiment: %s\n", e.what());
    return 1;
  }
  return 0;
}
