#!/usr/bin/env python3
"""Checks the HIL training job's results (guest-hil-arm.sh) on the host.

  check-hil-arm.py OUT JOINTS ITERATIONS

1. The learning curve rises: the mean policy's summed tracking distance (curve.csv column
   eval_sum_distance_m, lower is better) after the last update is at most 0.8 x the one before the
   first update, the mean of the last three evaluations is below the mean of the first three,
   and the return of the mean policy rose. A learner that does not learn (an update that keeps
   the mean, or a random walk) keeps the deterministic evaluation where it was and fails.
2. No frame was lost, counted three ways that do not share code: the controller's SocketCanBus
   counters (summary.json "bus"), lsps-drive-emu's counters (emu.json), and candump's record of
   the wire (candump.log).
Prints the figures; exits non-zero with every failed check listed.
"""
import sys
from pathlib import Path

from hil_checks import Checks, candump_frames, check_run_clean, load_run

out = Path(sys.argv[1])
joints = int(sys.argv[2])
iterations = int(sys.argv[3])
check = Checks()
summary, emu, rows = load_run(out)
rt, learner, bus = summary["rt"], summary["learner"], summary.get("bus", {})

# --- the run itself
check_run_clean(check, summary, iterations)

# --- 1. the learning curve
metric = "eval_sum_distance_m"
evals = [float(r[metric]) for r in rows if r.get(metric, "") not in ("", "nan")]
returns = [float(r["eval_return"]) for r in rows if r.get("eval_return", "") not in ("", "nan")]
check(len(evals) == iterations + 1, f"{len(evals)} evaluations of the mean policy == iterations + 1")
if len(evals) >= 6:
    first, last = evals[0], evals[-1]
    print(f"     {metric}: first {first:.4f} m, last {last:.4f} m (ratio {last / first:.3f}); curve "
          + " ".join(f"{v:.3f}" for v in evals))
    check(last <= 0.8 * first, f"{metric} last {last:.4f} <= 0.8 x first {first:.4f}")
    check(sum(evals[-3:]) < sum(evals[:3]), "mean of the last three evaluations below the first three")
if len(returns) >= 2:
    check(returns[-1] > returns[0], f"return of the mean policy rose: {returns[0]:.4f} -> {returns[-1]:.4f}")

# --- 2. no frame lost: the controller's counters
cycles = bus.get("cycles", 0)
repeated = bus.get("repeated_reads", -1)
ticks = rt["ticks"]
check(cycles > 0, f"bus cycles {cycles} > 0")
# The lifecycle: activate() sends the enable frame and the silent-bus check reads its answers (1
# cycle); the RT loop's first read has nothing sent before it and answers the latest state (a
# repeated read, no cycle); every later RT read answers the tick's write (ticks - 1 cycles); at the
# end deactivate() reads the answer to the loop's last write, then sends the disable frame and
# reads its answers (2 cycles). Every cycle asks all J joints once and is answered by all J.
check(repeated == 1, f"repeated reads {repeated} == 1 (the RT loop's first read, right after the silent-bus check)")
check(cycles == ticks + 2, f"bus cycles {cycles} == rt ticks {ticks} + 2")
check(bus["frames_sent"] == joints * cycles, f"frames sent {bus['frames_sent']} == J x cycles = {joints * cycles}")
check(bus["replies"] == joints * cycles, f"replies {bus['replies']} == J x cycles = {joints * cycles}")
check(bus["frames_received"] == bus["replies"], f"frames received {bus['frames_received']} == replies")
for key in ("duplicate_replies", "late_replies", "send_dropped", "send_superseded", "send_errors", "receive_errors",
            "rejected_commands", "malformed", "stale_joint_cycles", "faults_raised", "partial_cycles",
            "timeout_cycles", "kernel_drops"):
    check(bus[key] == 0, f"bus {key} = {bus[key]} == 0")

# --- the emulator's counters
writes = ticks  # every RT tick writes one command to every joint
check(emu["frames_received"] == bus["frames_sent"], f"emulator received {emu['frames_received']} == bus sent")
check(emu["commands"] == joints * writes, f"emulator commands {emu['commands']} == J x writes = {joints * writes}")
check(emu["enables"] == joints, f"emulator enables {emu['enables']} == J (one activate)")
check(emu["disables"] == joints, f"emulator disables {emu['disables']} == J (one deactivate)")
check(emu["replies_sent"] == emu["frames_received"], f"emulator replies {emu['replies_sent']} == frames received")
check(emu["plant_steps"] == writes, f"emulator plant steps {emu['plant_steps']} == writes {writes} (one per full cycle)")
# commands_while_disabled = 0: every command moved the plant (the enable frames reached the drives
# and no watchdog disabled them; lockstep runs without one by default).
for key in ("commands_while_disabled", "timeouts", "reply_send_failures", "foreign_frames", "malformed_frames",
            "early_cycles"):
    check(emu[key] == 0, f"emulator {key} = {emu[key]} == 0")

# --- candump's record of the wire
commands = replies = enables = other = 0
for frame in candump_frames(out / "candump.log"):
    if frame is None:
        other += 1
        continue
    node, data = frame
    if node == 0:
        replies += 1
        ok = len(data) == 12 and 1 <= int(data[:2], 16) <= joints
    else:
        commands += 1
        ok = 1 <= node <= joints and len(data) == 16
        enables += data.upper() == "FFFFFFFFFFFFFFFC"
    if not ok:
        other += 1
print(f"     candump: {commands} frames to the drives ({enables} enable), {replies} replies, {other} other")
check(commands == bus["frames_sent"], f"candump frames to the drives {commands} == bus frames sent")
check(enables == joints, f"candump enable frames {enables} == J (one activate)")
check(replies == emu["replies_sent"], f"candump replies {replies} == emulator replies sent")
check(other == 0, f"candump: {other} unexpected lines == 0")

check.finish(f"figures: iterations {iterations}, joints {joints}, episodes {learner['episodes']}, bus cycles {cycles}, "
             f"frames sent {bus['frames_sent']}, received {bus['frames_received']}, train wall {summary['wall_s']:.1f} s")
