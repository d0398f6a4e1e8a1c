#include "lsps/learner/experiments/figures.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>

#include "lsps/learner/experiments/episode_runner.hpp"
#include "lsps/learner/peppcer.hpp"
#include "lsps/learner/rt_bridge.hpp"
#include "lsps/rt/features.hpp"
#include "plot.hpp"

namespace lsps::learner::experiments {
namespace {

using Clock = std::chrono::steady_clock;

Eigen::MatrixXd make_features(const ArmConfig& c) {
  rt::FeatureSettings fs;
  fs.features = c.features;
  fs.steps = c.steps;
  fs.width = c.feature_width;
  rt::FeatureTable<learner::Cap> table;
  if (const rt::Status st = table.init(fs); !rt::ok(st))
    throw std::invalid_argument(std::string("features: ") + rt::to_string(st));
  return learner::feature_matrix(table);
}

void summarise(Curve& c) {
  const std::size_t n = c.runs.front().size();
  const double k = static_cast<double>(c.runs.size());
  c.mean.assign(n, 0.0);
  c.stddev.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0.0, sq = 0.0;
    for (const auto& r : c.runs) sum += r[i];
    const double m = sum / k;
    for (const auto& r : c.runs) sq += (r[i] - m) * (r[i] - m);
    c.mean[i] = m;
    c.stddev[i] = c.runs.size() > 1 ? std::sqrt(sq / (k - 1.0)) : 0.0;  // sample std over seeds
  }
}

std::vector<int> table_iterations(int last) {
  std::vector<int> out;
  for (int it : {0, 50, 100, 200, 500})
    if (it <= last) out.push_back(it);
  if (out.back() != last) out.push_back(last);
  return out;
}

std::uint64_t run_seed(const ArmConfig& c, int seed_index) { return c.first_seed + static_cast<std::uint64_t>(seed_index); }

struct OneRun {
  std::vector<double> curve;
  int effective_latent = -1;
  RunStats stats;
};

OneRun one_run(const ArmConfig& c, Algorithm a, const AlgorithmSettings& s, const Eigen::MatrixXd& features,
               int seed_index) {
  const OfflineTask task = c.make_task(c.links, c.steps);
  const std::uint64_t seed = run_seed(c, seed_index);
  // The same episode-noise stream seed and W seed per seed index for every algorithm.
  auto learner = make_learner(a, s, features, c.links, 0x9e3779b97f4a7c15ULL ^ seed);
  rt::Rng rng(seed);
  OneRun out;
  out.curve = run_learning(*learner, task, features, rng, c.iterations, s.rollouts, &out.stats);
  if (const auto* p = dynamic_cast<const learner::Peppcer*>(learner.get())) out.effective_latent = p->effective_latent();
  if (out.stats.update_failures > 0)
    std::fprintf(stderr, "%s, seed %llu: %d failed updates kept the previous policy (first: %s)\n",
                 learner->name().c_str(), static_cast<unsigned long long>(seed), out.stats.update_failures,
                 out.stats.first_failure.c_str());
  return out;
}

}  // namespace

