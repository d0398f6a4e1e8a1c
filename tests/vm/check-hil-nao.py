#!/usr/bin/env python3
"""Checks the NAO HIL training job's results (guest-hil-nao.sh) on the host.

  check-hil-nao.py OUT ROLLOUTS ITERATIONS

1. The run completed and every reward is finite: the mean policy's evaluations in curve.csv are
   finite. Eq. 25 of one sensor set is R = exp(a h + b rf - g lf - lambda_max) with the run's own
   settings.toml (nao.alpha, beta, gamma, right_foot_max_m; <= 0: the task defaults 30, 50, 50 /m
   and 0.08 m; h clipped to nao.head_max_m, default 0.46 m; minus nao.alpha_low x the head's depth
   below nao.head_low_m, if set; rf = (1 - s) x the mean of the sole corners + s x the lowest
   corner, s = nao.right_foot_lowest_share, before its clip), times exp(w (s_L - 1)) with
   w = nao.load_share_weight and s_L the left sole's share of both soles' force (0 if neither
   touches). With nao.hold_mean_share = 0 and w = 0 each return equals R of its logged heights.
2. The reward's inputs came over CAN: the sensor frames in candump's record are decoded here with
   bit arithmetic written from the README layout (not hal's codec); the first step's head height
   is the settled StandInit one (0.440..0.450 m), and every evaluation's logged head height, right
   and left clearance is exactly (1 um codes) a set that went over the wire. Each evaluation's
   return is recomputed from the wire alone, at the episode (counted from its reset frame, one set
   per tick) that ended with those heights: (1 - k) R(its last set) + k x the mean of R over that
   set and the nao.hold_s x rt.control_rate_hz sets before it (the ticks from the last action's to
   the hold's end), k = nao.hold_mean_share.
3. No frame lost, three independent counts (controller: summary.json "bus"; emulator: emu.json;
   the wire: candump.log), joint frames as in check-hil-arm.py plus the sensor channel: 4 sensor
   frames per plant step, one set taken per answered cycle, one reset frame per episode.
Prints the figures; exits non-zero with every failed check listed.
"""
import math
import sys
import tomllib
from pathlib import Path

from hil_checks import Checks, candump_frames, check_run_clean, load_run

out = Path(sys.argv[1])
rollouts = int(sys.argv[2])
iterations = int(sys.argv[3])
J = 25
SENSOR_BASE, RESET_ID = 0x100, 0x10F
check = Checks()
summary, emu, rows = load_run(out)
rt, learner, bus = summary["rt"], summary["learner"], summary.get("bus", {})

# --- the run itself
check_run_clean(check, summary, iterations)
episodes = (iterations + 1) + iterations * rollouts  # evaluations of the mean + samples
check(learner["episodes"] == episodes, f"learner episodes {learner['episodes']} == {episodes}")

# --- 1. finite rewards, recomputed from the logged heights
check(len(rows) == iterations + 1, f"{len(rows)} evaluations == iterations + 1")
with open(out / "run" / "settings.toml", "rb") as f:
    settings = tomllib.load(f)
nao = settings["nao"]
kappa = nao.get("hold_mean_share", 0.0)
hold_steps = round(nao["hold_s"] * settings["rt"]["control_rate_hz"])
a = nao["alpha"] if nao["alpha"] > 0 else 30.0
b = nao["beta"] if nao["beta"] > 0 else 50.0
g = nao["gamma"] if nao["gamma"] > 0 else 50.0
rf_max = nao["right_foot_max_m"] if nao["right_foot_max_m"] > 0 else 0.08
share = nao.get("right_foot_lowest_share", 0.0)
h_max = nao["head_max_m"] if nao.get("head_max_m", 0.0) > 0 else 0.46
h_low = nao["head_low_m"] if nao.get("head_low_m", 0.0) > 0 else 0.0
a_low = nao.get("alpha_low", 0.0)
load_w = nao.get("load_share_weight", 0.0)
lam = a * h_max + b * rf_max


