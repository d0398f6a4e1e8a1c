# bench/learner: update costs (Google Benchmark) and CMA-ES evaluation counts (compare with
# cmaes_reference.py, which runs Debian's python3-cmaes on the same functions).
add_executable(lsps_bench_learner bench_learner.cpp)
target_link_libraries(lsps_bench_learner PRIVATE lsps::learner benchmark::benchmark lsps_warnings)
add_executable(lsps_cmaes_counts cmaes_counts.cpp)
target_link_libraries(lsps_cmaes_counts PRIVATE lsps::learner lsps_warnings)