Fig3Result run_fig3(const ArmConfig& c, const std::vector<Algorithm>& algorithms, const std::string& out_dir) {
  if (!c.make_task) throw std::invalid_argument("fig3: no task (ArmConfig::make_task)");
  if (c.seeds < 1 || c.iterations < 1) throw std::invalid_argument("fig3: need seeds >= 1 and iterations >= 1");
  std::filesystem::create_directories(out_dir);
  const Eigen::MatrixXd features = make_features(c);
  const auto start = Clock::now();
  Fig3Result res;
  res.curves.resize(algorithms.size());
  for (std::size_t a = 0; a < algorithms.size(); ++a) {
    res.curves[a].name = to_string(algorithms[a]);
    res.curves[a].runs.resize(static_cast<std::size_t>(c.seeds));
    res.curves[a].effective_latent.assign(static_cast<std::size_t>(c.seeds), -1);
    res.curves[a].update_failures.assign(static_cast<std::size_t>(c.seeds), 0);
  }
  const int jobs = static_cast<int>(algorithms.size()) * c.seeds;
  parallel_for(jobs, c.threads, [&](int job) {
    const std::size_t a = static_cast<std::size_t>(job / c.seeds);
    const int seed = job % c.seeds;
    OneRun r = one_run(c, algorithms[a], c.algorithm, features, seed);
    const std::size_t k = static_cast<std::size_t>(seed);
    res.curves[a].runs[k] = std::move(r.curve);
    res.curves[a].effective_latent[k] = r.effective_latent;
    res.curves[a].update_failures[k] = r.stats.update_failures;
  });
  res.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  for (Curve& cv : res.curves) summarise(cv);

  std::vector<std::string> cols;
  for (Algorithm a : algorithms) cols.push_back(short_name(a));
  write_curves_csv(out_dir + "/fig3_curves.csv", res.curves, cols);
  {
    std::ofstream t(out_dir + "/fig3_table.csv");
    t << "algorithm,iteration,mean_sum_distance_m,std_sum_distance_m\n";
    for (std::size_t a = 0; a < algorithms.size(); ++a)
      for (int it : table_iterations(c.iterations)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%s,%d,%.4f,%.4f\n", cols[a].c_str(), it, res.curves[a].mean[static_cast<std::size_t>(it)],
                      res.curves[a].stddev[static_cast<std::size_t>(it)]);
        t << buf;
      }
  }
  {
    // Per run: the final metric, PePPcEr's latent directions in use at the end, refused updates.
    std::ofstream t(out_dir + "/fig3_runs.csv");
    t << "algorithm,seed,final_sum_distance_m,effective_latent,update_failures\n";
    for (std::size_t a = 0; a < algorithms.size(); ++a)
      for (int k = 0; k < c.seeds; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        char buf[160];
        std::snprintf(buf, sizeof buf, "%s,%llu,%.4f,%d,%d\n", cols[a].c_str(),
                      static_cast<unsigned long long>(run_seed(c, k)), res.curves[a].runs[i].back(),
                      res.curves[a].effective_latent[i], res.curves[a].update_failures[i]);
        t << buf;
      }
  }
  std::string script = "set terminal pngcairo size 900,600 font ',11'\nset output '" + out_dir +
                       "/fig3.png'\nset datafile separator ','\nset logscale y\nset grid\n"
                       "set xlabel 'iteration'\nset ylabel 'sum of distances to the target [m]'\n"
                       "set title 'Fig. 3: " + std::to_string(c.links) + "-link arm, " + std::to_string(c.algorithm.rollouts) +
                       " rollouts/iteration, mean +- std over " + std::to_string(c.seeds) + " seeds'\n"
                       "set key top right\nset style fill transparent solid 0.2 noborder\nplot ";
  const char* colours[] = {"#d62728", "#ff7f0e", "#1f77b4", "#17becf", "#2ca02c", "#9467bd", "#8c564b", "#e377c2"};
  for (std::size_t a = 0; a < algorithms.size(); ++a) {
    const int m = static_cast<int>(2 + 2 * a), s = m + 1;
    const std::string col = colours[a % 8];
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "'%s/fig3_curves.csv' skip 1 using 1:(column(%d)-column(%d)>1e-3?column(%d)-column(%d):1e-3):(column(%d)+column(%d)) "
                  "with filledcurves lc rgb '%s' notitle, '' skip 1 using 1:%d with lines lw 2 lc rgb '%s' title '%s'%s",
                  out_dir.c_str(), m, s, m, s, m, s, col.c_str(), m, col.c_str(), res.curves[a].name.c_str(),
                  a + 1 < algorithms.size() ? ", \\\n  " : "\n");
    script += buf;
  }
  if (!run_gnuplot(out_dir + "/fig3.gp", script)) std::fprintf(stderr, "warning: gnuplot failed for fig3\n");
  return res;
}

namespace {
double window_mean(const std::vector<double>& curve, int iterations, int window) {
  double sum = 0.0;
  for (int i = iterations - window; i <= iterations; ++i) sum += curve[static_cast<std::size_t>(i)];
  return sum / (window + 1);
}

void mean_std(const std::vector<double>& v, double& m, double& sd) {
  m = 0.0;
  double sq = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  for (double x : v) sq += (x - m) * (x - m);
  sd = v.size() > 1 ? std::sqrt(sq / static_cast<double>(v.size() - 1)) : 0.0;  // sample std over seeds
}
}  // namespace