def eq25(h, rf_mean, rf_low, lf, left_N=0.0, right_N=0.0):
    rf = (1.0 - share) * rf_mean + share * max(rf_low, 0.0)
    load = 0.0
    if load_w != 0.0:
        total = left_N + right_N
        load = load_w * ((min(max(left_N / total, 0.0), 1.0) if total > 0.0 else 0.0) - 1.0)
    return math.exp(a * min(max(h, 0.0), h_max) - a_low * max(h_low - max(h, 0.0), 0.0)
                    + b * min(max(rf, 0.0), rf_max) - g * max(lf, 0.0) - lam) * math.exp(load)


for r in rows:
    ret = float(r["eval_return"])
    check(math.isfinite(ret), f"evaluation {r['iteration']}: return {ret:.6g} finite")
    if kappa == 0.0 and load_w == 0.0:
        expect = eq25(*(float(r[k]) for k in ("eval_head_height_m", "eval_right_foot_m",
                                              "eval_right_foot_min_m", "eval_left_foot_m")))
        check(abs(ret - expect) <= 1e-8 * expect,
              f"evaluation {r['iteration']}: return {ret:.6g} == eq. 25 of its heights {expect:.6g}")
for key in ("batch_mean_return", "batch_max_return"):
    vals = [float(r[key]) for r in rows[1:]]
    check(all(math.isfinite(v) for v in vals), f"curve {key} finite in every iteration")


# --- 2. the sensor frames on the wire, decoded here
def s24(hexbytes):
    v = int(hexbytes, 16)
    return None if v == 0x800000 else (v - (1 << 24) if v & 0x800000 else v)


commands = replies = enables = resets = other = 0
sensor_frames = []  # (k, seq, a, b) in wire order
reset_at = []  # the number of sensor frames on the wire before each reset frame
for frame in candump_frames(out / "candump.log"):
    if frame is None:
        other += 1
        continue
    ident, data = frame
    ok = True
    if ident == 0:
        replies += 1
        ok = len(data) == 12 and 1 <= int(data[:2], 16) <= J
    elif 1 <= ident <= J:
        commands += 1
        ok = len(data) == 16
        enables += data.upper() == "FFFFFFFFFFFFFFFC"
    elif SENSOR_BASE <= ident < SENSOR_BASE + 4:
        ok = len(data) == 14
        if ok:
            sensor_frames.append((ident - SENSOR_BASE, int(data[0:2], 16), s24(data[2:8]), s24(data[8:14])))
    elif ident == RESET_ID:
        ok = bytes.fromhex(data) == b"LSPSRSET"
        resets += ok
        reset_at.append(len(sensor_frames))
    else:
        ok = False
    if not ok:
        other += 1

sets, bad_sets = [], 0
for i in range(0, len(sensor_frames) - 3, 4):
    group = sensor_frames[i:i + 4]
    if [g[0] for g in group] != [0, 1, 2, 3] or len({g[1] for g in group}) != 1:
        bad_sets += 1
        continue
    sets.append({"seq": group[0][1], "head": group[0][2], "com": group[0][3], "rf": group[1][2],
                 "rf_min": group[1][3], "lf": group[2][2], "lf_min": group[2][3],
                 "right_mN": group[3][2], "left_mN": group[3][3]})
check(len(sensor_frames) % 4 == 0 and bad_sets == 0,
      f"sensor frames come in sets of 4 (ids 0x100..0x103, one seq): {len(sensor_frames)} frames, {bad_sets} bad sets")
gaps = sum(1 for a, b in zip(sets, sets[1:]) if b["seq"] != (a["seq"] + 1) % 256)
check(gaps == 0, f"sensor seq increments by one per step on the wire ({gaps} gaps)")
finite = all(s["head"] is not None and s["rf"] is not None and s["lf"] is not None and s["rf_min"] is not None
             and (load_w == 0.0 or (s["left_mN"] is not None and s["right_mN"] is not None)) for s in sets)
