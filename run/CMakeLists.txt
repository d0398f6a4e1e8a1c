# run/: one learning run over any hal::JointBus + hal::ControlTask + learner (lsps::run): the RT
# thread, the learner thread, the run folder, the summary; and the step-wise form for a host's own
# threads. May include rt/, hal/, learner/ (and learner/store); never sim/.
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
add_library(lsps_run STATIC
  src/rig.cpp
  src/run.cpp
  src/train.cpp
  src/play.cpp
  src/rt_thread.cpp
  src/rt_supervisor.cpp
  src/rollout_worker.cpp
  src/episode_wire.cpp
  src/summary.cpp
  src/progress.cpp)
add_library(lsps::run ALIAS lsps_run)
set_target_properties(lsps_run PROPERTIES EXPORT_NAME run)
target_include_directories(lsps_run PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The allocation probe is linked so that every run proves (summary.json: rt_heap_allocations) that
# its RT thread did not allocate; it only counts while armed, on the RT thread.
target_link_libraries(lsps_run PUBLIC lsps::hal lsps::learner lsps::store lsps::alloc_probe Threads::Threads
  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:lsps_warnings>)
target_compile_features(lsps_run PUBLIC cxx_std_17)

install(TARGETS lsps_run EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# sweep.hpp and report.hpp belong to lsps::sweep, which the lsps command uses and which is not
# installed (it needs toml++'s compiled library): a control stack links one run, lsps::run.
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  PATTERN "sweep.hpp" EXCLUDE PATTERN "report.hpp" EXCLUDE)

# Many runs: a sweep manifest expanded into deterministic runs, and the report that merges their
# folders (sweep.hpp, report.hpp). Its own target because it reads TOML (Debian's toml++ is a
# compiled library, which the cross sysroots do not have); the one-run library does not need it.
find_package(tomlplusplus QUIET)
if(TARGET tomlplusplus::tomlplusplus)
  add_library(lsps_sweep STATIC src/sweep.cpp src/report.cpp)
  add_library(lsps::sweep ALIAS lsps_sweep)
  target_link_libraries(lsps_sweep PUBLIC lsps::run lsps::store
    PRIVATE tomlplusplus::tomlplusplus $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:lsps_warnings>)
else()
  message(STATUS "lsps: lsps::sweep not built (no toml++)")
endif()

# One run over the ranks of an MPI job (run/mpi: rank 0 the learner, the others rollout workers).
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(mpi)
endif()
