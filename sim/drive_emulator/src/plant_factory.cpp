#include "lsps/sim/drive_emulator/plant_factory.hpp"

#include <map>

#include "lsps/sim/drive_emulator/damped_inertia_plant.hpp"

namespace lsps::sim {

namespace {
std::map<std::string, PlantMaker>& registry() {
  static std::map<std::string, PlantMaker> makers{
      {"damped-inertia", [](const PlantOptions& o, std::string& error) -> std::unique_ptr<Plant> {
         if (o.joints < 1 || o.joints > hal::kMaxJoints) {
           error = "damped-inertia: joints must be in [1, 32]";
           return nullptr;
         }
         if (!(o.inertia_kg_m2 > 0.0) || !(o.damping_Nm_s_per_rad >= 0.0)) {
           error = "damped-inertia: inertia must be > 0 and damping >= 0";
           return nullptr;
         }
         DampedInertiaJoint j;
         j.inertia_kg_m2 = o.inertia_kg_m2;
         j.damping_Nm_s_per_rad = o.damping_Nm_s_per_rad;
         j.position_rad = o.initial_position_rad;
         return std::make_unique<DampedInertiaPlant>(o.joints, j);
       }}};
  return makers;
}
}  // namespace

void register_plant(const std::string& name, PlantMaker maker) { registry()[name] = std::move(maker); }

std::vector<std::string> plant_names() {
  std::vector<std::string> names;
  for (const auto& [name, maker] : registry()) names.push_back(name);
  return names;
}

std::unique_ptr<Plant> make_plant(const std::string& name, const PlantOptions& options, std::string& error) {
  const auto it = registry().find(name);
  if (it == registry().end()) {
    error = "unknown plant '" + name + "'";
    return nullptr;
  }
  return it->second(options, error);
}

}  // namespace lsps::sim