check(finite, "every head / sole height (and sole force, with the load term) on the wire is finite (no NaN code)")
head0 = sets[0]["head"] * 1e-6 if sets else float("nan")
check(0.440 <= head0 <= 0.450, f"first step's head height over CAN {head0:.6f} m is the settled StandInit one (0.440..0.450)")
wire = {(s["head"], s["rf"], s["lf"]) for s in sets if finite}
LOGGED_HEIGHTS = ("eval_head_height_m", "eval_right_foot_m", "eval_left_foot_m")


def logged_codes(row):
    # An evaluation's logged head / right / left heights as the 1 um codes of a set on the wire.
    return tuple(round(float(row[k]) * 1e6) for k in LOGGED_HEIGHTS)


for r in rows:
    codes = logged_codes(r)
    exact = all(abs(float(r[k]) - c * 1e-6) < 1e-12 for k, c in zip(LOGGED_HEIGHTS, codes))
    check(exact and codes in wire,
          f"evaluation {r['iteration']}: head {codes[0]} um, right {codes[1]} um, left {codes[2]} um are a set on the wire")

# Each evaluation's return from the wire alone. After a reset frame, tick t of the episode reads
# the t-th set (t = 0, 1, ...), so an episode ends at the set steps + hold_steps - 1 after its
# reset, and the hold's window is that set and the hold_steps before it. The evaluation is the
# episode that ends with its logged heights (a re-evaluated policy ends the same on this
# deterministic plant, so there may be several; each must give its return).
steps = round(nao["episode_s"] * settings["rt"]["control_rate_hz"])
first_set_after_reset = [n // 4 for n in reset_at]
ends = [r + steps + hold_steps - 1 for r, nxt in zip(first_set_after_reset, first_set_after_reset[1:] + [len(sets)])
        if r + steps + hold_steps - 1 < nxt]
check(len(ends) == len(reset_at) == learner["episodes"],
      f"every episode's {steps + hold_steps} sets lie between its reset frame and the next ({len(ends)} of {len(reset_at)})")


def from_wire(st):
    return eq25(st["head"] * 1e-6, st["rf"] * 1e-6, st["rf_min"] * 1e-6, st["lf"] * 1e-6,
                st["left_mN"] * 1e-3, st["right_mN"] * 1e-3)


for r in rows:
    ret = float(r["eval_return"])
    codes = logged_codes(r)
    mine = [e for e in ends if (sets[e]["head"], sets[e]["rf"], sets[e]["lf"]) == codes] if finite else []
    expects = [(1.0 - kappa) * from_wire(sets[e]) + kappa * sum(from_wire(w) for w in sets[e - hold_steps:e + 1]) /
               (hold_steps + 1) for e in mine]
    check(len(mine) > 0 and all(abs(ret - x) <= 1e-8 * x for x in expects),
          f"evaluation {r['iteration']}: return {ret:.6g} == (1 - {kappa:g}) R(end) + {kappa:g} x R's mean over the "
          f"{hold_steps + 1} sets of the hold on the wire, at the {len(mine)} episode(s) ending so: "
          f"{' '.join(f'{x:.6g}' for x in expects)}")

# --- 3. no frame lost: the controller's counters
cycles = bus.get("cycles", 0)
repeated = bus.get("repeated_reads", -1)
ticks = rt["ticks"]
writes = ticks  # every RT tick writes one command to every joint
check(cycles > 0, f"bus cycles {cycles} > 0")
# activate + silent-bus check (1 cycle), the RT loop's first read repeats the latest state (no
# cycle), ticks - 1 RT cycles, deactivate's two (the last write's answer, the disable frames').
check(repeated == 1, f"repeated reads {repeated} == 1")
check(cycles == ticks + 2, f"bus cycles {cycles} == rt ticks {ticks} + 2")
check(bus["frames_sent"] == J * cycles, f"frames sent {bus['frames_sent']} == J x cycles = {J * cycles}")
check(bus["replies"] == J * cycles, f"replies {bus['replies']} == J x cycles = {J * cycles}")
check(bus["frames_received"] == bus["replies"], f"frames received {bus['frames_received']} == replies")
for key in ("duplicate_replies", "late_replies", "send_dropped", "send_superseded", "send_errors", "receive_errors",
            "rejected_commands", "malformed", "stale_joint_cycles", "faults_raised", "partial_cycles",
            "timeout_cycles", "kernel_drops", "sensor_stale_cycles", "sensor_late_frames", "sensor_duplicates",
            "sensor_malformed", "sensor_seq_gaps", "sensor_receive_errors", "sensor_kernel_drops",
            "reset_send_failures"):
    check(bus[key] == 0, f"bus {key} = {bus[key]} == 0")
# Every write but the RT loop's last is read back with its sensor set.
check(bus["sensor_sets"] == writes - 1, f"sensor sets taken {bus['sensor_sets']} == writes - 1 = {writes - 1}")
check(bus["sensor_frames"] == 4 * bus["sensor_sets"], f"sensor frames taken {bus['sensor_frames']} == 4 x sets")
check(bus["resets_sent"] == rt["episodes_started"], f"reset frames sent {bus['resets_sent']} == episodes started {rt['episodes_started']}")

# --- the emulator's counters
check(emu["frames_received"] == bus["frames_sent"] + bus["resets_sent"],
      f"emulator received {emu['frames_received']} == bus sent + reset frames")
check(emu["commands"] == J * writes, f"emulator commands {emu['commands']} == J x writes = {J * writes}")
check(emu["enables"] == J, f"emulator enables {emu['enables']} == J (one activate)")
check(emu["disables"] == J, f"emulator disables {emu['disables']} == J (one deactivate)")
check(emu["replies_sent"] == bus["frames_sent"], f"emulator replies {emu['replies_sent']} == bus frames sent")
check(emu["plant_steps"] == writes, f"emulator plant steps {emu['plant_steps']} == writes {writes}")
check(emu["sensor_frames_sent"] == 4 * writes, f"emulator sensor frames {emu['sensor_frames_sent']} == 4 x plant steps")
check(emu["reset_frames"] == bus["resets_sent"] and emu["plant_resets"] == emu["reset_frames"],
      f"emulator reset frames {emu['reset_frames']} == plant resets {emu['plant_resets']} == sent")
for key in ("commands_while_disabled", "timeouts", "reply_send_failures", "foreign_frames", "malformed_frames",
            "early_cycles", "sensor_send_failures"):
    check(emu[key] == 0, f"emulator {key} = {emu[key]} == 0")

# --- candump's record of the wire
print(f"     candump: {commands} frames to the drives ({enables} enable), {replies} replies, "
      f"{len(sensor_frames)} sensor frames, {resets} reset frames, {other} other")
check(commands == bus["frames_sent"], f"candump frames to the drives {commands} == bus frames sent")
check(enables == J, f"candump enable frames {enables} == J (one activate)")
check(replies == emu["replies_sent"], f"candump replies {replies} == emulator replies sent")
check(len(sensor_frames) == emu["sensor_frames_sent"], f"candump sensor frames {len(sensor_frames)} == emulator sent")
check(resets == bus["resets_sent"], f"candump reset frames {resets} == controller sent")
check(other == 0, f"candump: {other} unexpected lines == 0")

evals = " ".join(f"{float(r['eval_return']):.5g}" for r in rows)
heads = " ".join(f"{float(r['eval_head_height_m']):.6f}" for r in rows)
check.finish(f"figures: episodes {learner['episodes']}, bus cycles {cycles}, frames sent {bus['frames_sent']}, received "
             f"{bus['frames_received']}, sensor frames on the wire {len(sensor_frames)} (taken {bus['sensor_frames']}), "
             f"resets {resets}, first head over CAN {head0:.6f} m, eval returns {evals}, eval heads {heads}, "
             f"train wall {summary['wall_s']:.1f} s")