Fig4Result run_fig4(const ArmConfig& c, Algorithm variant, int max_latent, int window, const std::string& out_dir,
                    const std::vector<Algorithm>& baselines, int min_latent) {
  if (!c.make_task) throw std::invalid_argument("fig4: no task (ArmConfig::make_task)");
  if (c.seeds < 1 || c.iterations < window || min_latent < 1 || max_latent < min_latent)
    throw std::invalid_argument("fig4: need seeds >= 1, iterations >= window, 1 <= min_latent <= max_latent");
  std::filesystem::create_directories(out_dir);
  const Eigen::MatrixXd features = make_features(c);
  const auto start = Clock::now();
  // Rows 0..sizes−1: PePPcEr at n = min_latent + row; then one row per baseline.
  const int sizes = max_latent - min_latent + 1;
  const std::size_t rows = static_cast<std::size_t>(sizes) + baselines.size();
  std::vector<std::vector<double>> averaged(rows, std::vector<double>(static_cast<std::size_t>(c.seeds)));
  std::vector<std::vector<int>> effective(rows, std::vector<int>(static_cast<std::size_t>(c.seeds)));
  std::vector<int> failures(rows, 0);
  std::mutex failures_mutex;
  const int jobs = static_cast<int>(rows) * c.seeds;
  parallel_for(jobs, c.threads, [&](int job) {
    const int row = job / c.seeds, seed = job % c.seeds;
    AlgorithmSettings s = c.algorithm;
    Algorithm a = variant;
    if (row < sizes) {
      s.latent = min_latent + row;
    } else {
      a = baselines[static_cast<std::size_t>(row - sizes)];
    }
    const OneRun r = one_run(c, a, s, features, seed);
    const std::size_t slot = static_cast<std::size_t>(row);
    averaged[slot][static_cast<std::size_t>(seed)] = window_mean(r.curve, c.iterations, window);
    effective[slot][static_cast<std::size_t>(seed)] = r.effective_latent;
    const std::lock_guard<std::mutex> lock(failures_mutex);
    failures[slot] += r.stats.update_failures;
  });
  Fig4Result res;
  res.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  std::ofstream f(out_dir + "/fig4.csv");
  f << "latent_dims,mean_sum_distance_m,std_sum_distance_m,effective_latent_mean,effective_latent_min,"
       "effective_latent_max,update_failures\n";
  for (int n = min_latent; n <= max_latent; ++n) {
    const std::size_t slot = static_cast<std::size_t>(n - min_latent);
    double m = 0.0, sd = 0.0;
    mean_std(averaged[slot], m, sd);
    Fig4Point pt{n, m, sd};
    const auto& e = effective[slot];
    pt.effective_latent_min = *std::min_element(e.begin(), e.end());
    pt.effective_latent_max = *std::max_element(e.begin(), e.end());
    for (int x : e) pt.effective_latent_mean += x;
    pt.effective_latent_mean /= static_cast<double>(e.size());
    pt.update_failures = failures[slot];
    res.points.push_back(pt);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%d,%.4f,%.4f,%.2f,%d,%d,%d\n", n, m, sd, pt.effective_latent_mean,
                  pt.effective_latent_min, pt.effective_latent_max, pt.update_failures);
    f << buf;
  }
  f.close();
  std::string extra;
  if (!baselines.empty()) {
    std::ofstream b(out_dir + "/fig4_baselines.csv");
    b << "algorithm,mean_sum_distance_m,std_sum_distance_m,update_failures\n";
    const char* colours[] = {"#1f77b4", "#17becf", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
    for (std::size_t i = 0; i < baselines.size(); ++i) {
      Fig4Baseline fb;
      fb.name = to_string(baselines[i]);
      fb.short_name = short_name(baselines[i]);
      const std::size_t slot = static_cast<std::size_t>(sizes) + i;
      mean_std(averaged[slot], fb.mean, fb.stddev);
      fb.update_failures = failures[slot];
      char buf[512];
      std::snprintf(buf, sizeof buf, "%s,%.4f,%.4f,%d\n", fb.short_name.c_str(), fb.mean, fb.stddev, fb.update_failures);
      b << buf;
      const std::string col = colours[i % 6];
      std::snprintf(buf, sizeof buf,
                    ", %.6f with lines lw 2 dt 2 lc rgb '%s' title '%s (%.3f +- %.3f)', "
                    "%.6f with lines lw 1 dt 3 lc rgb '%s' notitle, %.6f with lines lw 1 dt 3 lc rgb '%s' notitle",
                    fb.mean, col.c_str(), fb.name.c_str(), fb.mean, fb.stddev, fb.mean - fb.stddev, col.c_str(),
                    fb.mean + fb.stddev, col.c_str());
      extra += buf;
      res.baselines.push_back(fb);
    }
  }
  const std::string script = "set terminal pngcairo size 900,560 font ',11'\nset output '" + out_dir +
                             "/fig4.png'\nset datafile separator ','\nset grid\nset xrange [0.5:" +
                             std::to_string(max_latent) + ".5]\nset xtics 1\nset key top left\n"
                             "set xlabel 'latent dimensions n'\nset ylabel 'sum of distances [m], iterations " +
                             std::to_string(c.iterations - window) + "-" + std::to_string(c.iterations) +
                             "'\nset title 'Fig. 4: " + std::to_string(c.links) + "-link arm, " + to_string(variant) +
                             ", mean +- std over " + std::to_string(c.seeds) + " seeds'\n"
                             "plot '" + out_dir + "/fig4.csv' skip 1 using 1:2:3 with yerrorlines lw 2 pt 7 lc rgb '#d62728' title '" +
                             to_string(variant) + "'" + extra + "\n";
  if (!run_gnuplot(out_dir + "/fig4.gp", script)) std::fprintf(stderr, "warning: gnuplot failed for fig4\n");
  return res;
}

}  // namespace lsps::learner::experiments
