lsps_add_gtest(lsps_rt_unit_tests
  SOURCES test_rng.cpp test_finite.cpp test_features.cpp test_sampling_statistics.cpp test_executor.cpp test_joint_pass.cpp
          test_periodic_loop.cpp test_latency_stats.cpp test_config_errors.cpp
  LIBS lsps::rt lsps_test_support)
target_compile_options(lsps_rt_unit_tests PRIVATE -fno-exceptions -fno-rtti)

# Threaded tests: the lock-free channels under stress, and the zero-allocation proof with a
# learner thread feeding the RT thread. They also run under the tsan preset.
lsps_add_gtest(lsps_rt_thread_tests
  SOURCES test_channels_stress.cpp test_no_allocation.cpp
  LIBS lsps::rt lsps::alloc_probe lsps_test_support Threads::Threads
  LABELS tsan)
add_dependencies(lsps_tsan_tests lsps_rt_thread_tests)
