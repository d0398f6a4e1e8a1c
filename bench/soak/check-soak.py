#!/usr/bin/env python3
"""Figures and checks of a soak run (guest-soak.sh): faults injected by kind, sessions and how
they ended, hangs (must be 0), rollouts lost (the log's intact records must equal the episodes the
last summary counts: 0 lost), episodes aborted and run again, and lsps's memory over the hour.

  check-soak.py OUT
"""
import json
import sys
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "vm"))
from hil_checks import Checks, read_rollout_log  # noqa: E402

out = Path(sys.argv[1])
check = Checks()


def read_log(path):
    records, damaged = read_rollout_log(path)
    return len(records), damaged


lines = lambda p: (out / p).read_text().splitlines() if (out / p).exists() else []
injections = Counter(line.split()[1] for line in lines("injections.txt") if len(line.split()) > 1)
sessions = lines("sessions.txt")
hangs = lines("hangs.txt")
figures = dict(line.split() for line in lines("figures.txt"))
summary = json.loads((out / "run" / "summary.json").read_text())
records, damaged = read_log(out / "run" / "rollouts.lsrl")
learner, rt = summary["learner"], summary["rt"]
rss = [tuple(int(v) for v in line.split()) for line in lines("rss.txt")]

print(f"duration {figures.get('duration_s')} s, sessions {figures.get('sessions')}")
print("faults injected: " + ", ".join(f"{k} {v}" for k, v in sorted(injections.items())))
print("sessions: " + "; ".join(sessions))
check(len(hangs) == 0, f"hangs: {len(hangs)} == 0 {hangs}")
check(damaged == 0, f"the rollout log is whole records only (damaged bytes {damaged})")
check(records == learner["episodes"], f"rollouts lost: log records {records} == episodes {learner['episodes']} (0 lost)")
check(rt["rt_heap_allocations"] == 0, "RT heap allocations 0 (last session)")
print(f"episodes {learner['episodes']}, aborted and run again {learner['rejected_aborted']}, "
      f"updates {summary['iterations_done']}, sessions {summary.get('sessions')}")
if rss:
    # Memory growth within the longest session, first sample after 60 s of it against its last.
    by_session = {}
    for t, s, kb in rss:
        by_session.setdefault(s, []).append((t, kb))
    longest = max(by_session.values(), key=len)
    settled = [kb for t, kb in longest if t - longest[0][0] >= 60] or [kb for _, kb in longest]
    print(f"RSS of the longest session ({len(longest)} samples, {longest[-1][0] - longest[0][0]} s): "
          f"{settled[0]} kB after its first minute -> {settled[-1]} kB at its end "
          f"(growth {settled[-1] - settled[0]} kB); max over the soak {max(kb for _, _, kb in rss)} kB")
check.finish("")
