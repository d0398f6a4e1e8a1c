# sim/ benchmarks: the NAO plant's real-time factor and rollouts per minute.
if(TARGET lsps_sim_nao)
  add_executable(lsps_bench_sim_nao nao_plant_bench.cpp)
  target_link_libraries(lsps_bench_sim_nao PRIVATE lsps::sim benchmark::benchmark lsps_warnings)
endif()
