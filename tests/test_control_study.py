"""The controller study (issue 19, "Study"): quartercar.studies.control and ``quartercar control``."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import PKG_PATH, drawn_png

import quartercar as qc
from quartercar import comfort
from quartercar.cli import main
from quartercar.studies import control as ctl
from quartercar.studies import ride as rd

pytest.importorskip("control")  # the LQR controller needs python-control (the optional extra)



@pytest.fixture(scope="module")
def car():
    return qc.QuarterCar.paper()


@pytest.fixture(scope="module")
def frame(car):
    return ctl.compare(None, ["C"], [60.0], seeds=[1], length=100.0, car=car)


def test_rows_and_columns(frame):
    names = list(ctl.default_controllers())
    assert names == ["passive-piecewise", "passive-linear", "skyhook", "skyhook-on-off", "groundhook", "hybrid",
                     "add", "ideal-skyhook", "lqr"]
    assert list(frame.columns) == list(ctl.COLUMNS)
    assert len(frame) == len(names) * 3  # one ISO road (one seed, one speed), the paper bump, the hump at 60 km/h
    assert (frame["status"] == 0).all()
    for road, n_speeds in (("iso8608-C", 1), ("paper-bump", 1), ("speed-hump", 1)):
        sub = frame[frame["road"] == road]
        assert list(sub["controller"]) == names * n_speeds
    iso, obs = frame[frame["road_class"] == "C"], frame[frame["road_class"] == ""]
    assert iso[ctl.PEAK].isna().all() and (iso["seed"] == 1).all()
    assert np.isfinite(obs[ctl.PEAK]).all() and obs["seed"].isna().all()
    assert frame.loc[frame["road"] == "paper-bump", "speed_kmh"].isna().all()
    # the semi-active laws stay between the passive extremes' force range, so all metrics are finite
    assert np.isfinite(frame[["a_w", "dtl", "rms_susp_defl", "peak_rebound", "peak_compression"]].to_numpy()).all()


@pytest.mark.parametrize("name", ["skyhook", "lqr"])
def test_a_random_road_row_equals_one_simulation(frame, car, name):
    """The row equals comfort.ride_metrics of one simulate() of the same law on the same road (with ride's run-in)."""
    law = ctl.default_controllers(car)[name]
    r = frame[(frame["controller"] == name) & (frame["road"] == "iso8608-C")].iloc[0]
    v = 60.0 / 3.6
    z = qc.roads.iso8608("C", 100.0, seed=1).elevation(0.05 * np.arange(2001))
    m = int(np.ceil(rd.RUN_IN * v / 0.05))
    zr = np.concatenate([z[-m:], z])
    road = qc.roads.Profile(0.05 * np.arange(zr.size), zr - zr[0]).at_speed(v)
    t0, t1 = m * 0.05 / v, road.duration
    ref = comfort.ride_metrics(qc.simulate(car, law, road, t1, dt_out=rd.DT_OUT), car, window=(t0, t1))
    for q in rd.METRICS:
        assert r[q] == pytest.approx(ref[q], rel=1e-12, abs=1e-15), q


def test_an_obstacle_row_equals_one_simulation(frame, car):
    law = ctl.default_controllers(car)["hybrid"]
    r = frame[(frame["controller"] == "hybrid") & (frame["road"] == "paper-bump")].iloc[0]
    res = qc.simulate(car, law, qc.roads.paper_bump(), 3.25 + ctl.SETTLE, dt_out=rd.DT_OUT)
    ref = comfort.ride_metrics(res, car)
    assert r["duration"] == 3.25 + ctl.SETTLE
    for q in ("a_w", "dtl", "rms_susp_defl", "peak_rebound", "peak_compression"):
        assert r[q] == pytest.approx(ref[q], rel=1e-12), q
    assert r[ctl.PEAK] == pytest.approx(np.max(np.abs(res.body_acc)), rel=1e-12)


def test_hybrid_at_alpha_half_with_equal_gains_is_a_linear_damper(car):
    """Its wanted force 0.5 c (x_s' - x_u') lies inside [c_min v, c_max v] always: the row equals Linear(2500)'s."""
    f = ctl.compare({"hybrid": ctl.default_controllers(car)["hybrid"], "lin": qc.dampers.Linear(2500.0)}, ["C"],
                    [80.0], seeds=[2], length=80.0, car=car, obstacles=False)
    for q in ("a_w", "dtl", "rms_susp_defl", "peak_rebound"):
        assert f.loc[0, q] == pytest.approx(f.loc[1, q], rel=1e-12), q


def test_ideal_skyhook_transmissibility_against_its_closed_form(car):
    """|x_s''/x_r| of f = c_p (x_s' - x_u') + c_sky x_s' by Cramer's rule on the 2x2 impedance (c_t = 0)."""
    laws = ctl.default_controllers(car)
    frf = ctl.transmissibility(laws, car, stepped=False)
    d = frf[frf["controller"] == "ideal-skyhook"]
    assert set(d["method"]) == {"analytic"}
    assert set(frf["controller"]) == {"passive-linear", "ideal-skyhook", "lqr"}  # the rest needs the stepped sine
    f = d["freq_hz"].to_numpy()
    assert f.size == 20 and f[0] == pytest.approx(0.5) and f[-1] == pytest.approx(20.0)
    ms, mu, ks, kt = car.m_s, car.m_u, car.k_s, car.k_t
    cp, csky = ctl.C_MIN, ctl.C_HOOK
    w = 2 * np.pi * f
    s = 1j * w
    # body: ms s^2 Xs + (cp s + ks)(Xs - Xu) + csky s Xs = 0; wheel: mu s^2 Xu - (cp s + ks)(Xs - Xu) - csky s Xs
    # + kt (Xu - Xr) = 0
    a11, a12 = ms * s**2 + cp * s + ks + csky * s, -(cp * s + ks)
    a21, a22 = -(cp * s + ks) - csky * s, mu * s**2 + cp * s + ks + kt
    xs = (0.0 * a22 - a12 * kt) / (a11 * a22 - a12 * a21)
    np.testing.assert_allclose(d["gain"].to_numpy(), np.abs(s**2 * xs), rtol=1e-12)


def test_stepped_sine_transmissibility_of_a_linear_law_matches_the_analytic_one(car):
    """The stepped sine the semi-active laws get reproduces the analytic FRF of a linear law on the same grid."""
    frf = ctl.transmissibility({"lin": qc.dampers.Linear(3500.0)}, car)
    f = frf["freq_hz"].to_numpy()
    sine = qc.frequency.stepped_sine(car, qc.dampers.Linear(3500.0), f, 0.005, settle=5.0)
    np.testing.assert_allclose(sine.gain("body_acc"), frf["gain"].to_numpy(), rtol=1e-7)


def test_cli_writes_the_folder(tmp_path, capsys):
    out = tmp_path / "control"
    code = main(["control", "--speeds", "60", "--seeds", "1", "--length", "100", "--no-stepped-sine",
                 "--no-progress", "--out", str(out)])
    assert code == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(ctl.FILES.values())
    assert [p.name for p in tmp_path.iterdir()] == ["control"]  # no temporary folder left
    for png in ("comfort_road_holding.png", "transmissibility.png"):
        drawn_png(out / png)
    import pandas as pd

    f = pd.read_csv(out / "control.csv")
    assert list(f.columns) == list(ctl.COLUMNS) and len(f) == 27
    text = (out / "report.md").read_text()
    best = f[f["road_class"] == "C"].sort_values("a_w")["controller"].iloc[0]
    assert f"| 1 | {best} |" in text
    assert "ideal-skyhook" in capsys.readouterr().out


def test_cli_refuses_an_option_that_does_not_apply(tmp_path):
    out = tmp_path / "x"
    env = {**os.environ, "PYTHONPATH": PKG_PATH}
    p = subprocess.run([sys.executable, "-m", "quartercar", "control", "--no-obstacles", "--hump-height", "0.05",
                        "--out", str(out)], capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [
        "quartercar control: error: The option '--hump-height' does not apply with --no-obstacles."]
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, text", [
    (["--seeds", "0"], "'--seeds' must be a positive integer"),
    (["--no-stepped-sine", "--sine-amplitude", "0.01"], "'--sine-amplitude' does not apply"),
    (["--road-class", "Q"], "ISO 8608 class"),
    (["--speeds", "60,x"], "'--speeds'"),
])
def test_cli_refusals_in_process(tmp_path, capsys, args, text):
    out = tmp_path / "x"
    assert main(["control", *args, "--length", "50", "--no-progress", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and text in err[0]
    assert not out.exists()


def test_scenario_laws_replace_the_defaults(tmp_path):
    sc = tmp_path / "s.toml"
    sc.write_text('[car]\nm_s = 400.0\n[dampers.soft]\ntype = "linear"\nc = 1500.0\n'
                  '[dampers.sky]\ntype = "skyhook"\nc_sky = 4000.0\nc_min = 300.0\nc_max = 4000.0\n')
    out = tmp_path / "o"
    assert main(["control", "--scenario", str(sc), "--speeds", "60", "--seeds", "1", "--length", "60",
                 "--no-obstacles", "--no-progress", "--out", str(out)]) == 0
    import pandas as pd

    f = pd.read_csv(out / "control.csv")
    assert list(f["controller"]) == ["soft", "sky"]
    car = qc.QuarterCar(400.0, 50.0, 26400.0, 220000.0)
    ref = rd.ride({"soft": qc.dampers.Linear(1500.0)}, ["C"], [60.0], seeds=1, length=60.0, car=car)
    assert f.loc[0, "a_w"] == pytest.approx(ref.loc[0, "a_w"], rel=1e-9)
    assert math.isfinite(f.loc[1, "a_w"])
