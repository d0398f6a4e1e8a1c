// The plants lsps-drive-emu can run, by name. "damped-inertia" is built in; the Simbody NAO plant
// registers itself here when sim/nao lands (see README.md: "Plugging in another plant").
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lsps/sim/drive_emulator/plant.hpp"

namespace lsps::sim {

struct PlantOptions {
  int joints = 1;
  double inertia_kg_m2 = 0.01;
  double damping_Nm_s_per_rad = 0.05;
  double initial_position_rad = 0.0;
  std::string model_file;  // for plants that read a model (e.g. the NAO: its data folder)
  double dt_s = 0.001;     // the emulator's step (a plant with a fixed control period checks it)
};

using PlantMaker = std::function<std::unique_ptr<Plant>(const PlantOptions&, std::string& error)>;

// Adds a plant under `name` (call before main's parsing, e.g. from a static registrar).
void register_plant(const std::string& name, PlantMaker maker);
std::vector<std::string> plant_names();
// nullptr with `error` set for unknown names or failed construction.
std::unique_ptr<Plant> make_plant(const std::string& name, const PlantOptions& options, std::string& error);

}  // namespace lsps::sim
