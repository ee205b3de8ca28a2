"""Bounds and data checks of dyno, frf and fit: one line and exit 2, never a traceback or a partial set."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import PKG_PATH, drawn_png

import quartercar as qc
from quartercar import dyno
from quartercar import frequency as fq
from quartercar.dampers import fit as qfit
from quartercar.errors import InputError

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args, cwd=None, timeout=300):
    env = {**os.environ, "PYTHONPATH": PKG_PATH}
    return subprocess.run([sys.executable, "-m", "quartercar", *map(str, args)], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=timeout)


def one_line_refusal(p, *words):
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    for w in words:
        assert w in p.stderr, p.stderr


# ------------------------------------------------------------------ dyno
@pytest.mark.parametrize("args, words", [
    (["--stroke", "1e300"], ("'--stroke'", "between 1e-06 and 1 m")),
    (["--stroke", "1e-300"], ("'--stroke'", "between 1e-06 and 1 m")),
    (["--stroke", "0.5", "--freq", "100"], ("peak velocity", "100 m/s")),
    (["--freq", "1e-300"], ("'--freq'", "between 0.001 and 1000 Hz")),
    (["--samples-per-cycle", "100000000"], ("1,000,000", "GB")),
    (["--samples-per-cycle", "4"], ("'--samples-per-cycle'", ">= 16")),
])
def test_dyno_bounds(tmp_path, args, words):
    one_line_refusal(run_cli("dyno", *args, "--out", "rig", cwd=tmp_path), *words)
    assert list(tmp_path.iterdir()) == []  # no partial rig/


def test_dyno_internal_time_scale_bound_names_the_memory():
    stiff = qc.dampers.Maxwell([0.0, 1500.0], 1e15)  # relaxation time c / k_h = 1.5e-12 s
    with pytest.raises(InputError, match=r"internal time scale needs .* samples per cycle .* GB"):
        dyno.plan(stiff, 0.05, 1.0)
    n = dyno.plan(qc.dampers.Maxwell([0.0, 1500.0], 1e5), 0.05, 1.0)
    assert n >= 2000 and n <= dyno.MAX_SAMPLES_PER_CYCLE


# ------------------------------------------------------------------ frf
@pytest.mark.parametrize("args, words", [
    (["--method", "random", "--seed", "-1"], ("'--seed'", "non-negative")),
    (["--points", "100000000"], ("'--points'", "10,000", "GB")),
    (["--method", "random", "--duration", "1e9"], ("random-road record", "GB")),
])
def test_frf_bounds(tmp_path, args, words):
    one_line_refusal(run_cli("frf", *args, "--out", "o", cwd=tmp_path), *words)
    assert list(tmp_path.iterdir()) == []


def test_stepped_sine_progress_and_partial_result(tmp_path):
    # Eq. 5's polynomial at 30 mm drives the damper beyond its fitted range near wheel hop: that run fails
    p = run_cli("frf", "--damper", "polynomial", "--method", "stepped-sine", "--amplitude", "0.03", "--points", "8",
                "--f-min", "1", "--f-max", "16", "--out", "o", cwd=tmp_path)
    assert p.returncode == 1 and "Traceback" not in p.stderr
    steps = [ln for ln in p.stderr.splitlines() if ln.startswith("stepped sine: ")]
    assert [s.split()[2] for s in steps] == [f"{i}/8" for i in range(1, 9)]  # a line per step, not a tty
    assert "failed at 1 of 8 frequencies (10.77 Hz)" in p.stderr
    df = pd.read_csv(tmp_path / "o" / "frf.csv")
    assert len(df) == 8 and df["failed"].tolist() == [False] * 6 + [True, False]
    assert df.loc[df["failed"], "body_acc_gain"].isna().all()
    ok = ~df["failed"]
    assert np.isfinite(df.loc[ok, "body_acc_gain"]).all()
    # the rows that ran match a run of those frequencies alone (no mix-up when the steps are joined)
    ref = fq.stepped_sine(qc.QuarterCar.paper(), qc.dampers.Polynomial.paper(), df.loc[ok, "freq_hz"].to_numpy(),
                          0.03, settle=fq.settle_time(qc.QuarterCar.paper(), qc.dampers.Polynomial.paper()))
    np.testing.assert_allclose(df.loc[ok, "body_acc_gain"], ref.gain("body_acc"), rtol=1e-9)
    drawn_png(tmp_path / "o" / "frf.png", aspect=(2.0, 3.5))  # gain over phase for 3 outputs side by side


# ------------------------------------------------------------------ fit: the data's conditioning
def _fv(path, v, f):
    path.write_text("velocity,force\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(v, f)))
    return path


def _loops(path, t, x, f):
    path.write_text("t,displacement,force\n" + "".join(f"{float(a)!r},{float(b)!r},{float(c)!r}\n"
                                                       for a, b, c in zip(t, x, f)))
    return path


V = np.linspace(-1.0, 1.0, 41)
T = np.linspace(0.0, 2.0, 401)
X = 0.02 * np.sin(2 * np.pi * T)
FX = 1500.0 * 0.02 * 2 * np.pi * np.cos(2 * np.pi * T)

FV_CASES = {
    "huge": ((V * 1e300, V * 1e300), "velocities reach 1e+300 m/s"),
    "huge_force": ((V, V * 1e306), "forces reach 1e+306 N"),
    "zero_force": ((V, 0 * V), "force is zero at every point"),
    "constant_velocity": ((0 * V + 0.3, V * 1e3), "velocities span only 0 m/s"),
    "tiny": ((V * 1e-300, V * 1e-300), "velocities span only 2e-300 m/s"),
}


@pytest.mark.parametrize("model", ["linear", "piecewise", "polynomial", "lookup"])
@pytest.mark.parametrize("case", sorted(FV_CASES))
def test_fit_degenerate_force_velocity_data(tmp_path, case, model):
    (v, f), words = FV_CASES[case]
    data = _fv(tmp_path / "d.csv", v, f)
    one_line_refusal(run_cli("fit", data, "--model", model, "--save", tmp_path / "law.json"), words)
    assert not (tmp_path / "law.json").exists()


LOOP_CASES = {
    "constant_displacement": ((T, 0 * T + 0.01, FX), "displacement spans only 0 m"),
    "zero_force": ((T, X, 0 * T), "force is zero at every point"),
    "huge_displacement": ((T, X * 1e300, FX), "displacements reach"),
    "huge_force": ((T, X, FX * 1e300), "forces reach"),
    "tiny_displacement": ((T, X * 1e-300, FX), "displacement spans only"),
}


@pytest.mark.parametrize("model", ["maxwell", "bouc-wen", "hysteresis-table"])
@pytest.mark.parametrize("case", sorted(LOOP_CASES))
def test_fit_degenerate_loops(tmp_path, case, model):
    cols, words = LOOP_CASES[case]
    data = _loops(tmp_path / "loops.csv", *cols)
    one_line_refusal(run_cli("fit", data, "--model", model), words)


def test_fit_well_conditioned_data_still_fits():
    # the bounds must not refuse real data: a linear law at the edges of the accepted ranges
    for scale in (2 * qfit.MIN_SPEED_SPAN, 0.5 * qfit.MAX_SPEED):
        r = qfit.fit_linear(V * scale, 1500.0 * V * scale)
        assert r.law.c == pytest.approx(1500.0, rel=1e-12)
    assert math.isfinite(qfit.fit_polynomial(V * 900.0, 2.0 * V * 900.0, 8).r2)


def test_loop_fit_json_output_unchanged(tmp_path):
    data = _loops(tmp_path / "loops.csv", T, X, FX)
    p = run_cli("fit", data, "--model", "hysteresis-table", "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["r2"] > 0.99
