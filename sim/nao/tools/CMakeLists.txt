# lsps-filmstrip: the NAO motion as a PNG filmstrip (visualizer under Xvfb, or headless).
find_package(CLI11 REQUIRED)
add_executable(lsps-filmstrip lsps_filmstrip.cpp)
target_link_libraries(lsps-filmstrip PRIVATE lsps::sim CLI11::CLI11 $<BUILD_INTERFACE:lsps_warnings>)
install(TARGETS lsps-filmstrip RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
