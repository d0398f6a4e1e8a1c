"""lsps from Python: latent space policy search (PePPcEr), PoWER and CMA-ES, the planar-arm task,
run folders, and training runs on the simulated backends.

The real-time part stays C++: lsps.train() runs the same RT loop and learner thread as the
``lsps train`` command. Everything else is a thin layer over the C++ library, with NumPy arrays in
lsps's own orientation (Theta is D x P, Phi is P x T, actions D x T, logged joints T x D).

Learners::

    s = lsps.Settings.load("apps/configs/arm-ik.toml", ["run.algorithm=peppcer"])
    learner = lsps.Learner(s)              # built exactly as `lsps train` builds it
    rng = lsps.Rng(1)
    p = learner.propose(rng)               # p.theta, p.latent_z, p.noise_e
    learner.update([p.rollout(rewards)])   # a list of Rollouts; releases the GIL
    learner.policy.mean, learner.policy.projection, learner.policy.variance

Run folders::

    log = lsps.read_rollout_log("runs/x/rollouts.lsrl")   # every intact record; log.damaged
    log[0].theta                                          # a read-only view, no copy
    log.stack("theta", kind="sample")                     # (E, D, P), a new array
    lsps.read_policy("runs/x/policy.lsps")
    lsps.read_curve("runs/x"), lsps.read_summary("runs/x")

Training::

    summary = lsps.train(s, out="runs/py", progress=print)

Sweeps (many runs: a TOML manifest of seeds x settings, run by GNU parallel, Slurm or a loop)::

    sweep = lsps.Sweep.load("sweep.toml")              # sweep.runs[i].id, .seed, .folder, .group
    for i in range(len(sweep)): lsps.train(sweep.settings(i))
    r = lsps.report(manifest="sweep.toml")             # r["groups"][name]["mean"]["eval_return"], ...

Errors are lsps.Error subclasses (SettingsError, FormatError, LearnerError, RunError) or
ValueError / TypeError for arrays of the wrong shape, each with the C++ library's message.

Ownership: arrays passed in are copied into the C++ objects. Arrays read from a Rollout, a
LoggedEpisode or a Policy are views into that object (read-only) and keep it alive; a rollout
log is decoded once into C++ records owned by its RolloutLog, whose episodes' arrays are views.
stack(), column(), read_curve() and the summary are new arrays / objects owned by Python.
"""

import csv as _csv
import json as _json
import math as _math
import os as _os

import numpy as _np

from ._lsps import (  # noqa: F401  (the public API)
    CircleTracking,
    DamagedRegion,
    Error,
    FormatError,
    Learner,
    LearnerError,
    LoggedEpisode,
    PlanarArm,
    Policy,
    PolicyFile,
    Proposal,
    Rng,
    Rollout,
    RolloutLog,
    RunError,
    Settings,
    SettingsError,
    Sweep,
    SweepRun,
    TaskShape,
    features,
    read_policy,
    read_rollout_log,
    report,
    task_shape,
    write_policy,
)
from . import _lsps

__all__ = [
    "CircleTracking", "DamagedRegion", "Error", "FormatError", "Learner", "LearnerError",
    "LoggedEpisode", "PlanarArm", "Policy", "PolicyFile", "Proposal", "Rng", "Rollout",
    "RolloutLog", "RunError", "Settings", "SettingsError", "Sweep", "SweepRun", "TaskShape", "features",
    "read_policy", "read_rollout_log", "report", "task_shape", "write_policy", "train", "read_curve",
    "read_summary", "rollout_arrays", "policy_path", "ROLLOUT_LOG", "POLICY_LATEST", "CURVE_CSV",
    "SUMMARY_JSON", "SETTINGS_FILE",
]

# The run folder's file names (learner/store/README.md), from the C++ library.
from ._lsps import CURVE_CSV, POLICY_LATEST, ROLLOUT_LOG, SETTINGS_FILE, SUMMARY_JSON, policy_path  # noqa: E402


