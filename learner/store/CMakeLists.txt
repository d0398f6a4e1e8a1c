# learner/store: the run folder's files (rollout log, policy files, learning curve, atomic writes,
# checksums, the folder lock and the event log). Non-RT; may include rt/ and learner/ only.
add_library(lsps_store STATIC
  src/crc32.cpp
  src/atomic_file.cpp
  src/rollout_log.cpp
  src/policy_file.cpp
  src/learning_curve.cpp
  src/gnuplot.cpp
  src/run_folder.cpp
  src/crash_point.cpp)
add_library(lsps::store ALIAS lsps_store)
set_target_properties(lsps_store PROPERTIES EXPORT_NAME store)
target_include_directories(lsps_store PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lsps_store PUBLIC lsps::learner PRIVATE $<BUILD_INTERFACE:lsps_warnings>)
target_compile_features(lsps_store PUBLIC cxx_std_17)

install(TARGETS lsps_store EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
