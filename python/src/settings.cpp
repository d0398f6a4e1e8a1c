// lsps.Settings: the lsps command's settings (apps::Settings), so that a learner or a run built
// from Python is the one `lsps train --config F --set K=V` builds: same keys, same defaults, same
// checks, same messages.
#include <toml++/toml.h>

#include "bindings.hpp"
#include "lsps/apps/settings.hpp"
#include "settings_value.hpp"

namespace lsps::python {
namespace {

// A Python value as the text of a "--set key=value" override.
std::string override_text(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::float_>(v)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v.cast<double>());
    return buf;
  }
  return py::str(v).cast<std::string>();
}

py::object toml_to_python(const toml::node& n) {
  if (auto b = n.as_boolean()) return py::bool_(b->get());
  if (auto i = n.as_integer()) return py::int_(i->get());
  if (auto f = n.as_floating_point()) return py::float_(f->get());
  if (auto s = n.as_string()) return py::str(s->get());
  return py::none();
}

}  // namespace

py::object settings_value(const apps::Settings& s, const std::string& key) {
  const toml::table t = toml::parse(apps::to_toml(s));
  const toml::node_view<const toml::node> v = t.at_path(key);
  if (!v || v.is_table()) raise(errors().settings_error, "unknown setting '" + key + "' (lsps.Settings.keys() lists them)");
  return toml_to_python(*v.node());
}

void bind_settings(py::module_& m) {
  py::class_<apps::Settings>(m, "Settings",
                             "Every setting of a run (the lsps command's: `lsps settings` lists them), with "
                             "the defaults. Keys are 'section.name', e.g. 'run.algorithm', 'policy.latent'.")
      .def(py::init<>(), "The defaults.")
      .def_static(
          "load",
          [](const std::string& path, const std::vector<std::string>& overrides) {
            apps::Settings s = apps::load_settings_file(path);
            for (const std::string& o : overrides) apps::apply_override(s, o);
            return s;
          },
          py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
          "Reads a TOML settings file (e.g. apps/configs/nao-stand.toml) over the defaults, then applies "
          "'key=value' overrides. Raises lsps.SettingsError naming the file, line and key.")
      .def_static(
          "parse",
          [](const std::string& text, const std::string& origin) { return apps::parse_settings(text, origin); },
          py::arg("text"), py::arg("origin") = "<string>",
          "Parses TOML text (as in a run folder's settings.toml) over the defaults.")
      .def(
          "set",
          [](apps::Settings& s, const std::string& key, const py::object& value) {
            apps::apply_override(s, value.is_none() ? key : key + "=" + override_text(value));
            return &s;
          },
          py::arg("key"), py::arg("value") = py::none(), py::return_value_policy::reference,
          "Sets one setting: set('learner.transform', 'rank') or set('learner.transform=rank'). Returns "
          "the settings (calls chain). Raises lsps.SettingsError on an unknown key or a malformed value.")
      .def(
          "__setitem__",
          [](apps::Settings& s, const std::string& key, const py::object& value) {
            apps::apply_override(s, key + "=" + override_text(value));
          },
          "settings['policy.latent'] = 3")
      .def("__getitem__", &settings_value, "settings['policy.latent'] -> 5")
      .def("get", &settings_value, py::arg("key"), "The value of one setting (bool, int, float or str).")
      .def("validate", [](const apps::Settings& s) { apps::validate(s); },
           "Range and choice checks across all settings (as `lsps train` makes them). Raises "
           "lsps.SettingsError.")
      .def("to_toml", [](const apps::Settings& s) { return apps::to_toml(s); },
           "Every setting as TOML (what a run writes as settings.toml; parse() reads it back exactly).")
      .def_static("keys", &apps::setting_keys, "Every key with its documentation, in order: [(key, doc), ...].")
      .def("copy", [](const apps::Settings& s) { return s; }, "An independent copy.")
      .def("__repr__", [](const apps::Settings& s) {
        return "<lsps.Settings " + s.run.task + " " + s.run.algorithm + " seed " + std::to_string(s.run.seed) + ">";
      });
}

}  // namespace lsps::python
