// The parts of the lsps Python module (_lsps): each bind_* adds one area's classes and functions.
// Conventions of every part: arrays in and out are NumPy float64 in lsps's own orientation
// (Θ is D × P, Φ is P × T, actions D × T); an input of the wrong shape or type is a TypeError or a
// ValueError that names the argument; a C++ error becomes the lsps exception of its kind (below),
// carrying the C++ message; calls that take long (update, reading a log, training) release the GIL.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

namespace lsps::python {

namespace py = pybind11;

// lsps.Error (RuntimeError) and its kinds, registered by bind_errors (first).
struct Errors {
  py::object error, settings_error, format_error, learner_error, run_error;
};
const Errors& errors();

void bind_errors(py::module_& m);
void bind_settings(py::module_& m);
void bind_learners(py::module_& m);
void bind_tasks(py::module_& m);
void bind_store(py::module_& m);
void bind_train(py::module_& m);
void bind_sweeps(py::module_& m);

// Raises lsps.<kind>(message).
[[noreturn]] void raise(const py::object& kind, const std::string& message);

}  // namespace lsps::python
