# run/mpi/: one run over the ranks of an MPI job (lsps::run_mpi, namespace lsps::run::mpi): rank 0
# is run::Run (learner, run folder), every other rank a run::RolloutWorker. Built when Debian's
# OpenMPI (libopenmpi-dev) is there; not installed (a control stack links lsps::run; the cross
# sysroots have no MPI).
find_package(MPI COMPONENTS CXX QUIET)
if(NOT MPI_CXX_FOUND)
  message(STATUS "lsps: lsps::run_mpi not built (no MPI)")
  return()
endif()
add_library(lsps_run_mpi STATIC src/distributed_run.cpp)
add_library(lsps::run_mpi ALIAS lsps_run_mpi)
target_include_directories(lsps_run_mpi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lsps_run_mpi PUBLIC lsps::run PRIVATE MPI::MPI_CXX $<BUILD_INTERFACE:lsps_warnings>)
