#!/usr/bin/env python3
"""Checks the fault-injection job's results (guest-faults.sh) on the host.

  check-faults.py OUT JOINTS

A. Faults during a run over vcan (garbage and error frames, the emulator stopped for 0.6 s, the
   emulator killed and restarted): the run went on to its end (exit 0, never the hang timeout),
   every batch full (the aborted episodes were run again), each injected frame counted exactly
   once where it belongs, and the rollout log holds every episode the summary counts.
B. SIGTERM mid-run: the run stopped within a bound, said why, disabled the drives, and resumed
   to its end.
C. The disk filled up (ENOSPC on a small tmpfs): exit 4 with the cause in events.log, the summary
   with the true counts, a log that ends on a whole record, no temporary left; the resume ended.
The rollout log is read here with its own reader (the framing of learner/store/README.md and
zlib's CRC-32), not lsps's. Prints the figures; exits non-zero listing every failed check.
"""
import json
import sys
from pathlib import Path

from hil_checks import Checks, read_rollout_log

out = Path(sys.argv[1])
joints = int(sys.argv[2])
check = Checks()
figures = []

ABORTED, REJECTED = 1 << 1, 1 << 3
read_log = read_rollout_log


def text(path):
    p = Path(path)
    return p.read_text().strip() if p.exists() else ""


def load(path):
    p = Path(path)
    return json.loads(p.read_text()) if p.exists() else {}


def check_log_matches(run, summary, what):
    records, damaged = read_log(run / "rollouts.lsrl")
    learner = summary.get("learner", {})
    check(damaged == 0, f"{what}: the rollout log is whole records only (damaged bytes {damaged})")
    check(len(records) == learner.get("episodes", -1),
          f"{what}: log records {len(records)} == summary episodes {learner.get('episodes')}")
    aborted = sum(1 for _, flags in records if flags & ABORTED and flags & REJECTED)
    check(aborted == learner.get("rejected_aborted", -1),
          f"{what}: aborted+rejected records {aborted} == rejected_aborted {learner.get('rejected_aborted')}")
    return records


# --- A. faults during one run -------------------------------------------------------------------
a = out / "fault"
injections = text(a / "injections.txt")
print("A: injections (ms since start):\n   " + injections.replace("\n", "\n   "))
for step in ("garbage", "stop-emulator", "continue-emulator", "kill-emulator", "restarted-emulator"):
    check(f" {step}" in injections, f"A: '{step}' happened while the run was going")
code = text(a / "exit_code")
check(code == "0", f"A: lsps train exit code {code} == 0 (124/137: it hung and was killed)")
summary = load(a / "run" / "summary.json")
rt, learner, bus = summary.get("rt", {}), summary.get("learner", {}), summary.get("bus", {})
iterations, rollouts = 14, 6
check(summary.get("finished") is True, "A: the run finished")
check(summary.get("iterations_done") == iterations, f"A: iterations done {summary.get('iterations_done')} == {iterations}")
check(learner.get("samples_used") == iterations * rollouts,
      f"A: samples used {learner.get('samples_used')} == {iterations * rollouts}: every batch full, aborted episodes run again")
# The stop (1 s or so, shorter than stale_cycles_to_fault = 3 read timeouts of bus_timeout_s) is
# "a drive that stops answering for a few cycles": stale joints, late replies, no fault in
# lockstep (the plant did not move either). The kill (seconds) faults the drives: the episode in
# flight is aborted, the drives are re-enabled once the emulator is back, and that episode runs again.
check(bus.get("timeout_cycles", 0) >= 2, f"A: bus timeout cycles {bus.get('timeout_cycles')} >= 2 (the stop and the kill)")
check(bus.get("late_replies", 0) >= 1, f"A: late replies {bus.get('late_replies')} >= 1 (the stopped emulator's, after SIGCONT)")
# (An episode is aborted only if one was in flight at the kill; between episodes — the reset ramp,
# or waiting for the learner — the fault aborts nothing. Either way the drives fault and are
# re-activated, and each aborted episode is flagged in the log and run again: checked below.)
check(rt.get("reactivations", 0) >= 1, f"A: re-activations {rt.get('reactivations')} >= 1 (the kill faulted the drives)")
check(rt.get("fault_ticks", 0) >= 1, f"A: fault ticks {rt.get('fault_ticks')} >= 1")
check(rt.get("loop_runs") == rt.get("reactivations", -1) + 1, "A: one RT loop run per re-activation, plus the first")
check(rt.get("rt_heap_allocations") == 0, f"A: RT heap allocations {rt.get('rt_heap_allocations')} == 0")
expected = {"wrong_length": 1, "unknown_drive": 1, "remote_frames": 1, "unknown_id": 0, "extended_frames": 0,
            "error_frames": 2, "error_passive": 1, "bus_off": 1}
