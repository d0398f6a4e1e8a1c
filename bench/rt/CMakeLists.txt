add_executable(lsps_bench_tick bench_tick.cpp)
target_link_libraries(lsps_bench_tick PRIVATE lsps::rt benchmark::benchmark lsps_warnings)

# Wake-up latency of our loop at 1 kHz beside cyclictest on the same machine (run by hand: it
# takes minutes and wants root for SCHED_FIFO). See bench/README.md.
add_executable(lsps_bench_latency bench_latency.cpp)
target_link_libraries(lsps_bench_latency PRIVATE lsps::rt lsps_warnings Threads::Threads)
