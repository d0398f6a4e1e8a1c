// The large products of CMA-ES (N × N by N × λ at N = 380) and of the EM's weighted scatter through the BLAS that LAPACK already
// brings (Debian's OpenBLAS: it picks its kernels for the CPU at run time, so the generic x86-64
// build gets AVX2/AVX-512 products: 3× Eigen's baseline-SSE2 ones here, bench/learner
// BM_CmaesGeneration). Eigen's products where the build has no LAPACKE (the cross builds). Learner
// side only (it may lock: see lapack_calls_must_take_turns in cmaes.cpp).
#pragma once

#include <Eigen/Core>

namespace lsps::learner::detail {

// c = alpha · op(a) · op(b) + beta · c, op(x) = x or xᵀ; c is resized when beta == 0.
void gemm(double alpha, const Eigen::Ref<const Eigen::MatrixXd>& a, bool transpose_a,
          const Eigen::Ref<const Eigen::MatrixXd>& b, bool transpose_b,
          double beta, Eigen::MatrixXd& c);

// The lower triangle of c = alpha · a · aᵀ + beta · c (c is n × n, zeroed first when beta == 0;
// its strict upper triangle is left as it was).
void syrk_lower(double alpha, const Eigen::Ref<const Eigen::MatrixXd>& a, double beta, Eigen::MatrixXd& c);

bool lapack_calls_must_take_turns();
void lock_lapack();
void unlock_lapack();

// Run `call` under the process-wide LAPACK/BLAS turn when the loaded OpenBLAS is its serial build.
template <class F>
void lapack_call(F&& call) {
  if (!lapack_calls_must_take_turns()) {
    call();
    return;
  }
  lock_lapack();
  call();
  unlock_lapack();
}

}  // namespace lsps::learner::detail
