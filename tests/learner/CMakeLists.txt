# tests/learner: the learning algorithms against independent references, the arm, the experiments.
lsps_add_gtest(lsps_learner_tests
  SOURCES test_em_steps.cpp test_ard.cpp test_weighting.cpp test_learners.cpp test_cmaes.cpp test_power.cpp test_planar_arm.cpp
  LIBS lsps::learner lsps::sim_arm
  LABELS learner
  TIMEOUT 120)
if(TARGET lsps_experiments)
  lsps_add_gtest(lsps_experiments_tests
    SOURCES test_experiments.cpp
    LIBS lsps_experiments lsps::sim_arm
    LABELS learner
    TIMEOUT 120)
  # The circle task's wiring (apps/include/lsps/apps/circle_task.hpp), header-only.
  target_include_directories(lsps_experiments_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps/include)
endif()
add_subdirectory(store)
