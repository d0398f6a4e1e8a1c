# Cross build for a 64-bit Arm robot computer (Debian g++-aarch64-linux-gnu). The test programs run
# on the build machine through qemu-user, from ctest (CMAKE_CROSSCOMPILING_EMULATOR), so the same
# GoogleTest suites prove rt/, hal/ and learner/ on aarch64. Use with
#   cmake -S . -B build/aarch64 -DCMAKE_TOOLCHAIN_FILE=toolchain/aarch64-linux-gnu.cmake \
#         -DLSPS_BUILD_APPS=OFF -DLSPS_BUILD_BENCH=OFF
# (toolchain/test-aarch64.sh does exactly this).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Libraries and headers of the target come from the cross compiler's sysroot; build tools from the host.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# -L: where qemu finds the target's dynamic loader and shared libraries (libstdc++, libc).
set(CMAKE_CROSSCOMPILING_EMULATOR "qemu-aarch64-static;-L;/usr/aarch64-linux-gnu")

# Eigen is header-only and architecture-independent, so the host's copy serves the target; it lives
# outside the find root, hence the explicit package directory.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen's CMake package (host copy, header-only)")

# CLI11 (sim/drive_emulator's command line) is header-only too.
set(CLI11_DIR /usr/share/cmake/CLI11 CACHE PATH "CLI11's CMake package (host copy, header-only)")
set(nlohmann_json_DIR /usr/share/cmake/nlohmann_json CACHE PATH "nlohmann_json's CMake package (host copy, header-only; lsps::run writes summary.json)")

# sim/nao needs Simbody, which has no arm64 package here; sim/arm and sim/drive_emulator (which the
# hal and learner tests use) are plain C++ and cross-build.
set(LSPS_BUILD_SIM_NAO OFF CACHE BOOL "Build sim/nao (needs Simbody)")

# There is no arm64 libgtest: build GoogleTest from Debian's sources with the cross compiler.
set(LSPS_GTEST_FROM_SOURCE ON CACHE BOOL "Build GoogleTest from /usr/src/googletest")
