// CSV loading for the NAO reference tables. Not on any real-time path: exceptions are the error
// channel here (a broken data folder must stop model construction with a clear message).
#include "lsps/sim/nao_data.hpp"

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <sys/stat.h>

#ifndef LSPS_NAO_DATA_DIR
#define LSPS_NAO_DATA_DIR ""
#endif
#ifndef LSPS_NAO_INSTALLED_DATA_DIR
#define LSPS_NAO_INSTALLED_DATA_DIR ""
#endif

namespace lsps::sim {
namespace {

// Splits one CSV line, honouring double-quoted fields (the notes columns contain commas).
std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(field);
      field.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

struct CsvTable {
  std::string path;
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> line_numbers;

  const std::string& cell(std::size_t row, const std::string& name) const {
    const auto it = column.find(name);
    if (it == column.end()) throw std::runtime_error(path + ": missing column '" + name + "'");
    if (it->second >= rows[row].size())
      throw std::runtime_error(path + ":" + std::to_string(line_numbers[row]) + ": too few fields");
    return rows[row][it->second];
  }
  double number(std::size_t row, const std::string& name) const {
    const std::string& text = cell(row, name);
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end == text.c_str() || *end != '\0')
      throw std::runtime_error(path + ":" + std::to_string(line_numbers[row]) + ": column '" + name +
                               "' is not a number: '" + text + "'");
    return value;
  }
};

CsvTable read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open NAO reference table " + path);
  CsvTable table;
  table.path = path;
  std::string line;
  int line_number = 0;
  bool header = true;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line == "\r") continue;
    auto fields = split_csv_line(line);
    if (header) {
      for (std::size_t i = 0; i < fields.size(); ++i) table.column[fields[i]] = i;
      header = false;
    } else {
      table.rows.push_back(std::move(fields));
      table.line_numbers.push_back(line_number);
    }
  }
  if (header) throw std::runtime_error(path + ": empty file");
  return table;
}

bool is_dir_with_tables(const std::string& dir) {
  struct stat info {};
  return !dir.empty() && ::stat((dir + "/nao_h25_joints.csv").c_str(), &info) == 0;
}

}  // namespace

const NaoJointRow& NaoReferenceData::joint(const std::string& name) const {
  for (const auto& j : joints)
    if (j.name == name) return j;
  throw std::out_of_range("NAO joint not in the table: " + name);
}

const NaoLinkRow& NaoReferenceData::link(const std::string& name) const {
  for (const auto& l : links)
    if (l.name == name) return l;
  throw std::out_of_range("NAO link not in the table: " + name);
}

const NaoFootPoint& NaoReferenceData::foot_point(char side, const std::string& point) const {
  for (const auto& p : foot_points)
    if (p.side == side && p.point == point) return p;
  throw std::out_of_range(std::string("NAO foot point not in the table: ") + side + " " + point);
}

std::string default_nao_data_dir() {
  if (const char* env = std::getenv("LSPS_NAO_DATA_DIR"); env != nullptr && is_dir_with_tables(env))
    return env;
  if (is_dir_with_tables(LSPS_NAO_INSTALLED_DATA_DIR)) return LSPS_NAO_INSTALLED_DATA_DIR;
  return LSPS_NAO_DATA_DIR;
}

NaoReferenceData load_nao_reference(const std::string& dir, bool v6_head) {
  NaoReferenceData data;

  const CsvTable joints = read_csv(dir + "/nao_h25_joints.csv");
  for (std::size_t r = 0; r < joints.rows.size(); ++r) {
    NaoJointRow j;
    j.name = joints.cell(r, "joint_name");
    j.parent_link = joints.cell(r, "parent_link");
    j.child_link = joints.cell(r, "child_link");
    j.origin_m = {joints.number(r, "origin_x_m"), joints.number(r, "origin_y_m"),
                  joints.number(r, "origin_z_m")};
    j.axis = {joints.number(r, "axis_x"), joints.number(r, "axis_y"), joints.number(r, "axis_z")};
    j.lower_rad = joints.number(r, "lower_rad");
    j.upper_rad = joints.number(r, "upper_rad");
    j.max_velocity_rad_s = joints.number(r, "max_velocity_rad_s");
    j.max_torque_Nm = joints.number(r, "max_torque_Nm");
    if (!(j.lower_rad < j.upper_rad) || !(j.max_torque_Nm > 0.0))
      throw std::runtime_error(joints.path + ": joint " + j.name + " has bad limits");
    data.joints.push_back(std::move(j));
  }
  if (data.joints.size() != 26)
    throw std::runtime_error(joints.path + ": expected 26 joint rows, found " +
                             std::to_string(data.joints.size()));

  const CsvTable links = read_csv(dir + (v6_head ? "/nao_h25_links_v6.csv" : "/nao_h25_links.csv"));
  for (std::size_t r = 0; r < links.rows.size(); ++r) {
    NaoLinkRow l;
    l.name = links.cell(r, "link_name");
    l.mass_kg = links.number(r, "mass_kg");
    l.com_m = {links.number(r, "com_x_m"), links.number(r, "com_y_m"), links.number(r, "com_z_m")};
    l.inertia_kg_m2 = {links.number(r, "ixx"), links.number(r, "iyy"), links.number(r, "izz"),
                       links.number(r, "ixy"), links.number(r, "ixz"), links.number(r, "iyz")};
    l.parent_joint = links.cell(r, "parent_joint");
    if (!(l.mass_kg > 0.0)) throw std::runtime_error(links.path + ": link " + l.name + " has no mass");
    data.links.push_back(std::move(l));
  }
  if (data.links.size() != 27)
    throw std::runtime_error(links.path + ": expected 27 link rows, found " +
                             std::to_string(data.links.size()));

  const CsvTable points = read_csv(dir + "/nao_h25_foot_contact_points.csv");
  for (std::size_t r = 0; r < points.rows.size(); ++r) {
    NaoFootPoint p;
    const std::string& side = points.cell(r, "side");
    if (side != "L" && side != "R") throw std::runtime_error(points.path + ": bad side " + side);
    p.side = side[0];
    p.point = points.cell(r, "point");
    p.position_m = {points.number(r, "x_m"), points.number(r, "y_m"), points.number(r, "z_m")};
    data.foot_points.push_back(std::move(p));
  }
  return data;
}

}  // namespace lsps::sim
