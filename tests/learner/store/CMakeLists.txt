# tests/learner/store: each run-folder file type (atomic writes, CRC-32, policy files, the rollout log).
lsps_add_gtest(lsps_store_tests
  SOURCES test_files.cpp
  LIBS lsps::store
  LABELS learner)
