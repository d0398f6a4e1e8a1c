#include "blas_products.hpp"

#include <algorithm>

#if LSPS_HAVE_LAPACKE
#include <dlfcn.h>

#include <mutex>

// The Fortran BLAS entry points (every BLAS has them; Debian's OpenBLAS is the libblas.so.3 behind
// LAPACK), declared here rather than through a cblas.h that only some BLAS packages install.
extern "C" void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                       const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
                       const double* beta, double* c, const int* ldc);
extern "C" void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
                       const double* a, const int* lda, const double* beta, double* c, const int* ldc);
#endif

namespace lsps::learner {

namespace {

#if LSPS_HAVE_LAPACKE
// A threaded OpenBLAS (Debian's pthread or OpenMP variant, where one is the liblapack alternative)
// would spread one 380 × 380 decomposition over every core while the experiments already run one
// seed per core: oversubscribed, it was 40–100× slower here. One thread, once, if OpenBLAS is the
// LAPACK in use (the setting is OpenBLAS's, so it holds for the whole process).
void use_one_blas_thread() {
  static const bool done = [] {
    using SetThreads = void (*)(int);
    if (void* f = ::dlsym(RTLD_DEFAULT, "openblas_set_num_threads")) reinterpret_cast<SetThreads>(f)(1);
    return true;
  }();
  (void)done;
}

#endif

}  // namespace

namespace detail {

#if LSPS_HAVE_LAPACKE
// Whether LAPACK (and BLAS) calls must take turns. Debian's serial OpenBLAS (libopenblas0-serial)
// keeps shared work buffers without locks and is not safe for concurrent calls: two seeds of
// lsps-experiment decomposing at once on two threads gave results that changed from run to run
// (tests/learner/test_cmaes.cpp, ConcurrentRunsOnTwoThreadsGiveWhatEachGivesAlone), so with it the
// calls are serialised, and two experiment threads then wait for each other. Its pthread build
// (libopenblas0-pthread, the one scripts/packages.txt installs, told to use one thread here) locks
// its buffers, so calls from several threads may overlap; openblas_get_parallel() says which build
// is loaded (0: sequential). A LAPACK that is not OpenBLAS is taken as serial too.
bool lapack_calls_must_take_turns() {
  static const bool serial = [] {
    use_one_blas_thread();
    using GetParallel = int (*)();
    if (void* f = ::dlsym(RTLD_DEFAULT, "openblas_get_parallel")) return reinterpret_cast<GetParallel>(f)() == 0;
    return true;
  }();
  return serial;
}

std::mutex& lapack_mutex() {
  static std::mutex m;
  return m;
}
void lock_lapack() { lapack_mutex().lock(); }
void unlock_lapack() { lapack_mutex().unlock(); }
#else
bool lapack_calls_must_take_turns() { return false; }
void lock_lapack() {}
void unlock_lapack() {}
#endif

void syrk_lower(double alpha, const Eigen::Ref<const Eigen::MatrixXd>& a, double beta, Eigen::MatrixXd& c) {
  const Eigen::Index n = a.rows();
  if (beta == 0.0) c.setZero(n, n);
#if LSPS_HAVE_LAPACKE
  const Eigen::Index k = a.cols();
  if (n > 0 && k > 0) {
    const int ni = static_cast<int>(n), ki = static_cast<int>(k);
    const int lda = static_cast<int>(std::max<Eigen::Index>(1, a.outerStride()));
    const int ldc = static_cast<int>(std::max<Eigen::Index>(1, c.rows()));
    const char uplo = 'L', trans = 'N';
    lapack_call([&] { dsyrk_(&uplo, &trans, &ni, &ki, &alpha, a.data(), &lda, &beta, c.data(), &ldc); });
    return;
  }
#endif
  if (beta != 1.0) c *= beta;
  c.selfadjointView<Eigen::Lower>().rankUpdate(a, alpha);
}

void gemm(double alpha, const Eigen::Ref<const Eigen::MatrixXd>& a, bool transpose_a,
          const Eigen::Ref<const Eigen::MatrixXd>& b, bool transpose_b,
          double beta, Eigen::MatrixXd& c) {
  const Eigen::Index m = transpose_a ? a.cols() : a.rows();
  const Eigen::Index n = transpose_b ? b.rows() : b.cols();
  if (beta == 0.0) c.resize(m, n);
#if LSPS_HAVE_LAPACKE
  const Eigen::Index k = transpose_a ? a.rows() : a.cols();
  if (m > 0 && n > 0 && k > 0) {
    const int mi = static_cast<int>(m), ni = static_cast<int>(n), ki = static_cast<int>(k);
    const int lda = static_cast<int>(std::max<Eigen::Index>(1, a.outerStride()));
    const int ldb = static_cast<int>(std::max<Eigen::Index>(1, b.outerStride()));
    const int ldc = static_cast<int>(std::max<Eigen::Index>(1, c.rows()));
    const char ta = transpose_a ? 'T' : 'N', tb = transpose_b ? 'T' : 'N';
    lapack_call([&] { dgemm_(&ta, &tb, &mi, &ni, &ki, &alpha, a.data(), &lda, b.data(), &ldb, &beta, c.data(), &ldc); });
    return;
  }
#endif
  Eigen::MatrixXd product;
  if (transpose_a && transpose_b) product.noalias() = a.transpose() * b.transpose();
  else if (transpose_a) product.noalias() = a.transpose() * b;
  else if (transpose_b) product.noalias() = a * b.transpose();
  else product.noalias() = a * b;
  if (beta == 0.0) c = alpha * product;
  else c = beta * c + alpha * product;
}

}  // namespace detail

}  // namespace lsps::learner