for key, want in expected.items():
    check(bus.get(key) == want, f"A: bus {key} {bus.get(key)} == {want}")
emu2 = load(a / "emu-2.json")
check(emu2.get("enables") == joints, f"A: the restarted emulator's drives were enabled again: {emu2.get('enables')} == {joints}")
check(emu2.get("disables") == joints, f"A: ... and disabled at the end: {emu2.get('disables')} == {joints}")
check_log_matches(a / "run", summary, "A")
events = text(a / "run" / "events.log")
check(events.count("rejected: aborted") == learner.get("rejected_aborted", -1),
      f"A: events.log tells of each aborted episode ({events.count('rejected: aborted')})")
figures.append(f"A: {learner.get('episodes')} episodes, {learner.get('rejected_aborted')} aborted and run again, "
               f"{rt.get('reactivations')} re-activations, {rt.get('fault_ticks')} fault ticks, "
               f"bus timeouts {rt.get('bus_timeouts')}, late replies {bus.get('late_replies')}")

# --- B. SIGTERM ---------------------------------------------------------------------------------
b = out / "stop"
code, stop_ms = text(b / "exit_code"), int(text(b / "stop_ms") or "-1")
check(code == "4", f"B: SIGTERM: exit code {code} == 4 (stopped, resumable)")
check(0 <= stop_ms <= 5000, f"B: stopped {stop_ms} ms after SIGTERM (bound 5000 ms in the VM)")
emu_b = load(b / "emu-1.json")
check(emu_b.get("disables") == joints, f"B: the drives were disabled at the stop: {emu_b.get('disables')} == {joints}")
events = text(b / "run" / "events.log")
check("run stopped on request" in events, "B: events.log says the run stopped on request")
check(text(b / "resume_exit_code") == "0", f"B: the resume exit code {text(b / 'resume_exit_code')} == 0")
summary_b = load(b / "run" / "summary.json")
check(summary_b.get("finished") is True and summary_b.get("iterations_done") == 40, "B: the resumed run ended its 40 iterations")
check(summary_b.get("sessions") == 2, f"B: sessions {summary_b.get('sessions')} == 2")
check_log_matches(b / "run", summary_b, "B")
figures.append(f"B: stopped {stop_ms} ms after SIGTERM")

# --- C. disk full -------------------------------------------------------------------------------
c = out / "full"
code = text(c / "exit_code")
check(code == "4", f"C: disk full: exit code {code} == 4")
stopped = c / "at-stop"
events = text(stopped / "events.log")
check("No space left on device" in events, "C: events.log names the cause (ENOSPC)")
check("reserve was given back" in events, "C: the reserve was given back to report it")
summary_c = load(stopped / "summary.json")
records, damaged = read_log(stopped / "rollouts.lsrl")
check(damaged == 0, f"C: the log ends on a whole record (damaged bytes {damaged})")
check(summary_c.get("iterations_done", 0) >= 2, f"C: the summary has the updates done: {summary_c.get('iterations_done')}")
check(summary_c.get("learner", {}).get("episodes") == len(records) + 1,
      f"C: summary episodes {summary_c.get('learner', {}).get('episodes')} == logged {len(records)} + the one that did not fit")
left = [p.name for p in stopped.rglob("*") if p.suffix == ".tmp" or p.name == ".reserve"]
check(not left, f"C: no temporary or reserve file left behind ({left})")
check(text(c / "resume_exit_code") == "0", f"C: the resume exit code {text(c / 'resume_exit_code')} == 0")
summary_r = load(c / "resumed" / "summary.json")
check(summary_r.get("finished") is True and summary_r.get("iterations_done") == 30, "C: the resumed run ended its 30 iterations")
figures.append(f"C: stopped after {len(records)} logged episodes, {summary_c.get('iterations_done')} updates; "
               f"df at the stop: {text(c / 'df-at-stop.txt')}")

check.finish("\n".join(figures))
