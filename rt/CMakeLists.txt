# rt/: the real-time core. Depends on Eigen and the C++ standard library only; -fno-exceptions -fno-rtti.
find_package(Threads REQUIRED)

add_library(lsps_rt STATIC src/realtime.cpp)
add_library(lsps::rt ALIAS lsps_rt)
# The executor's per-joint pass for AVX2 beside the baseline one (rt/include/lsps/rt/joint_pass.hpp),
# chosen at run time: x86-64 host builds only (the cross builds and the firmware use the inline pass).
option(LSPS_RT_AVX2 "Build the executor's AVX2 per-joint pass (x86-64; used when the CPU has AVX2)" ON)
if(LSPS_RT_AVX2 AND NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$"
   AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(lsps_rt PRIVATE src/joint_pass_avx2.cpp src/cpu_features.cpp)
  # AVX2 without FMA: a fused multiply-add would round increment * previous + action differently.
  set_source_files_properties(src/joint_pass_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma")
  target_compile_definitions(lsps_rt PUBLIC LSPS_RT_AVX2_JOINT_PASS)
endif()
set_target_properties(lsps_rt PROPERTIES EXPORT_NAME rt)
target_include_directories(lsps_rt PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lsps_rt PUBLIC Eigen3::Eigen Threads::Threads PRIVATE $<BUILD_INTERFACE:lsps_warnings>)
target_compile_features(lsps_rt PUBLIC cxx_std_17)
target_compile_options(lsps_rt PRIVATE -fno-exceptions -fno-rtti)
# The executor's per-joint pass is an `omp simd` loop: -fopenmp-simd turns on only those pragmas (no
# OpenMP runtime, no threads), for us and for every target that links lsps::rt.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(lsps_rt PUBLIC $<$<COMPILE_LANGUAGE:CXX>:-fopenmp-simd>)
  target_compile_definitions(lsps_rt PUBLIC LSPS_RT_OPENMP_SIMD)
endif()

# The allocation probe: instrumentation that proves the RT thread does not allocate. Opt-in (it
# interposes malloc), so it is its own static library that only test programs and apps link.
add_library(lsps_alloc_probe STATIC alloc_probe/alloc_probe.cpp)
add_library(lsps::alloc_probe ALIAS lsps_alloc_probe)
set_target_properties(lsps_alloc_probe PROPERTIES EXPORT_NAME alloc_probe)
target_include_directories(lsps_alloc_probe PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/alloc_probe/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lsps_alloc_probe PRIVATE $<BUILD_INTERFACE:lsps_warnings>)

install(TARGETS lsps_rt lsps_alloc_probe EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ alloc_probe/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
