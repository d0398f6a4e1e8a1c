// lsps's Python exceptions and the translation of the C++ ones into them. Each carries the C++
// message unchanged, so a Python user reads what the lsps command would print.
#include <stdexcept>

#include "bindings.hpp"
#include "lsps/apps/settings.hpp"
#include "lsps/apps/train.hpp"
#include "lsps/learner/store/policy_file.hpp"
#include "lsps/run/error.hpp"

namespace lsps::python {
namespace {
Errors g_errors;  // filled once at import (module objects live as long as the interpreter)
}

const Errors& errors() { return g_errors; }

void raise(const py::object& kind, const std::string& message) {
  PyErr_SetString(kind.ptr(), message.c_str());
  throw py::error_already_set();
}

void bind_errors(py::module_& m) {
  auto make = [&m](const char* name, PyObject* base, const char* doc) {
    py::object type = py::reinterpret_steal<py::object>(
        PyErr_NewExceptionWithDoc((std::string("lsps.") + name).c_str(), doc, base, nullptr));
    if (!type) throw py::error_already_set();
    m.attr(name) = type;
    return type;
  };
  g_errors.error = make("Error", PyExc_RuntimeError, "Base of every lsps error.");
  py::tuple value_bases = py::make_tuple(g_errors.error, py::handle(PyExc_ValueError));
  g_errors.settings_error = make("SettingsError", value_bases.ptr(),
                                 "A setting is unknown, of the wrong type or out of range (the message "
                                 "names the key and, for a file, the line).");
  g_errors.format_error = make("FormatError", value_bases.ptr(),
                               "A run-folder file (policy file, rollout log) is damaged, of another "
                               "format, or does not fit the task.");
  g_errors.learner_error = make("LearnerError", g_errors.error.ptr(),
                                "A learner refused its input (sizes, non-finite values, a singular "
                                "system); its policy is unchanged.");
  g_errors.run_error = make("RunError", g_errors.error.ptr(),
                            "A training run could not start or stopped (backend, I/O, a stop "
                            "request); its run folder stays resumable. .exit_code is the lsps command's.");

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const apps::SettingsError& e) {
      PyErr_SetString(g_errors.settings_error.ptr(), e.what());
    } catch (const learner::store::PolicyFileError& e) {
      PyErr_SetString(g_errors.format_error.ptr(), e.what());
    } catch (const apps::CommandError& e) {
      py::object err = g_errors.run_error(e.what());
      err.attr("exit_code") = e.exit_code;
      PyErr_SetObject(g_errors.run_error.ptr(), err.ptr());
    } catch (const run::RunError& e) {
      PyErr_SetString(g_errors.run_error.ptr(), e.what());
    }
  });
}

}  // namespace lsps::python
