"""The ride study (quartercar.studies.ride and ``quartercar ride``).

References compared against:
- single runs: :func:`quartercar.simulate` of the same damper, road, speed and
  seed, evaluated by :func:`quartercar.comfort.ride_metrics` (the batch, its
  chunking and the vectorised evaluation must not change a number);
- the exact spectral integral of the linear car on an ISO 8608 road,
  ``integral G_d(n) |H(n U)|^2 |W(n U)|^2 sinc^4(n dx) dn`` over the class's band,
  with H from an impedance solve of Eq. 6-7 written here;
- the a_w of the 2 ms output grid against the 1 ms grid.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import integrate, signal

import quartercar as qc
from quartercar import comfort
from quartercar.errors import InputError
from quartercar.studies import ride as rd
from conftest import PKG_PATH

ROOT = Path(__file__).resolve().parents[1]
MAXWELL = qc.dampers.from_dict({"type": "maxwell", "backbone": [124.5, 956.7, 342.7, 23.14, -77.14],
                                "k_h": 298620.0})


def _laws():
    return {"linear": qc.dampers.Linear(1500.0), "piecewise": qc.dampers.Piecewise((2775.0, 1875.0), (1665.0, 643.0)),
            "maxwell": MAXWELL}


def test_rows_equal_single_simulations_with_ride_metrics(car):
    """Every row (memoryless and hysteresis laws mixed in one chunk, a random and a fixed road) equals
    ride_metrics of one simulate() of that damper, road, speed and seed on the same output grid."""
    hump = qc.roads.speed_hump(start=5.0)
    laws = _laws()
    frame = rd.ride(laws, ["C", hump], [40.0, 70.0], seeds=[3, 7], length=150.0, settle=1.0, chunk_size=5)
    assert len(frame) == 3 * 2 * (2 + 1)
    assert list(frame.columns) == list(rd.COLUMNS)
    assert (frame["status"] == 0).all()
    assert frame.loc[frame["road"] == "speed-hump", "seed"].isna().all()
    assert set(frame.loc[frame["road"] == "iso8608-C", "seed"]) == {3, 7}
    for r in frame.itertuples():
        v = r.speed_kmh / 3.6
        if r.road == "iso8608-C":  # the run-in: the road's own last RUN_IN * v metres first, not evaluated
            z = qc.roads.iso8608("C", 150.0, seed=int(r.seed)).elevation(0.05 * np.arange(3001))
            m = int(np.ceil(rd.RUN_IN * v / 0.05))
            zr = np.concatenate([z[-m:], z])
            road = qc.roads.Profile(0.05 * np.arange(zr.size), zr - zr[0]).at_speed(v)
            t0, t1 = m * 0.05 / v, road.duration + 1.0
        else:
            road = hump.at_speed(v)
            t0, t1 = 0.0, road.duration + 1.0
        assert r.duration == pytest.approx(t1 - t0, rel=1e-12)
        res = qc.simulate(car, laws[r.damper], road, t1, dt_out=rd.DT_OUT)
        ref = comfort.ride_metrics(res, car, window=(t0, t1))
        for name in rd.METRICS:
            assert getattr(r, name) == pytest.approx(ref[name], rel=1e-12, abs=1e-15), (r.damper, r.road, name)
        assert r.comfort == ref["comfort"]
        assert (r.method == "basic") == ref["basic_method_sufficient"]


def _receptance(car, c, f):
    """Body acceleration and dynamic tyre force per metre of road at f (Hz): Eq. 6-7 as a 2x2 impedance solve."""
    ms, mu, ks, kt, ct = car.m_s, car.m_u, car.k_s, car.k_t, car.c_t
    w = 2 * np.pi * f
    m = np.array([[-ms * w * w + 1j * w * c + ks, -(1j * w * c + ks)],
                  [-(1j * w * c + ks), -mu * w * w + 1j * w * (c + ct) + ks + kt]])
    xs, xu = np.linalg.solve(m, np.array([0.0, kt + 1j * w * ct]))
    return -w * w * xs, (kt + 1j * w * ct) * (1.0 - xu)


def test_linear_car_seed_mean_against_the_exact_spectral_integral(car):
    """Seed-mean a_w and dtl of the linear car on ISO 8608 class C against the exact spectral integral.

    E[y^2] = integral over the class's band of G_d(n) sum_m sinc^4(n dx + m) |H(|n + m/dx| U)|^2 (|W|^2) dn:
    the road as driven is the linear interpolation of samples dx apart, whose line at n is attenuated by
    sinc^2(n dx) and repeated (images) at n + m/dx; W is the digital weighting at the output rate (its gain
    at an image is that of the alias the samples see). The seeds differ only in the phases, so the spread
    is small; the floor covers what the integral leaves out (the output grid's rectangle rule and the
    remains of the run-in's start from rest: 1.5e-5 for a_w and 7e-5 for dtl measured).
    """
    c, dx, fs = 1500.0, 0.05, 1.0 / rd.DT_OUT
    lo, hi = qc.roads.ISO8608_BAND
    sos = comfort.weighting_sos("Wk", fs)
    load = (car.m_s + car.m_u) * 9.80665
    frame = rd.ride({"linear": qc.dampers.Linear(c)}, ["C"], [40.0, 80.0], seeds=8, length=1000.0, car=car)
    assert (frame["airborne_time"] == 0.0).all()
    for v_kmh, g in frame.groupby("speed_kmh"):
        v = v_kmh / 3.6

        def integrand(n, kind):
            total = 0.0
            for m in (-2, -1, 0, 1, 2):
                f = abs(n + m / dx) * v
                h = _receptance(car, c, f)[kind]
                w2 = abs(signal.sosfreqz(sos, worN=[f], fs=fs)[1][0]) ** 2 if kind == 0 else 1.0
                total += np.sinc(n * dx + m) ** 4 * abs(h) ** 2 * w2
            return qc.roads.iso8608_psd("C", n) * total

        modes = [f / v for f in car.undamped_natural_frequencies()]
        exact = [np.sqrt(integrate.quad(integrand, lo, hi, args=(k,), points=modes, limit=500, epsrel=1e-10)[0])
                 for k in (0, 1)]
        exact[1] /= load
        for q, ex in zip(("a_w", "dtl"), exact):
            x = g[q].to_numpy()
            sem = x.std(ddof=1) / np.sqrt(x.size)
            assert sem < 1e-4 * ex  # the spread is small, so the check has teeth
            assert abs(x.mean() - ex) < 3.0 * sem + 1.5e-4 * ex, (v_kmh, q, x.mean() / ex - 1.0)


def test_the_run_in_removes_the_start_from_rest(car):
    """Without the run-in the car starts at rest on the road and a_w comes out low (the missing transient)."""
    laws = {"linear": qc.dampers.Linear(1500.0)}
    warm = rd.ride(laws, ["C"], [80.0], seeds=4, length=500.0, car=car)
    cold = rd.ride(laws, ["C"], [80.0], seeds=4, length=500.0, car=car, run_in=0.0)
    assert (warm["duration"] == cold["duration"]).all()
    assert (cold["a_w"] / warm["a_w"]).mean() < 1.0 - 5e-4


def test_two_millisecond_grid_against_the_one_millisecond_grid(car):
    """The 2 ms output grid (500 Hz) gives the metrics of the 1 ms grid (measured apart: a_w 2.5e-5, VDV 4.6e-5,
    dtl 3.4e-5, RMS travel 8e-7)."""
    laws = {"piecewise": qc.dampers.Piecewise((2775.0, 1875.0), (1665.0, 643.0))}
    fine = rd.ride(laws, ["D"], [100.0], seeds=[2], length=800.0, car=car, dt_out=1e-3)
    coarse = rd.ride(laws, ["D"], [100.0], seeds=[2], length=800.0, car=car)
    for q, tol in (("a_w", 1e-4), ("vdv", 1e-4), ("dtl", 1e-4), ("rms_susp_defl", 1e-5)):
        assert coarse.loc[0, q] == pytest.approx(fine.loc[0, q], rel=tol), q


def test_library_refusals():
    laws = {"linear": qc.dampers.Linear(1500.0)}
    for kw, match in (({"roads": ["Q"]}, "roads\\[0\\]"), ({"speeds_kmh": [40, -1]}, "speeds_kmh"),
                      ({"seeds": 0}, "seeds"), ({"dt_out": 5e-3}, "dt_out"), ({"length": -1.0}, "length"),
                      ({"dampers": {"x": 3}}, "dampers\\['x'\\]"), ({"chunk_size": 0}, "chunk_size"),
                      ({"weighting": "Wz"}, "weighting")):
        args = {"dampers": laws, "roads": ["C"], "speeds_kmh": [40.0], "seeds": 1, "length": 100.0, **kw}
        with pytest.raises(InputError, match=match):
            rd.ride(args.pop("dampers"), args.pop("roads"), args.pop("speeds_kmh"), **args)


# -- the command ---------------------------------------------------------------------------------------------------


def test_cli_writes_the_folder(cli, tmp_path, figures):
    out = tmp_path / "ride"
    r = cli("ride", "--damper", "linear,piecewise", "--road-class", "C,D", "--speeds", "40,90", "--length", "150",
            "--seeds", "3", "--out", out)
    assert r.returncode == 0, r.stderr
    frame = pd.read_csv(out / "ride.csv")
    assert len(frame) == 2 * 2 * 2 * 3
    for col in ("damper", "road_class", "speed_kmh", "seed", "a_w", "vdv", "mtvv", "crest_factor", "rms_body_acc",
                "dtl", "airborne_time", "rms_susp_defl"):
        assert col in frame.columns
    assert frame.groupby(["damper", "road_class", "speed_kmh"])["seed"].apply(lambda x: sorted(x) == [0, 1, 2]).all()
    assert (frame["status"] == 0).all() and frame["a_w"].gt(0).all()
    for name, q in (("a_w_speed.png", "a_w"), ("dtl_speed.png", "dtl")):  # a panel a road, a line a damper:
        mean = frame.groupby(["road", "damper", "speed_kmh"], sort=False)[q].mean()  # the mean over seeds
        axes = figures[name].axes
        assert [ax.get_title() for ax in axes] == list(dict.fromkeys(frame["road"]))
        for ax in axes:
            for bars, damper in zip(ax.containers, ("linear", "piecewise"), strict=True):
                x, y = bars.lines[0].get_data()
                np.testing.assert_allclose(np.asarray(y, float), mean[ax.get_title(), damper].loc[np.asarray(x, float)]
                                           .to_numpy(float), rtol=1e-9)
    assert (out / "comfort_road_holding.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (out / "report.md").read_text()
    assert "Ranked by comfort" in text and "Ranked by road holding" in text and "iso8608-D" in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ride"]  # no temporary folder left
    # plain progress lines when stderr is not a terminal
    assert "ride: 24/24 runs (100 %)" in r.stderr
    # a non-empty folder is refused without --force, replaced with it
    again = cli("ride", "--road-class", "C", "--speeds", "60", "--length", "100", "--seeds", "1", "--out", out)
    assert again.returncode == 2 and "not empty" in again.stderr and len(pd.read_csv(out / "ride.csv")) == 24
    forced = cli("ride", "--road-class", "C", "--speeds", "60", "--length", "100", "--seeds", "1", "--out", out,
                 "--force", "--no-progress")
    assert forced.returncode == 0 and len(pd.read_csv(out / "ride.csv")) == 1 and forced.stderr == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ride"]


def test_cli_scenario_obstacle_and_profile_file(cli, tmp_path):
    sc = tmp_path / "two.toml"
    sc.write_text('[car]\nm_s = 400.0\n[dampers.soft]\ntype = "linear"\nc = 1000.0\n'
                  '[dampers.firm]\ntype = "linear"\nc = 3000.0\n')
    r = cli("ride", "--scenario", sc, "--road", "hump", "--speeds", "20,30", "--out", tmp_path / "hump")
    assert r.returncode == 0, r.stderr
    f = pd.read_csv(tmp_path / "hump" / "ride.csv")
    assert list(f["damper"]) == ["soft", "soft", "firm", "firm"] and f["seed"].isna().all()
    road = qc.roads.speed_hump(start=10.0).at_speed(20.0 / 3.6)
    res = qc.simulate(qc.QuarterCar(400.0, 50.0, 26400.0, 220000.0), qc.dampers.Linear(1000.0), road,
                      road.duration + 3.0, dt_out=rd.DT_OUT)
    assert f.loc[0, "vdv"] == pytest.approx(comfort.ride_metrics(res, qc.QuarterCar(400.0, 50.0, 26400.0,
                                                                                   220000.0))["vdv"], rel=1e-9)
    prof = tmp_path / "measured.csv"
    s = np.arange(0, 200.0, 0.1)
    pd.DataFrame({"distance": s, "elevation": 0.004 * np.sin(2 * np.pi * s / 7.0)}).to_csv(prof, index=False)
    r = cli("ride", "--road-file", prof, "--speeds", "50", "--out", tmp_path / "m")
    assert r.returncode == 0, r.stderr
    f = pd.read_csv(tmp_path / "m" / "ride.csv")
    assert list(f["road"]) == ["measured"] and len(f) == 1


@pytest.mark.parametrize("args, match", [
    (["--road-class", "Q"], "'--road-class' must be ISO 8608 classes"),
    (["--speeds", "40,fast"], "'--speeds'"),
    (["--speeds", "0"], "speeds_kmh"),
    (["--damper", "linear,linear"], "'--damper' names a law twice"),
    (["--road", "hump", "--seeds", "3"], "'--seeds' does not apply to --road hump"),
    (["--road", "paper-bump"], "road in space"),
    (["--speed-kmh", "50"], "use --speeds"),
    (["--road-class", "C", "--hump-height", "0.1"], "'--hump-height' does not apply"),
    (["--dt-out", "0.004"], "dt_out"),
    (["--scheduler", "nonsense"], "'--scheduler' must be a TCP address"),
])
def test_cli_refusals_in_process(cli, tmp_path, args, match):
    out = tmp_path / "r"
    r = cli("ride", "--length", "100", "--seeds", "1", *args, "--out", out) if "--seeds" not in args and \
        "--road" not in args else cli("ride", *args, "--out", out)
    assert r.returncode == 2
    assert match in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_bad_input_subprocess_one_line_exit_2_no_folder(tmp_path):
    env = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}
    sc = tmp_path / "s.toml"
    sc.write_text('[dampers.a]\ntype = "linear"\nc = 1000.0\n')
    for args, match in ((["--road-class", "C", "--road-file", str(tmp_path / "none.csv")], "--road-class"),
                        (["--scenario", str(sc), "--c-s", "900"], "'--c-s' does not apply with --scenario")):
        out = tmp_path / "out"
        p = subprocess.run([sys.executable, "-m", "quartercar", "ride", *args, "--out", str(out)],
                           capture_output=True, text=True, env=env, timeout=120, cwd=tmp_path)
        assert p.returncode == 2, p.stderr
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("quartercar ride: error:") and match in lines[0]
        assert not out.exists() and p.stdout == ""


def test_dask_scheduler_gives_the_local_numbers():
    distributed = pytest.importorskip("distributed")
    laws = {"linear": qc.dampers.Linear(1500.0), "piecewise": qc.dampers.Piecewise((2775.0, 1875.0), (1665.0, 643.0))}
    local = rd.ride(laws, ["C"], [40.0, 80.0], seeds=2, length=120.0, chunk_size=3)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=40) as cluster:
        remote = rd.ride(laws, ["C"], [40.0, 80.0], seeds=2, length=120.0, chunk_size=3,
                         scheduler=cluster.scheduler_address)
    pd.testing.assert_frame_equal(local, remote, check_exact=True)


def test_report_ranks_by_the_means_and_puts_dampers_with_failed_runs_last():
    rows = []
    for d, base, fail in (("a", 0.9, False), ("b", 0.5, True), ("c", 0.7, False)):
        for v in (40.0, 80.0):
            for s in (0, 1):
                bad = fail and v == 80.0
                rows.append({"damper": d, "road": "iso8608-C", "road_class": "C", "speed_kmh": v, "seed": s,
                             "a_w": np.nan if bad else base * v / 40.0 + 0.01 * s,
                             "dtl": np.nan if bad else 0.3 - base / 10 + 0.001 * s, "airborne_time": 0.0,
                             "method": "basic", "status": 2 if bad else 0})
    text = rd.report(pd.DataFrame(rows))
    comfort_table = text.split("Ranked by comfort")[1].split("Ranked by road holding")[0]
    ranks = [line.split("|")[2].strip() for line in comfort_table.splitlines() if line.startswith("| ") and
             line.split("|")[1].strip().isdigit()]
    assert ranks == ["c", "a", "b"]
    assert "| 1 | c | 1.055 | 0.0071 | 0.7 - 1.41 | 4 / 4 |" in comfort_table  # mean, mean seed sd, range
    assert "2 / 4" in comfort_table and "**2 run(s) failed**" in text
