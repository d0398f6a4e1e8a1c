# learner/: the non-real-time learning algorithms (PePPcEr, PoWER, CMA-ES), the episode schedule
# (LearningSession) and, in store/, the run-folder files. May include rt/ only.
add_library(lsps_learner STATIC
  src/weighting.cpp
  src/em_steps.cpp
  src/ard.cpp
  src/reward_weighted.cpp
  src/peppcer.cpp
  src/power.cpp
  src/ppca.cpp
  src/blas_products.cpp
  src/cmaes.cpp
  src/cmaes_learner.cpp
  src/logged_episode.cpp
  src/learning_session.cpp)
add_library(lsps::learner ALIAS lsps_learner)
set_target_properties(lsps_learner PROPERTIES EXPORT_NAME learner)
target_include_directories(lsps_learner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lsps_learner PUBLIC lsps::rt Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:lsps_warnings>)
target_compile_features(lsps_learner PUBLIC cxx_std_17)
# CMA-ES's eigendecomposition through LAPACK and its large products through BLAS (Debian:
# liblapacke-dev, with libopenblas0-pthread as the LAPACK and BLAS behind them), where the build has
# them; Eigen's solver and products otherwise (the cross builds).
option(LSPS_USE_LAPACKE "CMA-ES eigendecomposition with LAPACK's dsyevd (LAPACKE)" ON)
if(LSPS_USE_LAPACKE AND NOT CMAKE_CROSSCOMPILING)
  find_path(LSPS_LAPACKE_INCLUDE lapacke.h)
  find_library(LSPS_LAPACKE_LIBRARY lapacke)
  find_library(LSPS_LAPACK_LIBRARY lapack)
  find_library(LSPS_BLAS_LIBRARY blas)
  if(LSPS_LAPACKE_INCLUDE AND LSPS_LAPACKE_LIBRARY AND LSPS_LAPACK_LIBRARY AND LSPS_BLAS_LIBRARY)
    # Plain library names (not paths), so that the installed package's targets name them too.
    target_link_libraries(lsps_learner PRIVATE lapacke lapack blas ${CMAKE_DL_LIBS})
    target_compile_definitions(lsps_learner PRIVATE LSPS_HAVE_LAPACKE=1)
  else()
    message(STATUS "lsps: no LAPACKE: CMA-ES uses Eigen's eigensolver")
  endif()
endif()

install(TARGETS lsps_learner EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(store)
add_subdirectory(experiments)
