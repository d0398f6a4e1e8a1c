# tests/apps: the command's settings, the session replay over its learners, and whole runs of the lsps
# command (threads, kill -9 and resume, bad input and exit codes).
lsps_add_gtest(lsps_apps_unit_tests
  SOURCES test_settings.cpp test_session.cpp test_summary.cpp test_sweep.cpp test_episode_wire.cpp
  LIBS lsps_apps)

lsps_add_gtest(lsps_apps_run_tests
  SOURCES test_train.cpp test_kill_resume.cpp test_faults.cpp
  LIBS lsps_apps Threads::Threads
  LABELS tsan
  TIMEOUT 600)
target_compile_definitions(lsps_apps_run_tests PRIVATE LSPS_BINARY="$<TARGET_FILE:lsps>")
add_dependencies(lsps_apps_run_tests lsps)
add_dependencies(lsps_tsan_tests lsps_apps_run_tests)

# nao-stand on the Simbody plant (only when sim/nao is built).
if(TARGET lsps_sim_nao)
  lsps_add_gtest(lsps_apps_nao_tests SOURCES test_nao.cpp LIBS lsps_apps LABELS tsan TIMEOUT 600)
  add_dependencies(lsps_tsan_tests lsps_apps_nao_tests)
endif()

# One run over the ranks of an MPI job, for real: mpirun -n 3 --oversubscribe on localhost, in the
# dev stage (ASan + UBSan; leak checking off in the ranks: OpenMPI's own start-up allocations) and
# the release stage.
if(TARGET lsps_run_mpi)
  find_package(MPI COMPONENTS CXX REQUIRED)
  lsps_add_gtest(lsps_apps_mpi_tests SOURCES test_mpi.cpp LIBS lsps_apps
    LABELS "release;mpi" TIMEOUT 900)
  target_compile_definitions(lsps_apps_mpi_tests PRIVATE LSPS_BINARY="$<TARGET_FILE:lsps>"
    LSPS_MPIEXEC="${MPIEXEC_EXECUTABLE}" LSPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    $<$<TARGET_EXISTS:lsps_sim_nao>:LSPS_TEST_HAVE_NAO=1>)
  add_dependencies(lsps_apps_mpi_tests lsps)
  # The relay loops' Inbox against a sender frozen in the middle of a message (test_mpi.cpp runs it).
  add_executable(lsps_mpi_inbox_stall mpi_inbox_stall.cpp)
  target_include_directories(lsps_mpi_inbox_stall PRIVATE ${PROJECT_SOURCE_DIR}/run/mpi/src)
  target_link_libraries(lsps_mpi_inbox_stall PRIVATE lsps::run MPI::MPI_CXX lsps_warnings)
  target_compile_definitions(lsps_apps_mpi_tests PRIVATE LSPS_INBOX_STALL="$<TARGET_FILE:lsps_mpi_inbox_stall>")
  add_dependencies(lsps_apps_mpi_tests lsps_mpi_inbox_stall)
endif()
