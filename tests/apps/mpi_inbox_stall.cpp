// Two ranks, run by test_mpi.cpp under mpirun: rank 1 sends rank 0 one large message and rank 0
// takes it in with the relay loops' Inbox (run/mpi/src/mailboxes.hpp).
//   mpi_inbox_stall deliver [BYTES]: rank 1 completes its send; rank 0 must get every byte, in order.
//   mpi_inbox_stall freeze [BYTES]:  rank 1 stops itself (SIGSTOP) right after MPI_Isend, with the rest of
//                            the message still to push; rank 0 must say "stalled" once the stall
//                            bound has passed, not wait for ever (a blocking MPI_Recv would).
// Rank 0 prints one line ("delivered N", "stalled after S s", or what went wrong) and exits 0 only
// on the expected outcome. In freeze mode it leaves without MPI_Finalize (which would wait for the
// stopped rank); the test kills rank 1, whose pid rank 1 prints first.
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "mailboxes.hpp"

namespace {

using lsps::run::Bytes;
using lsps::run::mpi::detail::Inbox;
using lsps::run::mpi::detail::steady_s;

constexpr int kTag = 3;
constexpr double kStallBound_s = 2.0;
constexpr double kGiveUp_s = 60.0;  // the test's own bound: far past the stall bound

Bytes pattern(std::size_t n) {
  Bytes b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<unsigned char>((i * 131u + 7u) >> 3);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const std::string mode = argc > 1 ? argv[1] : "";
  const bool freeze = mode == "freeze";
  // Far above every eager and fragment size of OpenMPI's transports: the sender's progress has to
  // push most of it after MPI_Isend returns.
  const Bytes sent = pattern(argc > 2 ? std::stoul(argv[2]) : std::size_t{8} << 20);
  if (rank == 1) {
    std::printf("rank 1 pid %d\n", static_cast<int>(::getpid()));
    std::fflush(stdout);
    MPI_Request request = MPI_REQUEST_NULL;
    MPI_Isend(sent.data(), static_cast<int>(sent.size()), MPI_BYTE, 0, kTag, MPI_COMM_WORLD, &request);
    if (freeze) ::raise(SIGSTOP);  // frozen mid-message: a hung process, a frozen host
    MPI_Wait(&request, MPI_STATUS_IGNORE);
    MPI_Finalize();
    return 0;
  }
  Inbox inbox;
  const double t0 = steady_s();
  int from = -1, tag = -1;
  Bytes got;
  for (;;) {
    const Inbox::Got g = inbox.poll(1, kStallBound_s, from, tag, got);
    const double waited_s = steady_s() - t0;
    if (g == Inbox::Got::kMessage) {
      const bool intact = from == 1 && tag == kTag && got == sent;
      std::printf("%s %zu\n", intact ? "delivered" : "damaged", got.size());
      std::fflush(stdout);
      if (freeze) ::_exit(3);  // the stopped sender cannot have finished: the test is not testing the stall
      MPI_Finalize();
      return intact ? 0 : 1;
    }
    if (g == Inbox::Got::kStalled) {
      std::printf("stalled after %.1f s (from %d, tag %d)\n", waited_s, from, tag);
      std::fflush(stdout);
      ::_exit(freeze && from == 1 && tag == kTag && waited_s >= kStallBound_s ? 0 : 4);
    }
    if (waited_s > kGiveUp_s) {
      std::printf("neither delivered nor stalled after %.0f s\n", waited_s);
      std::fflush(stdout);
      ::_exit(5);
    }
    lsps::run::mpi::detail::idle();
  }
}
