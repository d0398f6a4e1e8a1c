// The NAO H25 reference tables (sim/data/nao/*.csv) as plain structs, loaded once before a model is
// built. No Simbody here: apps and tests can read the joint table (names, limits) without it.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace lsps::sim {

// One row of nao_h25_joints.csv (URDF joint): origin in the parent link frame, axis in the
// zero-pose frame (parallel to the torso frame), limits and actuator figures.
struct NaoJointRow {
  std::string name;
  std::string parent_link;
  std::string child_link;
  std::array<double, 3> origin_m{};
  std::array<double, 3> axis{};
  double lower_rad = 0.0;
  double upper_rad = 0.0;
  double max_velocity_rad_s = 0.0;
  double max_torque_Nm = 0.0;
};

// One row of nao_h25_links.csv: mass, CoM and inertia about the CoM in the link frame.
struct NaoLinkRow {
  std::string name;
  double mass_kg = 0.0;
  std::array<double, 3> com_m{};
  // Inertia matrix elements about the CoM: xx, yy, zz, xy, xz, yz (URDF / SimTK::Inertia order).
  std::array<double, 6> inertia_kg_m2{};
  std::string parent_joint;
};

// One row of nao_h25_foot_contact_points.csv (in the foot link frame l_ankle / r_ankle).
struct NaoFootPoint {
  char side = 'L';
  std::string point;
  std::array<double, 3> position_m{};
};

struct NaoReferenceData {
  std::vector<NaoJointRow> joints;
  std::vector<NaoLinkRow> links;
  std::vector<NaoFootPoint> foot_points;

  const NaoJointRow& joint(const std::string& name) const;  // throws std::out_of_range
  const NaoLinkRow& link(const std::string& name) const;    // throws std::out_of_range
  const NaoFootPoint& foot_point(char side, const std::string& point) const;
};

// Folder of the tables: the LSPS_NAO_DATA_DIR environment variable if set, else the installed
// share/lsps/nao, else the source tree's sim/data/nao (the compiled-in default).
std::string default_nao_data_dir();

// Loads the three tables from `dir`. Throws std::runtime_error with the file and line on a missing
// file, a missing column or a malformed number; checks the row counts (26 joints, 27 links).
// v6_head: take the links from nao_h25_links_v6.csv (V6 head; every other row is the same).
NaoReferenceData load_nao_reference(const std::string& dir, bool v6_head = false);

}  // namespace lsps::sim
