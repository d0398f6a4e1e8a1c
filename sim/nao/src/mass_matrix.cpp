#include "mass_matrix.hpp"

namespace lsps::sim::detail {

using SimTK::MobilizedBodyIndex;
using SimTK::SpatialVec;
using SimTK::Vec3;

MassMatrixTree mass_matrix_tree(const SimTK::SimbodyMatterSubsystem& matter,
                                const SimTK::State& state) {
  MassMatrixTree tree;
  std::vector<int> position_of(static_cast<std::size_t>(matter.getNumBodies()), -1);
  for (MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
    const SimTK::MobilizedBody& mb = matter.getMobilizedBody(b);
    MassMatrixTree::Body body;
    body.index = b;
    const MobilizedBodyIndex parent = mb.getParentMobilizedBody().getMobilizedBodyIndex();
    body.parent = position_of[static_cast<std::size_t>(static_cast<int>(parent))];
    body.u0 = static_cast<int>(mb.getFirstUIndex(state));
    body.nu = mb.getNumU(state);
    position_of[static_cast<std::size_t>(static_cast<int>(b))] = static_cast<int>(tree.bodies.size());
    tree.bodies.push_back(body);
    tree.nu += body.nu;
  }
  return tree;
}

namespace {

double dot(const SpatialVec& a, const SpatialVec& b) { return SimTK::dot(a[0], b[0]) + SimTK::dot(a[1], b[1]); }

}  // namespace

void calc_mass_matrix(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                      const MassMatrixTree& tree, MassMatrixWorkspace& work, ImplicitMatrix& mass) {
  // Composite inertia R_i of body i and everything outboard, about B_i's origin, in ground.
  matter.calcCompositeBodyInertias(state, work.composite);
  work.h_columns.resize(static_cast<std::size_t>(tree.nu));
  work.origins.resize(tree.bodies.size());
  for (std::size_t i = 0; i < tree.bodies.size(); ++i) {
    const MassMatrixTree::Body& b = tree.bodies[i];
    const SimTK::MobilizedBody& mb = matter.getMobilizedBody(b.index);
    work.origins[i] = mb.getBodyOriginLocation(state);
    for (int k = 0; k < b.nu; ++k)
      work.h_columns[static_cast<std::size_t>(b.u0 + k)] = mb.getHCol(state, SimTK::MobilizerUIndex(k));
  }
  mass.setZero(tree.nu, tree.nu);  // bodies on different branches do not couple
  for (std::size_t i = 0; i < tree.bodies.size(); ++i) {
    const MassMatrixTree::Body& b = tree.bodies[i];
    const SimTK::SpatialInertia& R = work.composite[b.index];
    const Vec3& origin_i = work.origins[i];
    for (int k = 0; k < b.nu; ++k) {
      const int row = b.u0 + k;
      // F = R_i H_ik: the spatial force (moment about B_i's origin; force) that a unit rate of
      // mobility k needs to move the composite body; M_jk = H_jᵀ F for i's mobilities and, F
      // shifted to each ancestor's origin, for every ancestor's mobilities.
      SpatialVec force = R * work.h_columns[static_cast<std::size_t>(row)];
      for (int l = 0; l < b.nu; ++l)
        mass(b.u0 + l, row) = dot(work.h_columns[static_cast<std::size_t>(b.u0 + l)], force);
      Vec3 at = origin_i;
      for (int p = b.parent; p >= 0; p = tree.bodies[static_cast<std::size_t>(p)].parent) {
        const MassMatrixTree::Body& a = tree.bodies[static_cast<std::size_t>(p)];
        const Vec3& origin_a = work.origins[static_cast<std::size_t>(p)];
        force[0] += (at - origin_a) % force[1];  // moment about the ancestor's origin
        at = origin_a;
        for (int l = 0; l < a.nu; ++l) {
          const double m = dot(work.h_columns[static_cast<std::size_t>(a.u0 + l)], force);
          mass(a.u0 + l, row) = m;
          mass(row, a.u0 + l) = m;
        }
      }
    }
  }
}

}  // namespace lsps::sim::detail
