// Evaluation counts of lsps::learner::Cmaes to f < 1e-8 on the 10-D sphere, ellipsoid (cond. 1e6)
// and Rosenbrock, same settings as bench/learner/cmaes_reference.py (python3-cmaes): x0 = 0.5·1
// (Rosenbrock 0), σ0 = 0.5, default λ. Usage: cmaes_counts [seeds]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

#include "../../tests/learner/functions.hpp"
#include "lsps/learner/cmaes.hpp"

int main(int argc, char** argv) {
  using namespace lsps::learner;
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 11;
  struct Fn { const char* name; std::function<double(const Eigen::VectorXd&)> f; double x0; };
  const std::vector<Fn> fns = {{"sphere", test::sphere, 0.5}, {"ellipsoid", test::ellipsoid, 0.5},
                               {"rosenbrock", test::rosenbrock, 0.0}};
  for (bool sep : {false, true})
    for (const Fn& fn : fns) {
      if (sep && std::string(fn.name) == "rosenbrock") continue;
      std::vector<long> ok;
      for (int s = 0; s < seeds; ++s) {
        CmaesOptions o;
        o.sigma0 = 0.5;
        o.separable = sep;
        Cmaes es(Eigen::VectorXd::Constant(10, fn.x0), o);
        lsps::rt::Rng rng(1000 + static_cast<std::uint64_t>(s));
        long evals = 0;
        bool hit = false;
        while (evals < 100000 && !hit) {
          const Eigen::MatrixXd x = es.ask(rng);
          Eigen::VectorXd fx(x.cols());
          for (Eigen::Index k = 0; k < x.cols() && !hit; ++k) {
            fx(k) = fn.f(x.col(k));
            ++evals;
            hit = fx(k) < 1e-8;
          }
          if (!hit && !es.tell(x, fx).ok) break;
        }
        if (hit) ok.push_back(evals);
      }
      std::sort(ok.begin(), ok.end());
      if (ok.empty()) {
        std::printf("lsps %-6s %-10s no success\n", sep ? "sep" : "full", fn.name);
        continue;
      }
      std::printf("lsps %-6s %-10s median %7ld min %7ld max %7ld success %zu/%d\n", sep ? "sep" : "full", fn.name,
                  ok[ok.size() / 2], ok.front(), ok.back(), ok.size(), seeds);
    }
  return 0;
}
