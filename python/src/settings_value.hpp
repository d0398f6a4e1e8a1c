// One setting's value as a Python object (read back through the settings' own TOML form, so every
// key apps::to_toml writes is readable without a second list of keys).
#pragma once

#include <string>

#include "bindings.hpp"
#include "lsps/apps/settings.hpp"

namespace lsps::python {
pybind11::object settings_value(const apps::Settings& s, const std::string& key);
}
