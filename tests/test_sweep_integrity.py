"""A sweep's results come from one study only: the resolved fingerprint, the lock
on ``<out>``, checksummed chunks verified against the manifest, cleanup of only
what the sweep wrote; concurrent sweeps through two processes."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import quartercar as qc
from quartercar.errors import InputError
from quartercar.studies import chunk_store as cs
from quartercar.studies import sweep as sw
from conftest import PKG_PATH

ROOT = Path(__file__).resolve().parents[1]
ENV = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}


def spec(params, samples=None, damper="linear", simulation=None, **sweep_tbl):
    tbl = dict(sweep_tbl)
    if samples is not None:
        tbl["samples"] = samples
    base = {"scenario": "paper", "damper": damper}
    if simulation:
        base["simulation"] = simulation
    return sw.spec_from_dict({"base": base, "sweep": tbl, "parameters": params})


def key(s):
    d = s.design()
    return sw.fingerprint(s, d, sw.pack_design(s.base, d))


def cli(*args):
    return subprocess.run([sys.executable, "-m", "quartercar", *args], capture_output=True, text=True, env=ENV,
                          timeout=300)


PARAMS = {"k_s": {"min": 15e3, "max": 40e3}, "c_s": {"min": 500.0, "max": 6000.0}}


def interrupted(s, out, monkeypatch, after: int):
    """Run ``s`` into ``out`` until ``after`` chunks are saved, then interrupt it."""
    real = sw.run_chunk
    calls = []

    def flaky(packed, *a):
        calls.append(len(packed))
        if len(calls) > after:
            raise KeyboardInterrupt
        return real(packed, *a)

    monkeypatch.setattr(sw, "run_chunk", flaky)
    with pytest.raises(KeyboardInterrupt):
        sw.run_sweep(s, out, progress=False)
    monkeypatch.setattr(sw, "run_chunk", real)


def counting(monkeypatch):
    real = sw.run_chunk
    calls = []
    monkeypatch.setattr(sw, "run_chunk", lambda packed, *a: (calls.append(len(packed)), real(packed, *a))[1])
    return calls


# --------------------------------------------------------------------------- fingerprint
def test_fingerprint_is_of_the_resolved_spec():
    g_true = spec({"c_s": {"values": [1000, 2000]}}, simulation={"gravity": True})
    g_one = spec({"c_s": {"values": [1000.0, 2000.0]}}, simulation={"gravity": 1})
    g_one_f = spec({"c_s": {"values": [1000.0, 2000.0]}}, simulation={"gravity": 1.0})
    assert g_true.base.gravity is True and g_one.base.gravity == 1
    assert key(g_true) != key(g_one)  # 9.80665 m/s^2 against 1 m/s^2
    assert key(g_one) == key(g_one_f)  # the same numbers once resolved
    # integer and float spellings of the same values resolve to the same spec
    assert key(spec({"c_s": {"values": [1000, 2000]}})) == key(spec({"c_s": {"values": [1000.0, 2000.0]}}))
    # a default spelled out is the default
    assert key(spec({"c_s": {"values": [1000.0]}})) == key(spec({"c_s": {"values": [1000.0]}},
                                                                simulation={"t_end": 10.0, "initial": "rest"}))
    assert key(spec({"c_s": {"values": [1000.0]}})) != key(spec({"c_s": {"values": [1000.0]}},
                                                                simulation={"t_end": 9.0}))


def test_fingerprint_holds_the_package_version(monkeypatch):
    s = spec({"c_s": {"values": [1000.0]}})
    k = key(s)
    monkeypatch.setattr(qc, "__version__", "999.0")
    assert key(s) != k


def test_resume_after_changing_gravity_true_to_1_is_refused(tmp_path, monkeypatch):
    out = tmp_path / "o.csv"
    interrupted(spec(PARAMS, 6, chunk_size=2, simulation={"gravity": True}), out, monkeypatch, after=1)
    with pytest.raises(InputError, match="holds chunks of a different sweep"):
        sw.run_sweep(spec(PARAMS, 6, chunk_size=2, simulation={"gravity": 1}), out, progress=False)


# --------------------------------------------------------------------------- chunks
def test_damaged_truncated_and_foreign_chunks_are_recomputed(tmp_path, monkeypatch):
    s = spec(PARAMS, 14, chunk_size=3)  # chunks of 3, 3, 3, 3, 2 rows
    ref = sw.run_sweep(s, tmp_path / "ref.csv", progress=False)
    out = tmp_path / "o.csv"
    interrupted(s, out, monkeypatch, after=4)
    cdir = sw.chunk_dir(out)
    p = [cdir / f"chunk-{i:06d}.npz" for i in range(5)]
    assert [q.is_file() for q in p] == [True] * 4 + [False]
    # 0: truncated
    p[0].write_bytes(p[0].read_bytes()[:100])
    # 1: the right shape and metadata, the wrong numbers (its checksum no longer matches)
    with np.load(p[1]) as f:
        rows, meta = f["rows"].copy(), f["meta"].copy()
    rows[0, 1] *= 1.5
    with open(p[1], "wb") as fh:
        np.savez(fh, rows=rows, meta=meta)
    # 2: a valid chunk of another sweep (a different fingerprint, its own checksum right)
    other = cs.ChunkStore(tmp_path / "x.csv", "f" * 64, s_chunks(14, 3), len(sw.METRIC_COLUMNS) + 1)
    other.save(2, np.ones((3, len(sw.METRIC_COLUMNS) + 1)))
    p[2].write_bytes(other.path(2).read_bytes())
    # 3: a valid chunk of this sweep at the wrong place (chunk 0's rows under chunk 3's name)
    ok = cs.ChunkStore(tmp_path / "y.csv", json.loads((cdir / "manifest.json").read_text())["key"],
                       s_chunks(14, 3), len(sw.METRIC_COLUMNS) + 1)
    ok.save(0, ref.iloc[0:3, 2:].to_numpy(dtype=float))
    p[3].write_bytes(ok.path(0).read_bytes())
    calls = counting(monkeypatch)
    frame = sw.run_sweep(s, out, progress=False)
    assert calls == [3, 3, 3, 3, 2]  # every damaged chunk computed again, none used
    pd.testing.assert_frame_equal(frame, ref)
    assert pd.read_csv(out).to_numpy().tobytes() == pd.read_csv(tmp_path / "ref.csv").to_numpy().tobytes()


def s_chunks(n, size):
    b = list(range(0, n, size)) + [n]
    return list(zip(b[:-1], b[1:]))


def test_intact_chunks_are_used_and_verified_at_assembly(tmp_path, monkeypatch):
    """A chunk damaged after the start-up check (while the run goes on) is not mixed in."""
    s = spec(PARAMS, 9, chunk_size=3)
    ref = sw.run_sweep(s, tmp_path / "ref.csv", progress=False)
    out = tmp_path / "o.csv"
    interrupted(s, out, monkeypatch, after=1)
    chunk0 = sw.chunk_dir(out) / "chunk-000000.npz"
    real = sw.run_chunk
    calls = []

    def damaging(packed, *a):  # while chunk 1 runs, chunk 0 (checked at start-up) is overwritten
        calls.append(len(packed))
        if len(calls) == 1:
            chunk0.write_bytes(b"\x93NUMPY garbage")
        return real(packed, *a)

    monkeypatch.setattr(sw, "run_chunk", damaging)
    frame = sw.run_sweep(s, out, progress=False)
    assert calls == [3, 3, 3]  # chunks 1 and 2, then chunk 0 again at assembly
    pd.testing.assert_frame_equal(frame, ref)


def test_cleanup_deletes_only_the_files_the_manifest_lists(tmp_path, monkeypatch):
    s = spec(PARAMS, 6, chunk_size=2)
    out = tmp_path / "o.csv"
    interrupted(s, out, monkeypatch, after=1)
    cdir = sw.chunk_dir(out)
    mine = cdir / "my_notes.txt"
    mine.write_text("keep me")
    stranger = cdir / "chunk-000099.npz"  # a chunk name this sweep (3 chunks) never writes
    stranger.write_bytes(b"not mine")
    leftover = cdir / ".chunk-000001.npz.abc123.part"  # an atomic write killed before its rename
    leftover.write_bytes(b"partial")
    sw.run_sweep(s, out, progress=False)
    assert out.is_file()
    assert sorted(p.name for p in cdir.iterdir()) == ["chunk-000099.npz", "my_notes.txt"]
    assert mine.read_text() == "keep me" and stranger.read_bytes() == b"not mine"
    # with nothing foreign left the folder goes too
    mine.unlink()
    stranger.unlink()
    interrupted(s, out, monkeypatch, after=1)
    sw.run_sweep(s, out, progress=False)
    assert not cdir.exists()


# --------------------------------------------------------------------------- the lock
def test_a_second_run_on_the_same_out_is_refused_while_the_first_holds_it(tmp_path):
    out = tmp_path / "o.csv"
    with cs.OutputLock(out):
        assert cs.lock_path(out).read_text().strip() == str(__import__("os").getpid())
        with pytest.raises(InputError, match="another sweep is writing") as e:
            sw.run_sweep(spec({"c_s": {"values": [1000.0]}}), out, progress=False)
        assert "\n" not in str(e.value)
        assert not out.exists() and not sw.chunk_dir(out).exists()
    assert not cs.lock_path(out).exists()
    with cs.OutputLock(out):  # released: it can be taken again
        pass


def _slow_spec(tmp_path, name, c_max):
    """About 12 s of work on two cores (40,000 variants of 30 s), in chunks of 1,000: longer
    than the second process takes to start."""
    p = tmp_path / f"{name}.toml"
    p.write_text(f"""
