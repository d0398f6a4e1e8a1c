"""Run-folder files from Python: the rollout log (every field, damaged records reported and only
they lost), policy files (round trip, checksum), the curve and the summary."""

import shutil
import struct

import numpy as np
import pytest

import lsps


def test_rollout_log_fields_and_views(cli_run):
    folder, s = cli_run
    log = lsps.read_rollout_log(str(folder / lsps.ROLLOUT_LOG))
    D, P, T = s["arm.joints"], s["policy.features"], s["arm.steps"]
    iters, H = s["run.iterations"], s["run.rollouts_per_iteration"]
    kinds = log.column("kind")
    assert (kinds == 0).sum() == iters * H and (kinds == 1).sum() == iters + 1
    e = log[0]
    assert e.theta.shape == (D, P) and e.actions.shape == (D, T) and e.rewards.shape == (T,)
    assert e.q_cmd_rad.shape == (T, D) and e.start_q_cmd_rad.shape == (D,)
    # A view into the log's own record, not a copy: two reads share memory, and it is read-only.
    assert np.shares_memory(log[0].theta, log[0].theta)
    assert not e.theta.flags.writeable
    arrays = lsps.rollout_arrays(log, kind="sample")
    assert arrays["theta"].shape == (iters * H, D, P)
    assert arrays["latent_z"].shape == (iters * H, P, s["policy.latent"])
    # Returns recomputed from the rewards; metrics present.
    np.testing.assert_allclose(arrays["return"], arrays["rewards"].sum(axis=1) + arrays["terminal_reward"])
    assert log.metric_names and all("metric:" + m in arrays for m in log.metric_names)
    # usable is a property, a bool like the column (a method would make `if e.usable:` always true),
    # and it is its definition: completed, not aborted, with a finite reward and return.
    usable, completed, aborted = log.column("usable"), log.column("completed"), log.column("aborted")
    nonfinite, returns = log.column("reward_nonfinite"), log.column("return")
    for i in range(len(log)):
        r = log[i]
        assert isinstance(r.usable, bool) and r.usable == bool(usable[i])
        assert r.usable == (bool(completed[i]) and not aborted[i] and not nonfinite[i] and np.isfinite(returns[i]))
    samples = [log[i] for i in range(len(log)) if log[i].kind == "sample"]
    for k in (0, 7, len(samples) - 1):
        np.testing.assert_array_equal(arrays["theta"][k], samples[k].theta)
        np.testing.assert_array_equal(arrays["q_meas_rad"][k], samples[k].q_meas_rad)


def damage_record(src, dst, k):
    """Copies the log and flips one payload byte of its k-th record (the record layout of
    learner/store/README.md: u32 magic, u32 length, payload, u32 CRC; 16-byte header)."""
    data = bytearray(src.read_bytes())
    off = 16
    for _ in range(k):
        (length,) = struct.unpack_from("<I", data, off + 4)
        off += 8 + length + 4
    data[off + 8 + 10] ^= 0xFF
    dst.write_bytes(bytes(data))
    return off


def test_damaged_record_costs_that_record_only(cli_run, tmp_path):
    folder, _ = cli_run
    intact = lsps.read_rollout_log(str(folder / lsps.ROLLOUT_LOG))
    bad = tmp_path / "damaged.lsrl"
    off = damage_record(folder / lsps.ROLLOUT_LOG, bad, 5)
    log = lsps.read_rollout_log(str(bad))
    assert len(log) == len(intact) - 1
    assert len(log.damaged) == 1 and log.damaged[0].offset == off and log.damaged[0].problem
    ids = list(log.column("episode_id"))
    assert intact[5].episode_id not in ids
    assert ids == [intact[i].episode_id for i in range(len(intact)) if i != 5]


def test_not_a_log_and_missing_file(tmp_path):
    junk = tmp_path / "junk.lsrl"
    junk.write_bytes(b"not a rollout log at all")
    with pytest.raises(lsps.FormatError, match="junk.lsrl"):
        lsps.read_rollout_log(str(junk))
    with pytest.raises(lsps.FormatError, match="missing.lsrl"):
        lsps.read_rollout_log(str(tmp_path / "missing.lsrl"))


def test_policy_file_round_trip_and_checksum(cli_run, tmp_path):
    folder, _ = cli_run
    pf = lsps.read_policy(str(folder / lsps.POLICY_LATEST))
    out = tmp_path / "copy.lsps"
    pf.policy.mean = pf.policy.mean * 2.0  # a change that the file must carry exactly
    lsps.write_policy(str(out), pf)
    back = lsps.read_policy(str(out))
    assert np.array_equal(back.policy.mean, pf.policy.mean) and back.version == pf.version
    assert back.task == "arm-ik"
    text = out.read_text()
    i = text.index("mean") + 10
    tampered = tmp_path / "tampered.lsps"
    tampered.write_text(text[:i] + ("9" if text[i] != "9" else "8") + text[i + 1:])
    with pytest.raises(lsps.FormatError, match="tampered.lsps"):
        lsps.read_policy(str(tampered))
    with pytest.raises(lsps.FormatError):
        pf.check_fits("nao-stand", 25, 10)


def test_write_policy_refuses_nan(tmp_path, cli_run):
    folder, _ = cli_run
    pf = lsps.read_policy(str(folder / lsps.POLICY_LATEST))
    m = pf.policy.mean.copy()
    m[0, 0] = np.nan
    pf.policy.mean = m
    with pytest.raises(lsps.FormatError, match="finite"):
        lsps.write_policy(str(tmp_path / "nan.lsps"), pf)
    assert not (tmp_path / "nan.lsps").exists()


def test_curve_and_summary(cli_run, tmp_path):
    folder, s = cli_run
    curve = lsps.read_curve(folder)
    assert len(curve["iteration"]) == s["run.iterations"] + 1
    assert np.all(np.isfinite(curve["eval_return"]))
    summary = lsps.read_summary(folder)
    assert isinstance(summary, dict) and summary
    with pytest.raises(lsps.FormatError):
        lsps.read_curve(tmp_path)
    (tmp_path / lsps.SUMMARY_JSON).write_text("{ broken")
    with pytest.raises(lsps.FormatError, match="not JSON"):
        lsps.read_summary(tmp_path)
