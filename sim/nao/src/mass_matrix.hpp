// The joint-space mass matrix M(q) by the composite-rigid-body algorithm (internal; includes
// Simbody, compile with -UNDEBUG).
//
// Why not SimbodyMatterSubsystem::calcM: it forms M one column at a time with n = 30 calls of
// multiplyByM (O(n²) tree passes; 60 µs here, more than a whole 2 ms step). The composite-body
// form needs one O(n) pass for the composite inertias (Simbody's calcCompositeBodyInertias) and
// then, per mobility, a walk up its body's chain: about 6 µs for the NAO. Checked against calcM in
// tests/sim/nao_stepper_test.cpp.
#pragma once

#include <Simbody.h>

#include <vector>

#include "servo_force.hpp"  // ImplicitMatrix

namespace lsps::sim::detail {

// Model: the tree as the algorithm walks it (fixed once the topology is realised).
struct MassMatrixTree {
  struct Body {
    SimTK::MobilizedBodyIndex index;
    int parent = -1;  // position of the parent in `bodies`, -1 for a child of Ground
    int u0 = 0;       // first generalised speed
    int nu = 0;       // number of generalised speeds
  };
  std::vector<Body> bodies;  // parents before children (Simbody's body order)
  int nu = 0;
};
MassMatrixTree mass_matrix_tree(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state);

// Data: the workspace one evaluation reuses (no allocation after the first call).
struct MassMatrixWorkspace {
  SimTK::Array_<SimTK::SpatialInertia, SimTK::MobilizedBodyIndex> composite;
  std::vector<SimTK::SpatialVec> h_columns;  // H columns in ground, u order
  std::vector<SimTK::Vec3> origins;          // body origins in ground, tree order
};

// M for the state's positions (Stage::Position realised), written to the leading nu × nu block.
void calc_mass_matrix(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                      const MassMatrixTree& tree, MassMatrixWorkspace& work, ImplicitMatrix& mass);

}  // namespace lsps::sim::detail
