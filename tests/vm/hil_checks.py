"""What both HIL checkers (check-hil-arm.py, check-hil-nao.py) share: the check list, loading a
run's results, the "the run itself was clean" checks, and splitting candump -L lines."""
import csv
import json
import struct
import sys
import zlib
from pathlib import Path

ROLLOUT_RECORD_MAGIC = 0x31435252  # "RRC1"


class Checks:
    """Prints every check as it goes; finish() exits non-zero listing the failed ones."""

    def __init__(self):
        self.failures = []

    def __call__(self, cond, what):
        print(("ok   " if cond else "FAIL ") + what)
        if not cond:
            self.failures.append(what)

    def finish(self, figures):
        print(figures)
        if self.failures:
            print(f"{len(self.failures)} check(s) failed")
            sys.exit(1)
        print("all checks passed")


def load_run(out):
    """summary.json, the emulator's emu.json and curve.csv rows of a guest job's OUT folder."""
    out = Path(out)
    summary = json.loads((out / "run" / "summary.json").read_text())
    emu = json.loads((out / "emu.json").read_text())
    rows = list(csv.DictReader((out / "run" / "curve.csv").open()))
    return summary, emu, rows


def check_run_clean(check, summary, iterations):
    """The run finished its iterations with nothing rejected, aborted, faulted or allocated."""
    rt, learner = summary["rt"], summary["learner"]
    check(summary["finished"] is True, "the run finished")
    check(summary["iterations_done"] == iterations,
          f"iterations done {summary['iterations_done']} == {iterations}")
    for key in ("rejected_nonfinite_reward", "rejected_aborted", "update_failures"):
        check(learner[key] == 0, f"learner {key} = {learner[key]} == 0")
    for key in ("episodes_aborted", "fault_ticks", "bus_timeouts", "bus_errors", "bus_partial",
                "rt_heap_allocations", "nonfinite_actions", "nonfinite_rewards"):
        check(rt[key] == 0, f"rt {key} = {rt[key]} == 0")


def candump_frames(path):
    """Yields (can_id, data_hex) for each frame line of a candump -L log, or None for a line that
    is not a frame."""
    for line in Path(path).read_text().splitlines():
        parts = line.split()
        if len(parts) != 3 or "#" not in parts[2]:
            yield None
            continue
        cid, data = parts[2].split("#", 1)
        yield int(cid, 16), data


def read_rollout_log(path):
    """(records as (kind, flags), damaged bytes) of a rollout log, read with this reader of its
    own (learner/store/README.md: 16-byte header, then magic | length | payload | CRC-32(payload),
    zlib's CRC-32), not lsps's. Stops at the first damage; a torn tail counts as damage."""
    data = Path(path).read_bytes()
    if data[:8] != b"LSPSRLOG":
        return [], len(data)
    pos, records, damaged = 16, [], 0
    while pos < len(data):
        if pos + 8 > len(data):
            damaged += len(data) - pos
            break
        magic, length = struct.unpack_from("<II", data, pos)
        end = pos + 8 + length + 4
        if magic != ROLLOUT_RECORD_MAGIC or end > len(data):
            damaged += len(data) - pos
            break
        payload = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack_from("<I", data, pos + 8 + length)
        if crc != zlib.crc32(payload):
            damaged += len(data) - pos
            break
        records.append(struct.unpack_from("<II", payload, 0))
        pos = end
    return records, damaged
