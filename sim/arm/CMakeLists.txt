# sim/arm: the planar arm and the circle-tracking task (pure kinematics; no Simbody).
add_library(lsps_sim_arm STATIC src/planar_arm.cpp src/sincos_many.cpp src/circle_tracking.cpp src/arm_task.cpp)
add_library(lsps::sim_arm ALIAS lsps_sim_arm)
set_target_properties(lsps_sim_arm PROPERTIES EXPORT_NAME sim_arm)
target_include_directories(lsps_sim_arm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lsps_sim_arm PUBLIC Eigen3::Eigen lsps::hal PRIVATE $<BUILD_INTERFACE:lsps_warnings>)
target_compile_features(lsps_sim_arm PUBLIC cxx_std_17)
# The kinematics' sines and cosines through SLEEF's vectorised sincos (Debian: libsleef-dev) on
# x86-64 where the build has it; std::sin and std::cos otherwise (the cross builds). src/sincos_many.hpp.
option(LSPS_USE_SLEEF "planar arm: vectorised sincos from SLEEF" ON)
if(LSPS_USE_SLEEF AND NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  find_path(LSPS_SLEEF_INCLUDE sleef.h)
  find_library(LSPS_SLEEF_LIBRARY sleef)
  if(LSPS_SLEEF_INCLUDE AND LSPS_SLEEF_LIBRARY)
    # The AVX loop in its own file: only it is compiled for AVX, and it runs only on CPUs that have it.
    target_sources(lsps_sim_arm PRIVATE src/sincos_many_avx.cpp)
    set_source_files_properties(src/sincos_many_avx.cpp PROPERTIES COMPILE_OPTIONS "-mavx")
    target_include_directories(lsps_sim_arm PRIVATE ${LSPS_SLEEF_INCLUDE})
    # A plain library name (not a path), so that the installed package's targets name it too.
    target_link_libraries(lsps_sim_arm PRIVATE sleef)
    target_compile_definitions(lsps_sim_arm PRIVATE LSPS_HAVE_SLEEF=1)
  else()
    message(STATUS "lsps: no SLEEF: the planar arm uses std::sin and std::cos")
  endif()
endif()
install(TARGETS lsps_sim_arm EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
