#include "lsps/sim/planar_arm.hpp"

#include <algorithm>
#include <cstddef>
#include <stdexcept>

#include "sincos_many.hpp"

namespace lsps::sim {
namespace {

// Tip of every column of q (links × cols, relative angles): x_t = l Σ_j cos(θ_jt), y_t likewise,
// θ_jt = Σ_{i≤j} q_it. The absolute angles of as many whole columns as fit go through a fixed
// buffer, so that sincos_many sees long runs without an allocation; the sums run in j order, as a
// plain loop over the links adds them. An arm of more links than the buffer holds goes a column at
// a time in pieces. x_m, y_m: column t's tip at x_m[t · stride], y_m[t · stride].
void tips(const Eigen::Ref<const Eigen::MatrixXd>& q_rad, Eigen::Index links, double link_m, double* x_m,
          double* y_m, Eigen::Index stride) {
  constexpr Eigen::Index kChunk = 256;
  double angle_rad[kChunk], sin_angle[kChunk], cos_angle[kChunk];
  const Eigen::Index cols = q_rad.cols();
  const Eigen::Index cols_per_chunk = std::max<Eigen::Index>(1, kChunk / links);
  for (Eigen::Index t0 = 0; t0 < cols; t0 += cols_per_chunk) {
    const Eigen::Index block = std::min(cols_per_chunk, cols - t0);
    if (links <= kChunk) {
      for (Eigen::Index b = 0; b < block; ++b) {
        const double* q = q_rad.data() + (t0 + b) * q_rad.outerStride();
        double* a = angle_rad + b * links;
        double running_rad = 0.0;
        for (Eigen::Index j = 0; j < links; ++j) a[j] = running_rad += q[j];
      }
      detail::sincos_many(angle_rad, sin_angle, cos_angle, static_cast<std::size_t>(block * links));
      for (Eigen::Index b = 0; b < block; ++b) {
        const double* c = cos_angle + b * links;
        const double* s = sin_angle + b * links;
        double x = 0.0, y = 0.0;
        for (Eigen::Index j = 0; j < links; ++j) {
          x += link_m * c[j];
          y += link_m * s[j];
        }
        x_m[(t0 + b) * stride] = x;
        y_m[(t0 + b) * stride] = y;
      }
      continue;
    }
    double running_rad = 0.0, x = 0.0, y = 0.0;  // block == 1: one long column in pieces
    for (Eigen::Index j0 = 0; j0 < links; j0 += kChunk) {
      const Eigen::Index piece = std::min(kChunk, links - j0);
      for (Eigen::Index j = 0; j < piece; ++j) angle_rad[j] = running_rad += q_rad(j0 + j, t0);
      detail::sincos_many(angle_rad, sin_angle, cos_angle, static_cast<std::size_t>(piece));
      for (Eigen::Index j = 0; j < piece; ++j) {
        x += link_m * cos_angle[j];
        y += link_m * sin_angle[j];
      }
    }
    x_m[t0 * stride] = x;
    y_m[t0 * stride] = y;
  }
}

}  // namespace

PlanarArm::PlanarArm(int joints) : joints_(joints), link_length_m_(joints > 0 ? 1.0 / joints : 0.0) {
  if (joints < 1) throw std::invalid_argument("PlanarArm: need at least one joint");
}

Eigen::Vector2d PlanarArm::end_effector_m(const Eigen::Ref<const Eigen::VectorXd>& q_rad) const {
  const Eigen::Index links = std::min<Eigen::Index>(q_rad.size(), joints_);
  Eigen::Vector2d tip_m = Eigen::Vector2d::Zero();
  if (links > 0) tips(Eigen::Map<const Eigen::MatrixXd>(q_rad.data(), links, 1), links, link_length_m_, &tip_m(0), &tip_m(1), 2);
  return tip_m;
}

void PlanarArm::end_effectors_m(const Eigen::Ref<const Eigen::MatrixXd>& q_rad,
                                Eigen::Ref<Eigen::MatrixXd> tips_m) const {
  if (q_rad.rows() != joints_ || tips_m.rows() != 2 || tips_m.cols() != q_rad.cols())
    throw std::invalid_argument("PlanarArm::end_effectors_m: q must be joints x T, tips 2 x T");
  if (tips_m.cols() > 0) tips(q_rad, joints_, link_length_m_, &tips_m(0, 0), &tips_m(1, 0), tips_m.outerStride());
}

const char* PlanarArm::sincos_implementation() { return detail::sincos_many_implementation(); }

}  // namespace lsps::sim
