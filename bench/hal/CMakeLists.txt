if(TARGET lsps_drive_emulator)
  add_executable(lsps_bench_hal bench_hal.cpp)
  target_link_libraries(lsps_bench_hal PRIVATE lsps::hal lsps::drive_emulator benchmark::benchmark
    benchmark::benchmark_main lsps_warnings)
endif()
