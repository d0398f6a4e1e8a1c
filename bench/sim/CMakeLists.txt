# sim/ benchmarks: the NAO plant's real-time factor and rollouts per minute; the arm's kinematics.
if(TARGET lsps_sim_nao)
  add_executable(lsps_bench_sim_nao nao_plant_bench.cpp)
  target_link_libraries(lsps_bench_sim_nao PRIVATE lsps::sim benchmark::benchmark lsps_warnings)
endif()
# The planar arm's kinematics: SLEEF's batched sincos against the libm loop.
add_executable(lsps_bench_sim_arm arm_tips_bench.cpp)
target_link_libraries(lsps_bench_sim_arm PRIVATE lsps::sim_arm benchmark::benchmark lsps_warnings)
