// The stepper's own pieces against Simbody's: the composite-rigid-body mass matrix against calcM
// (n multiplyByM passes, an independent algorithm), and the applied forces against what
// realize(Stage::Dynamics) sums over the System's Force objects.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "lsps/rt/rng.hpp"
#include "lsps/sim/nao_joints.hpp"
#include "lsps/sim/nao_plant.hpp"
#include "mass_matrix.hpp"
#include "nao_system.hpp"

namespace lsps::sim {
namespace {

using namespace SimTK;

double max_abs_difference(const detail::ImplicitMatrix& a, const Matrix& b) {
  double worst = 0.0;
  for (int r = 0; r < b.nrow(); ++r)
    for (int c = 0; c < b.ncol(); ++c) worst = std::max(worst, std::abs(a(r, c) - b(r, c)));
  return worst;
}

TEST(NaoMassMatrix, CompositeRigidBodyAgreesWithSimbodysCalcM) {
  NaoPlant plant;
  detail::NaoSystem& sys = plant.system_internals();
  State state = sys.state;
  rt::Rng rng(3);
  detail::MassMatrixWorkspace work;
  detail::ImplicitMatrix crba;
  Matrix reference;
  for (int trial = 0; trial < 20; ++trial) {
    if (trial > 0) {
      for (int i = 0; i < state.getNQ(); ++i) state.updQ()[i] += 0.5 * rng.normal();
      sys.matter.getMobilizedBody(sys.torso).setQToFitTranslation(state, Vec3(rng.normal(), rng.normal(), 0.3));
      // (Simbody reads the torso quaternion normalised, in calcM as in the composite inertias.)
    }
    sys.system.realize(state, Stage::Position);
    sys.matter.calcM(state, reference);
    detail::calc_mass_matrix(sys.matter, state, sys.mass_tree, work, crba);
    ASSERT_EQ(crba.rows(), reference.nrow());
    ASSERT_EQ(crba.cols(), reference.ncol());
    double scale = 0.0;
    for (int r = 0; r < reference.nrow(); ++r) scale = std::max(scale, std::abs(reference(r, r)));
    EXPECT_LT(max_abs_difference(crba, reference), 1e-12 * scale) << "trial " << trial;
    // Symmetric by construction, positive definite as a mass matrix must be.
    EXPECT_EQ((crba - crba.transpose()).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(crba.llt().info(), Eigen::Success);
  }
  EXPECT_EQ(sys.mass_tree.nu, state.getNU());
}

// Standing, stepping a foot, and with random velocities: servo torques (some at their clamp),
// the hip coupling, contact on either sole, gravity.
TEST(NaoStepper, AppliedForcesAreWhatSimbodysDynamicsStageSums) {
  NaoPlant plant;
  detail::NaoSystem& sys = plant.system_internals();
  rt::Rng rng(5);
  hal::JointCommand cmd = plant.hold_command(kStandInit);
  Vector mobility;
  Vector_<SpatialVec> body;
  int touching_states = 0;
  for (int trial = 0; trial < 12; ++trial) {
    for (int j = 0; j < kNaoJoints; ++j) cmd.joint[j].position_rad = kStandInit[j] + 0.3 * rng.normal();
    plant.step(cmd);
    State state = sys.state;
    for (int i = 0; i < state.getNU(); ++i) state.updU()[i] += 0.2 * rng.normal();
    sys.system.realize(state, Stage::Dynamics);
    sys.calc_applied_forces(state, mobility, body);
    const Vector& mobility_ref = sys.system.getMobilityForces(state, Stage::Dynamics);
    const Vector_<SpatialVec>& body_ref = sys.system.getRigidBodyForces(state, Stage::Dynamics);
    ASSERT_EQ(mobility.size(), mobility_ref.size());
    ASSERT_EQ(body.size(), body_ref.size());
    for (int i = 0; i < mobility.size(); ++i) EXPECT_NEAR(mobility[i], mobility_ref[i], 1e-12) << i;
    double contact_N = 0.0;
    for (int b = 0; b < body.size(); ++b)
      for (int k = 0; k < 2; ++k)
        for (int c = 0; c < 3; ++c) {
          EXPECT_NEAR(body[b][k][c], body_ref[b][k][c], 1e-12 * (1.0 + std::abs(body_ref[b][k][c])))
              << "body " << b << " part " << k << " axis " << c;
          if (k == 1 && c == 2) contact_N += body_ref[b][k][c];
        }
    // The sum of vertical forces is gravity plus contact: count the states where a sole pushes.
    if (contact_N > -5.0) ++touching_states;
  }
  EXPECT_GT(touching_states, 0);
}

}  // namespace
}  // namespace lsps::sim