def train(settings, out=None, progress=None, quiet=True, resume=None, extend_iterations=0):
    """Run one training run as ``lsps train`` does (RT thread + learner thread + run folder).

    settings: an lsps.Settings (run.task, run.algorithm, run.seed, ...). out: the run folder
    (default: settings' run.output; it must not hold another run). progress: called with a dict
    (iteration, rollouts, eval_return, eval_metrics, best_return, wall_s, ...) after every
    evaluated policy, on the learner's thread with the GIL held; an exception it raises stops the
    run at the next episode boundary and is re-raised here (so does Ctrl-C). resume: continue the
    run in this folder (its own settings.toml; `settings` is then ignored); extend_iterations > 0
    runs that many iterations in total. The GIL is released while the run goes on.

    Returns summary.json as a dict, with "folder" added. Raises lsps.RunError (with .exit_code,
    the lsps command's) or lsps.SettingsError.
    """
    if not isinstance(settings, Settings):
        raise TypeError("train: settings must be an lsps.Settings, not %s" % type(settings).__name__)
    if progress is not None and not callable(progress):
        raise TypeError("train: progress must be callable")
    text = _lsps._train(settings, out="" if out is None else _os.fspath(out),
                        resume="" if resume is None else _os.fspath(resume),
                        extend_iterations=int(extend_iterations), progress=progress, quiet=bool(quiet))
    summary = _json.loads(text)
    summary["folder"] = _os.fspath(resume if resume is not None else (out if out is not None else settings["run.output"]))
    return summary


def read_curve(run_folder):
    """The learning curve of a run folder (curve.csv): {column: 1-D float array}, one entry per
    evaluated policy (iteration, rollouts, eval_return, the task's metrics, ...). Empty cells are NaN."""
    path = _os.path.join(_os.fspath(run_folder), CURVE_CSV)
    try:
        with open(path, newline="") as f:
            rows = list(_csv.reader(f))
    except OSError as e:
        raise FormatError("%s: %s" % (path, e.strerror)) from None
    if not rows:
        raise FormatError("%s: empty (no header)" % path)
    header, body = rows[0], rows[1:]
    out = {}
    for k, name in enumerate(header):
        col = []
        for r, row in enumerate(body):
            if len(row) != len(header):
                raise FormatError("%s: line %d has %d fields, the header %d" % (path, r + 2, len(row), len(header)))
            cell = row[k].strip()
            try:
                col.append(float(cell) if cell not in ("", "nan") else _math.nan)
            except ValueError:
                col.append({"true": 1.0, "false": 0.0}.get(cell, _math.nan))
        out[name] = _np.asarray(col, dtype=float)
    return out


def read_summary(run_folder):
    """summary.json of a run folder, as a dict (RT allocations, counters, first success, ...)."""
    path = _os.path.join(_os.fspath(run_folder), SUMMARY_JSON)
    try:
        with open(path) as f:
            return _json.load(f)
    except OSError as e:
        raise FormatError("%s: %s" % (path, e.strerror)) from None
    except ValueError as e:
        raise FormatError("%s: not JSON (%s)" % (path, e)) from None


def rollout_arrays(log, kind=None):
    """Every field of a RolloutLog as NumPy arrays with the episode axis first: the stacked
    matrices (theta, noise_e, actions, q_cmd_rad, q_meas_rad, rewards, start_q_cmd_rad, and latent_z
    when every selected record has one of the same shape), the scalar columns, and each metric as
    "metric:<name>". kind: None (all), "sample" or "evaluation". New arrays (one copy)."""
    kind = "" if kind is None else kind
    out = {}
    for field in ("theta", "latent_z", "noise_e", "actions", "q_cmd_rad", "q_meas_rad", "rewards", "start_q_cmd_rad"):
        try:
            out[field] = log.stack(field, kind)
        except ValueError:
            if field != "latent_z":
                raise
    for name in ("episode_id", "policy_version", "iteration", "kind", "position_clamps", "velocity_clamps",
                 "nonfinite_actions", "wall_s", "terminal_reward", "return", "completed", "aborted",
                 "rejected", "reward_nonfinite", "usable"):
        out[name] = log.column(name, kind)
    for m in log.metric_names:
        out["metric:" + m] = log.column("metric:" + m, kind)
    return out
