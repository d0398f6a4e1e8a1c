# hal/: the joint bus (JointBus interface), the SocketCAN transport, the MIT-mode codec, the bus log.
add_library(lsps_hal
  src/joint_bus.cpp
  src/control_step.cpp
  src/can/mit_protocol.cpp
  src/can/mit_codec.cpp
  src/can/error_frame.cpp
  src/can/frame_socket.cpp
  src/can/socketcan_bus.cpp
  src/can/mit_joint_bus.cpp
  src/can/candump_log.cpp)
add_library(lsps::hal ALIAS lsps_hal)
target_include_directories(lsps_hal PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
set_target_properties(lsps_hal PROPERTIES EXPORT_NAME hal)
target_link_libraries(lsps_hal PUBLIC lsps::rt Threads::Threads
  PRIVATE $<BUILD_INTERFACE:lsps_warnings>)
# RT-path code: no exceptions. RTTI stays on (unlike rt/): hal's interfaces (JointBus, JointCodec,
# FrameTransport, FrameTap) are implemented and used by code built with RTTI, and UBSan's vptr check
# in those callers needs the typeinfo of our classes.
target_compile_options(lsps_hal PRIVATE -fno-exceptions)
target_compile_features(lsps_hal PUBLIC cxx_std_17)

install(TARGETS lsps_hal EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/lsps/hal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lsps)