[base]
scenario = "paper"
damper = "linear"
[base.simulation]
t_end = 30.0
[sweep]
samples = 40000
seed = 1
chunk_size = 1000
[parameters.k_s]
min = 15000.0
max = 40000.0
[parameters.c_s]
min = 500.0
max = {c_max}
""")
    return p


def test_two_concurrent_sweeps_on_one_out(tmp_path):
    """Sweep A runs; its chunk folder is deleted (as a refusal message advises) and
    sweep B, another study, is started on the same --out: B is refused with one line,
    A completes with its own numbers only."""
    a_spec, b_spec = _slow_spec(tmp_path, "a", 6000.0), _slow_spec(tmp_path, "b", 3000.0)
    out = tmp_path / "r.csv"
    a = subprocess.Popen([sys.executable, "-m", "quartercar", "sweep", str(a_spec), "--out", str(out),
                          "--no-progress", "--no-plot"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=ENV, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    cdir = sw.chunk_dir(out)
    deadline = time.monotonic() + 120
    while not list(cdir.glob("chunk-*")) and time.monotonic() < deadline and a.poll() is None:
        time.sleep(0.01)
    import shutil

    shutil.rmtree(cdir, ignore_errors=True)
    a_running = a.poll() is None
    b = subprocess.Popen([sys.executable, "-m", "quartercar", "sweep", str(b_spec), "--out", str(out),
                          "--no-progress", "--no-plot"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=ENV)
    b_out, b_err = b.communicate(timeout=300)
    a_out, a_err = a.communicate(timeout=300)
    assert a.returncode == 0, a_err
    if not a_running:  # pragma: no cover - a machine so fast that A ended within its first chunk
        pytest.skip("sweep A ended before sweep B was started")
    assert b.returncode == 2, b_err
    b = subprocess.CompletedProcess(b.args, b.returncode, b_out, b_err)
    lines = b.stderr.strip().splitlines()
    assert len(lines) == 1 and "another sweep is writing" in lines[0] and str(out) in lines[0], b.stderr
    done = pd.read_csv(out)
    sa = sw.load_spec(a_spec)
    design = sa.design()
    assert len(done) == 40000 and (done["status"] == 0).all()
    np.testing.assert_array_equal(done["c_s"].to_numpy(), design["c_s"])
    for i in (0, 999, 1000, 20000, 39999):  # rows of the deleted first chunk, of later ones, of the last
        car, law = sw.design_objects(sa.base, design, i)
        m = qc.simulate(car, law, sa.base.road, sa.base.t_end).metrics()
        assert done.loc[i, "rms_body_acc"] == pytest.approx(m["rms_body_acc"], rel=1e-9), i
    assert not cdir.exists() and not cs.lock_path(out).exists()


def test_chunk_path_that_is_a_file_is_refused(tmp_path):
    out = tmp_path / "r.csv"
    sw.chunk_dir(out).write_text("a file of mine")
    r = cli("sweep", str(ROOT / "examples" / "sweep_linear.toml"), "--samples", "4", "--out", str(out),
            "--no-progress", "--no-plot")
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "is not a folder" in lines[0] and str(sw.chunk_dir(out)) in lines[0], r.stderr
    assert sw.chunk_dir(out).read_text() == "a file of mine" and not out.exists()


def test_out_in_new_folders_is_created_and_removed_again_on_refusal(tmp_path):
    s = spec({"c_s": {"values": [1000.0]}})
    out = tmp_path / "a" / "b" / "r.csv"
    sw.run_sweep(s, out, progress=False)
    assert out.is_file() and sorted(p.name for p in out.parent.iterdir()) == ["r.csv"]
    refused = tmp_path / "c" / "d" / "r.csv"
    with pytest.raises(InputError, match="'--scheduler' must be a TCP address"):
        sw.run_sweep(s, refused, scheduler="localhost", progress=False)
    assert not (tmp_path / "c").exists()  # nothing left behind by a refusal
    folder = tmp_path / "dir.csv"
    folder.mkdir()
    with pytest.raises(InputError, match="'--out' must name a file"):
        sw.run_sweep(s, folder, progress=False)
