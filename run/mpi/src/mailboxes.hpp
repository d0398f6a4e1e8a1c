// The relay loops' mailboxes (internal to lsps::run_mpi, and its tests): sends and receives over
// MPI that never block on the peer, so that a peer that dies, hangs or freezes in the middle of a
// message costs the loop a timeout, never the run.
#pragma once

#include <mpi.h>

#include <chrono>
#include <list>
#include <optional>
#include <thread>
#include <utility>

#include "lsps/run/episode_wire.hpp"

namespace lsps::run::mpi::detail {

inline double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Nothing to do this turn. Each worker holds a queued episode besides the one running, so a pause
// here delays no tick; it only keeps the relay loops of K processes from taking the cores that the
// plants and RT loops need (on an oversubscribed host the wake-ups were what slowed the run).
inline void idle() { std::this_thread::sleep_for(std::chrono::microseconds(500)); }

// Non-blocking sends whose buffers live until MPI is done with them: a blocking send of a large
// message waits for the receiver, which may itself be sending.
class Outbox {
 public:
  void send(Bytes bytes, int to, int tag) {
    items_.emplace_back();
    Item& it = items_.back();
    it.bytes = std::move(bytes);
    it.to = to;
    MPI_Isend(it.bytes.data(), static_cast<int>(it.bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD, &it.request);
  }
  void reap() {
    for (auto it = items_.begin(); it != items_.end();) {
      int done = 0;
      MPI_Test(&it->request, &done, MPI_STATUS_IGNORE);
      it = done ? items_.erase(it) : std::next(it);
    }
  }
  // A peer given up on (silent): its sends will never complete, and nobody waits for them.
  void abandon(int to) {
    for (auto it = items_.begin(); it != items_.end();) {
      auto next = std::next(it);
      if (it->to == to) abandoned_.splice(abandoned_.end(), items_, it);
      it = next;
    }
  }
  // Waits for every send to complete, at most `timeout_s` (a peer that is gone never receives).
  bool drain(double timeout_s) {
    const double give_up = steady_s() + timeout_s;
    for (;;) {
      reap();
      if (items_.empty()) return true;
      if (steady_s() > give_up) return false;
      idle();
    }
  }

 private:
  struct Item {
    Bytes bytes;
    int to = 0;
    MPI_Request request = MPI_REQUEST_NULL;
  };
  std::list<Item> items_;
  std::list<Item> abandoned_;  // to a peer given up on: never waited for (their buffers must live on)
};

// Receives that never block on a sender. A message is matched with MPI_Improbe and received with
// MPI_Imrecv, and the loops go on while it comes in. Why: without a single-copy mechanism (CMA
// refused, as in containers that forbid ptrace) OpenMPI's shared-memory transport sends a message
// of 6 kB or more as fragments that the sender's own progress pushes, so a sender frozen after its
// MPI_Isend (SIGSTOP, a frozen host) leaves a blocking MPI_Recv waiting for ever, and the run with
// it (tests/apps/mpi_inbox_stall.cpp shows both). One receive is in progress at a time; one that
// takes longer than `stall_s` gives its sender up (its buffer lives on: MPI may still write into it).
class Inbox {
 public:
  enum class Got { kNothing, kMessage, kStalled };
  Got poll(int source, double stall_s, int& from, int& tag, Bytes& bytes) {
    if (!current_) {
      int flag = 0;
      MPI_Message matched = MPI_MESSAGE_NULL;
      MPI_Status status;
      MPI_Improbe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &matched, &status);
      if (!flag) return Got::kNothing;
      int count = 0;
      MPI_Get_count(&status, MPI_BYTE, &count);
      current_.emplace();
      current_->bytes.resize(static_cast<std::size_t>(count));
      current_->from = status.MPI_SOURCE;
      current_->tag = status.MPI_TAG;
      current_->started_s = steady_s();
      MPI_Imrecv(current_->bytes.data(), count, MPI_BYTE, &matched, &current_->request);
    }
    int done = 0;
    MPI_Test(&current_->request, &done, MPI_STATUS_IGNORE);
    from = current_->from;
    tag = current_->tag;
    if (done) {
      bytes.swap(current_->bytes);
      current_.reset();
      return Got::kMessage;
    }
    if (steady_s() - current_->started_s <= stall_s) return Got::kNothing;
    abandoned_.push_back(std::move(*current_));  // a vector's move keeps its buffer where MPI writes
    current_.reset();
    return Got::kStalled;
  }

 private:
  struct Receiving {
    Bytes bytes;
    MPI_Request request = MPI_REQUEST_NULL;
    int from = 0;
    int tag = 0;
    double started_s = 0.0;
  };
  std::optional<Receiving> current_;
  std::list<Receiving> abandoned_;  // from a sender given up on mid-message: never waited for
};

}  // namespace lsps::run::mpi::detail
