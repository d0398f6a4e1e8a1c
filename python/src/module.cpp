// The native part of the lsps Python package (python/lsps/__init__.py re-exports it).
#include "bindings.hpp"

PYBIND11_MODULE(_lsps, m) {
  m.doc() =
      "Native core of lsps: latent space policy search (PePPcEr), PoWER and CMA-ES learners, the "
      "planar-arm task, run-folder files, and training runs on the simulated backends.";
  lsps::python::bind_errors(m);
  lsps::python::bind_settings(m);
  lsps::python::bind_learners(m);
  lsps::python::bind_tasks(m);
  lsps::python::bind_store(m);
  lsps::python::bind_train(m);
  lsps::python::bind_sweeps(m);
}
