"""Sweeps: spec parsing, design, direct packing against object packing, agreement
with single runs, bad specs, resume after an interruption."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import PKG_PATH, drawn_png, interrupt_chunks

import quartercar as qc
from quartercar.batch import METRIC_COLUMNS, metrics_frame, pack, run_packed
from quartercar.errors import InputError
from quartercar.simulate import initial_state
from quartercar.studies import sweep as sw

ROOT = Path(__file__).resolve().parents[1]


def spec(params, samples=None, damper="linear", **sweep_tbl):
    tbl = dict(sweep_tbl)
    if samples is not None:
        tbl["samples"] = samples
    return sw.spec_from_dict({"base": {"scenario": "paper", "damper": damper}, "sweep": tbl, "parameters": params})


def cli(*args, cwd=None):
    env = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}
    return subprocess.run([sys.executable, "-m", "quartercar", *args], capture_output=True, text=True, env=env,
                          cwd=cwd, timeout=300)


# --------------------------------------------------------------------------- design
def test_grid_is_full_factorial_first_parameter_slowest():
    s = spec({"m_s": {"values": [400.0, 476.0]}, "c_s": {"min": 1000.0, "max": 3000.0, "count": 3}})
    d = s.design()
    assert len(s) == 6
    np.testing.assert_array_equal(d["m_s"], [400, 400, 400, 476, 476, 476])
    np.testing.assert_array_equal(d["c_s"], [1000, 2000, 3000] * 2)


def test_latin_hypercube_is_stratified_seeded_and_within_bounds():
    s = spec({"k_s": {"min": 15e3, "max": 40e3}, "c_s": {"min": 500.0, "max": 6000.0, "log": True}}, 200, seed=7)
    d = s.design()
    # Latin hypercube: each of the 200 equal strata of every dimension holds exactly one point
    u_k = (d["k_s"] - 15e3) / 25e3
    u_c = np.log(d["c_s"] / 500.0) / np.log(6000.0 / 500.0)
    for u in (u_k, u_c):
        assert np.all((u >= 0) & (u < 1))
        np.testing.assert_array_equal(np.sort(np.floor(u * 200)), np.arange(200))
    np.testing.assert_array_equal(spec(s.raw["parameters"], 200, seed=7).design()["k_s"], d["k_s"])
    assert not np.array_equal(spec(s.raw["parameters"], 200, seed=8).design()["k_s"], d["k_s"])


def test_grid_times_samples():
    s = spec({"m_s": {"values": [400.0, 500.0]}, "k_s": {"min": 15e3, "max": 40e3}}, 5)
    d = s.design()
    assert len(s) == 10
    np.testing.assert_array_equal(d["m_s"], [400.0] * 5 + [500.0] * 5)
    np.testing.assert_array_equal(d["k_s"][:5], d["k_s"][5:])


# --------------------------------------------------------------------------- packing
def _objects_pack(base, design, n):
    objs = [sw.design_objects(base, design, i) for i in range(n)]
    return pack([c for c, _ in objs], [d for _, d in objs], base.road, initial=base.initial,
                gravity=base.gravity), objs


@pytest.mark.parametrize("damper,params", [
    ("linear", {"m_s": [300.0, 476.0, 600.0], "k_t": [2e5, 2.2e5, 2.5e5], "c_s": [0.0, 1500.0, 4000.0]}),
    ("piecewise", {"c_r1": [1000.0, 2000.0, 2775.0], "c_c2": [300.0, 643.0, 900.0], "k_s": [2e4, 3e4, 4e4]}),
    ("polynomial", {"a0": [0.0, 124.5, -50.0], "a1": [500.0, 956.7, 1500.0], "a6": [0.0, 10.0, -3.0]}),
])
def test_direct_packing_equals_packing_objects(damper, params):
    base = sw.Base.paper(damper)
    design = {k: np.array(v) for k, v in params.items()}
    base.damper = sw.extend_law(base.damper, list(design))
    fast = sw.pack_design(base, design)
    ref, _ = _objects_pack(base, design, 3)
    for f in ("car", "grav", "kind", "law", "road", "breaks", "y0", "ny"):
        np.testing.assert_array_equal(getattr(fast, f), getattr(ref, f), err_msg=f)


def test_object_path_for_breakpoints_and_continuous_form():
    base = sw.Base.paper("piecewise")
    design = {"v_r1": np.array([0.1, 0.2, 0.3]), "c_r2": np.array([1000.0, 1875.0, 2500.0])}
    assert sw.target(base.damper, "v_r1").where == "object"
    fast = sw.pack_design(base, design)
    ref, objs = _objects_pack(base, design, 3)
    np.testing.assert_array_equal(fast.law, ref.law)
    assert objs[2][1].rebound_breakpoints[0] == 0.3 and objs[2][1].rebound[1] == 2500.0


def test_equilibrium_initial_state_matches_initial_state():
    base = sw.Base.paper("polynomial")
    base.initial, base.gravity = "equilibrium", 9.80665
    design = {"a0": np.array([124.5, -80.0]), "m_s": np.array([476.0, 350.0]), "k_s": np.array([26400.0, 3e4])}
    fast = sw.pack_design(base, design)
    for i in range(2):
        car, law = sw.design_objects(base, design, i)
        np.testing.assert_array_equal(fast.y0[i, :4], initial_state(car, law, base.road, "equilibrium", 9.80665))


# --------------------------------------------------------------------------- agreement with single runs
@pytest.mark.parametrize("damper,params", [
    ("linear", {"k_s": {"min": 15e3, "max": 40e3}, "c_s": {"min": 500.0, "max": 6000.0}}),
    ("piecewise", {"c_c2": {"min": 300.0, "max": 3000.0}, "v_c1": {"min": 0.1, "max": 0.4}}),
])
def test_rows_agree_with_single_simulate_runs(tmp_path, damper, params):
    s = spec(params, 6, damper=damper, chunk_size=4, window=[0.0, 5.0])
    frame = sw.run_sweep(s, tmp_path / "out.csv", progress=False)
    back = pd.read_csv(tmp_path / "out.csv")
    assert list(back.columns) == [*params, *METRIC_COLUMNS, "status"]
    np.testing.assert_array_equal(back[list(METRIC_COLUMNS)].to_numpy(), frame[list(METRIC_COLUMNS)].to_numpy())
    design = s.design()
    for i in range(6):
        car, law = sw.design_objects(s.base, design, i)
        assert getattr(car, "k_s") == design.get("k_s", [car.k_s] * 6)[i]
        m = qc.simulate(car, law, s.base.road, s.base.t_end, dt_out=s.base.dt_out).metrics(window=(0.0, 5.0))
        for c in METRIC_COLUMNS:
            assert frame.loc[i, c] == pytest.approx(m[c], rel=1e-9, abs=1e-12), c
    assert (frame["status"] == 0).all()
    assert not sw.chunk_dir(tmp_path / "out.csv").exists()


def test_rows_do_not_depend_on_threads_or_blocks():
    """A variant's numbers are the same whichever thread and block ran it: one
    thread against two, and 150 variants (blocks of 19 on two threads) against
    the same variants run one at a time, at block edges."""
    import numba

    from quartercar import batch

    d = spec({"k_s": {"min": 15e3, "max": 40e3}, "c_s": {"min": 500.0, "max": 6000.0}}, 150)
    design = d.design()
    packed = sw.pack_design(d.base, design)
    two = run_packed(packed, 3.0)[0]
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        one = run_packed(packed, 3.0)[0]
    finally:
        numba.set_num_threads(old)
    assert one.tobytes() == two.tobytes()
    singles = np.concatenate([run_packed(packed.take(slice(i, i + 1)), 3.0)[0] for i in (0, 18, 19, 38, 149)])
    assert singles.tobytes() == two[[0, 18, 19, 38, 149]].tobytes()
    assert batch.n_threads() == old


def test_kernel_has_no_fastmath():
    """Every compiled kernel function uses IEEE arithmetic: with fastmath a freshly
    compiled kernel and the cached one differed in the last bit (so a Dask worker
    and a local run could disagree)."""
    import importlib
    import pkgutil

    from numba.core.registry import CPUDispatcher

    import quartercar.kernels as k

    seen = 0
    for info in pkgutil.iter_modules(k.__path__):
        mod = importlib.import_module(f"quartercar.kernels.{info.name}")
        for name, f in vars(mod).items():
            if isinstance(f, CPUDispatcher):
                seen += 1
                assert not f.targetoptions.get("fastmath"), f"{info.name}.{name}"
    assert seen > 20


# --------------------------------------------------------------------------- bad specs
@pytest.mark.parametrize("params,samples,message", [
    ({"k_x": {"min": 1.0, "max": 2.0}}, 10, "'parameters.k_x' is unknown"),
    ({"c_r1": {"min": 1.0, "max": 2.0}}, 10, "'parameters.c_r1' is unknown for a linear damper"),
    ({"k_s": {"min": 2e4, "max": 2e4}}, 10, "'parameters.k_s.max' must be greater than 'parameters.k_s.min'"),
    ({"k_s": {"min": 3e4, "max": 2e4, "count": 3}}, None, "'parameters.k_s.max' must be greater"),
    ({"k_s": {"min": 1e4, "max": 2e4}}, 0, "'sweep.samples' must be a positive integer"),
    ({"k_s": {"min": 1e4, "max": 2e4}}, -5, "'sweep.samples' must be a positive integer"),
    ({"k_s": {"min": 1e4, "max": 2e4}}, None, "'sweep.samples' is needed"),
    ({"m_s": {"min": -1.0, "max": 2.0}}, 10, "'parameters.m_s.min' must be positive"),
    ({"c_s": {"values": [100.0, -1.0]}}, None, "'parameters.c_s.values' cannot be negative"),
    ({"k_s": {"min": 1e4, "max": 2e4, "count": 0}}, None, "'parameters.k_s.count' must be a positive integer"),
    ({"k_s": {"min": 1e4, "max": 2e4, "step": 1}}, 10, "Unknown key(s) in [parameters.k_s]: step"),
])
def test_bad_spec_raises_naming_the_field(params, samples, message):
    with pytest.raises(InputError) as e:
        spec(params, samples)
    assert message in str(e.value)
    assert "\n" not in str(e.value)


def test_cli_bad_specs_exit_2_one_line_no_output(tmp_path):
    good = (ROOT / "examples" / "sweep_linear.toml").read_text()
    cases = {
        "unknown": good.replace("[parameters.c_s]", "[parameters.c_x]"),
        "minmax": good.replace("max = 40000.0", "max = 15000.0"),
        "samples": good.replace("samples = 100000", "samples = 0"),
    }
    expect = {"unknown": "parameters.c_x", "minmax": "parameters.k_s.max", "samples": "sweep.samples"}
    for name, text in cases.items():
        p = tmp_path / f"{name}.toml"
        p.write_text(text)
        out = tmp_path / f"{name}.csv"
        r = cli("sweep", str(p), "--out", str(out))
        assert r.returncode == 2, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and expect[name] in lines[0] and lines[0].startswith("quartercar sweep: error:")
        assert not out.exists() and not sw.chunk_dir(out).exists()
    r = cli("sweep", str(ROOT / "examples" / "sweep_linear.toml"), "--samples", "-3", "--out", str(tmp_path / "x.csv"))
    assert r.returncode == 2 and "'--samples' must be a positive integer" in r.stderr
    r = cli("sweep", str(ROOT / "examples" / "sweep_linear.toml"), "--samples", "3", "--out", str(tmp_path / "x.txt"))
    assert r.returncode == 2 and "'--out' must end in .csv or .parquet" in r.stderr
    assert list(tmp_path.glob("*.csv")) == [] and list(tmp_path.glob("*.chunks")) == []


def test_cli_sweep_writes_parquet(tmp_path):
    out = tmp_path / "r.parquet"
    r = cli("sweep", str(ROOT / "examples" / "sweep_linear.toml"), "--samples", "8", "--out", str(out),
            "--no-progress")
    assert r.returncode == 0, r.stderr
    f = pd.read_parquet(out)
    assert len(f) == 8 and list(f.columns[:3]) == ["k_s", "c_s", "peak_body_acc"]
    assert f["k_s"].between(15e3, 40e3).all() and f["c_s"].between(500, 6000).all()
    assert "wrote" in r.stdout
    png = out.with_suffix(".png")
    drawn_png(png, aspect=(2.0, 4.5))  # two parameter panels and comfort vs road holding, side by side
    assert f"wrote {png}" in r.stdout
    png.unlink()
    r = cli("sweep", str(ROOT / "examples" / "sweep_linear.toml"), "--samples", "8", "--out", str(out),
            "--no-progress", "--no-plot")
    assert r.returncode == 0 and not png.exists()


def test_sweep_figure_units():
    assert [sw.parameter_unit(n) for n in ("m_s", "k_t", "c_r2", "v_c1", "a0", "a1", "a3", "bump2_height",
                                           "road_speed")] == ["kg", "N/m", "N s/m", "m/s", "N", "N s/m",
                                                              "N (s/m)^3", "m", "-"]


# --------------------------------------------------------------------------- resume
def test_interrupted_sweep_resumes_without_recomputing(tmp_path, monkeypatch):
    s = spec({"k_s": {"min": 15e3, "max": 40e3}, "c_s": {"min": 500.0, "max": 6000.0}}, 10, chunk_size=3)
    ref = sw.run_sweep(s, tmp_path / "ref.csv", progress=False)
    calls, real = interrupt_chunks(monkeypatch, 3)
    out = tmp_path / "out.csv"
    with pytest.raises(KeyboardInterrupt):
        sw.run_sweep(s, out, progress=False)
    assert not out.exists()  # no partial results file
    kept = sorted(p.name for p in sw.chunk_dir(out).glob("chunk-*.npz"))
    assert kept == ["chunk-000000.npz", "chunk-000001.npz"]
    assert not list(out.parent.glob(".*.part"))
    calls.clear()
    monkeypatch.setattr(sw, "run_chunk", lambda packed, *a: (calls.append(len(packed)), real(packed, *a))[1])
    frame = sw.run_sweep(s, out, progress=False)
    assert calls == [3, 1]  # only chunks 2 and 3 were computed
    pd.testing.assert_frame_equal(frame, ref)
    np.testing.assert_array_equal(pd.read_csv(out).to_numpy(), pd.read_csv(tmp_path / "ref.csv").to_numpy())
    assert not sw.chunk_dir(out).exists()


def test_chunks_of_another_sweep_are_not_reused(tmp_path, monkeypatch):
    s1 = spec({"c_s": {"min": 500.0, "max": 6000.0}}, 4, chunk_size=2)
    s2 = spec({"c_s": {"min": 500.0, "max": 5000.0}}, 4, chunk_size=2)
    out = tmp_path / "o.csv"
    monkeypatch.setattr(sw, "run_chunk", lambda *a: (_ for _ in ()).throw(KeyboardInterrupt))
    with pytest.raises(KeyboardInterrupt):
        sw.run_sweep(s1, out, progress=False)
    with pytest.raises(InputError, match="holds chunks of a different sweep"):
        sw.run_sweep(s2, out, progress=False)


def test_example_spec_is_the_issue_study():
    s = sw.load_spec(ROOT / "examples" / "sweep_linear.toml")
    assert len(s) == 100_000 and s.names == ["k_s", "c_s"]
    assert isinstance(s.base.damper, qc.dampers.Linear) and s.base.t_end == 10.0
    assert s.base.road.name == qc.roads.paper_bump().name
    p = {q.name: q for q in s.parameters}
    assert (p["k_s"].low, p["k_s"].high, p["c_s"].low, p["c_s"].high) == (15e3, 40e3, 500.0, 6000.0)
    assert p["k_s"].sampled and p["c_s"].sampled


def test_inline_base_and_scenario_file(tmp_path):
    scen = tmp_path / "my.toml"
    scen.write_text(textwrap.dedent("""
        [car]
        m_s = 400.0
        [road]
        type = "step"
        t0 = 0.1
        height = 0.02
        [simulation]
        t_end = 2.0
        [damper]
        type = "linear"
        c = 2000.0
    """))
    sp = tmp_path / "s.toml"
    sp.write_text('[base]\nscenario = "my.toml"\n[base.car]\nm_u = 40.0\n[parameters.c]\nvalues = [1000.0, 2000.0]\n')
    s = sw.load_spec(sp)
    assert (s.base.car.m_s, s.base.car.m_u, s.base.t_end) == (400.0, 40.0, 2.0)
    assert len(s) == 2


@pytest.mark.parametrize("name,value,make", [
    ("m_s", -1.0, lambda v: qc.QuarterCar(v, 50.0, 26400.0, 220000.0)),
    ("k_t", 0.0, lambda v: qc.QuarterCar(476.0, 50.0, 26400.0, v)),
    ("c_t", -2.0, lambda v: qc.QuarterCar(476.0, 50.0, 26400.0, 220000.0, v)),
    ("c", -5.0, lambda v: qc.dampers.Linear(v)),
])
def test_direct_packing_refuses_values_like_the_objects(name, value, make):
    with pytest.raises(InputError) as obj:
        make(value)
    base = sw.Base.paper("linear")
    with pytest.raises(InputError) as direct:
        sw.pack_design(base, {name: np.array([1.0, value, 2.0])})
    assert str(direct.value).replace("parameters.", "") == str(obj.value)


def test_cli_interrupted_then_resumed(tmp_path):
    """SIGINT between chunks: exit 130, no results file, finished chunks kept; a rerun completes.
    (6,000 variants in 60 chunks: enough left after the first chunk, which carries the
    kernel load or compilation, for the signal to arrive mid-run.)"""
    import signal
    import time

    spec_path = tmp_path / "s.toml"
    spec_path.write_text((ROOT / "examples" / "sweep_linear.toml").read_text()
                         .replace("samples = 100000", "samples = 6000").replace("chunk_size = 5000", "chunk_size = 100"))
    out = tmp_path / "r.csv"
    env = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}
    # the child gets SIGINT's default disposition: a parent that ignores SIGINT (some test
    # runners and earlier tests leave it so) would otherwise pass SIG_IGN on, and Python
    # then installs no KeyboardInterrupt handler at all
    proc = subprocess.Popen([sys.executable, "-m", "quartercar", "sweep", str(spec_path), "--out", str(out),
                             "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    cdir = sw.chunk_dir(out)
    deadline = time.monotonic() + 120
    while not list(cdir.glob("chunk-*.npz")) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    if proc.returncode == 0:  # pragma: no cover - finished before the signal arrived
        pytest.skip("the sweep finished before it could be interrupted")
    assert proc.returncode == 130 and "interrupted" in err
    assert not out.exists()
    kept = len(list(cdir.glob("chunk-*.npz")))
    assert 1 <= kept < 60
    r = cli("sweep", str(spec_path), "--out", str(out), "--no-progress")
    assert r.returncode == 0, r.stderr
    done = pd.read_csv(out)
    design = sw.load_spec(spec_path).design()
    assert len(done) == 6000 and (done["status"] == 0).all() and not cdir.exists()
    np.testing.assert_array_equal(done["k_s"].to_numpy(), design["k_s"])
    for i in (0, 5999):  # the first chunk (kept) and the last (computed after the resume)
        car, law = sw.design_objects(sw.load_spec(spec_path).base, design, i)
        m = qc.simulate(car, law, qc.roads.paper_bump()).metrics()
        assert done.loc[i, "rms_body_acc"] == pytest.approx(m["rms_body_acc"], rel=1e-9)


# --------------------------------------------------------------------------- road parameters
def test_road_transformations_against_their_closed_forms():
    t = np.linspace(0.0, 8.0, 8001)
    roads = [qc.roads.paper_bump(), qc.roads.adams_step_bump() + qc.roads.sine(0.01, 2.0, 0.3, 1.0, 4.0)
             + qc.roads.sampled([0.0, 1.0, 2.0], [0.0, 0.01, 0.0]) + qc.roads.step(6.0, 0.02)]
    for r in roads:
        np.testing.assert_allclose(r.scaled(-1.5).displacement(t), -1.5 * r.displacement(t), rtol=0, atol=1e-15)
        fast = r.time_scaled(1.7)
        np.testing.assert_allclose(fast.displacement(t), r.displacement(1.7 * t), rtol=0, atol=1e-15)
        np.testing.assert_allclose(fast.velocity(t), 1.7 * r.velocity(1.7 * t), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(fast.breakpoints(), r.breakpoints() / 1.7, rtol=1e-15)
    r = qc.roads.paper_bump()
    assert r.bump_heights() == [0.11, 0.055]
    assert r.with_bump_height(1, 0.02).bump_heights() == [0.11, 0.02]
    with pytest.raises(InputError, match="'index' must be in 0..1"):
        r.with_bump_height(2, 0.1)
    with pytest.raises(InputError, match="'factor' must be positive"):
        r.time_scaled(0.0)


def test_road_scale_doubles_every_metric_of_a_linear_car():
    # superposition: a linear system starting from rest answers twice the road with twice the response
    s = spec({"road_scale": {"values": [1.0, 2.0]}})
    rows = metrics_frame(run_packed(sw.pack_design(s.base, s.design()), s.base.t_end)[0])
    for c in METRIC_COLUMNS:
        assert rows.loc[1, c] == pytest.approx(2.0 * rows.loc[0, c], rel=1e-6, abs=1e-12), c


def test_road_parameter_rows_agree_with_single_runs(tmp_path):
    params = {"road_scale": {"min": 0.5, "max": 1.5}, "road_speed": {"values": [0.8, 1.6]},
              "bump2_height": {"min": 0.0, "max": 0.1}, "c_r1": {"min": 1000.0, "max": 3000.0}}
    s = spec(params, 3, damper="piecewise", chunk_size=4)
    frame = sw.run_sweep(s, tmp_path / "r.csv", progress=False)
    d = s.design()
    assert len(frame) == 6
    for i in range(len(frame)):
        car, law = sw.design_objects(s.base, d, i)
        road = sw.design_road(s.base, d, i)
        assert road.bump_heights()[1] == pytest.approx(d["bump2_height"][i] * d["road_scale"][i], rel=1e-15)
        met = qc.simulate(car, law, road, s.base.t_end).metrics()
        for c in METRIC_COLUMNS:
            assert frame.loc[i, c] == pytest.approx(met[c], rel=1e-9, abs=1e-300), (i, c)
    # a faster pass over the same bumps is a harsher ride
    assert frame.loc[3:, "peak_abs_body_acc"].mean() > frame.loc[:2, "peak_abs_body_acc"].mean()


@pytest.mark.parametrize("params, message", [
    ({"road_speed": {"min": 0.0, "max": 2.0}}, "'parameters.road_speed.min' must be positive"),
    ({"bump3_height": {"values": [0.1]}}, "'parameters.bump3_height' is unknown"),
    ({"road_scale": {"values": [1.0, float("nan")]}}, "'parameters.road_scale.values'"),
])
def test_bad_road_parameters_name_the_field(params, message):
    with pytest.raises(InputError) as e:
        spec(params, 4)
    assert message in str(e.value) and "\n" not in str(e.value)
    if "unknown" in message:
        assert "road_scale, road_speed, bump1_height, bump2_height" in str(e.value)


# --------------------------------------------------------------------------- damper_scale
@pytest.mark.parametrize("damper, extra", [
    ("piecewise", {"c_c2": {"values": [500.0, 900.0]}}),
    ("polynomial", {}),
    ("linear", {"k_s": {"values": [20e3]}}),
])
def test_damper_scale_rows_agree_with_scaled_laws(tmp_path, damper, extra):
    s = spec({"damper_scale": {"min": 0.3, "max": 3.0}, **extra}, 3, damper=damper)
    frame = sw.run_sweep(s, tmp_path / "r.csv", progress=False)
    d = s.design()
    for i in range(len(frame)):
        car, law = sw.design_objects(s.base, d, i)
        _, unscaled = sw.design_objects(s.base, {k: v for k, v in d.items() if k != "damper_scale"}, i)
        v = np.linspace(-1.2, 1.2, 41)
        np.testing.assert_allclose(law.force(v), d["damper_scale"][i] * unscaled.force(v), rtol=1e-12)
        met = qc.simulate(car, law, s.base.road, s.base.t_end).metrics()
        for c in METRIC_COLUMNS:
            assert frame.loc[i, c] == pytest.approx(met[c], rel=1e-9, abs=1e-300), (i, c)


def test_damper_scale_of_a_linear_law_is_its_coefficient_and_lookups_scale_too(tmp_path):
    a = spec({"damper_scale": {"values": [0.5, 2.0]}})
    b = spec({"c_s": {"values": [1750.0, 7000.0]}})
    ra = metrics_frame(run_packed(sw.pack_design(a.base, a.design()), 10.0)[0])
    rb = metrics_frame(run_packed(sw.pack_design(b.base, b.design()), 10.0)[0])
    pd.testing.assert_frame_equal(ra, rb)  # same kernel inputs, same bits
    base = sw.Base(qc.QuarterCar.paper(), qc.dampers.Lookup([-1.0, -0.1, 0.0, 0.1, 1.0],
                                                             [-2000.0, -300.0, 0.0, 500.0, 3000.0]),
                   qc.roads.paper_bump())
    design = {"damper_scale": np.array([0.7, 1.4])}
    rows = metrics_frame(run_packed(sw.pack_design(base, design), 10.0)[0])
    for i in range(2):
        car, law = sw.design_objects(base, design, i)
        np.testing.assert_allclose(law.force([-0.5, 0.05, 0.7]),
                                   design["damper_scale"][i] * base.damper.force([-0.5, 0.05, 0.7]), rtol=1e-12)
        met = qc.simulate(car, law, base.road, 10.0).metrics()
        assert rows.loc[i, "rms_body_acc"] == pytest.approx(met["rms_body_acc"], rel=1e-9)
    with pytest.raises(InputError, match="'parameters.damper_scale.values' cannot be negative"):
        spec({"damper_scale": {"values": [1.0, -0.5]}})


# --------------------------------------------------------------------------- the laws own their packing
@pytest.mark.parametrize("law, key, index", [
    (qc.dampers.Linear(3500.0), "c", -1),
    (qc.dampers.Polynomial([124.5, 956.7, 342.7, 23.14, -77.14]), "coefficients", 3),
    (qc.dampers.Piecewise([2775.0, 1875.0, 900.0], [1665.0, 643.0], [0.2, 0.5], [0.3]), "rebound", 2),
    (qc.dampers.Piecewise([2775.0, 1875.0, 900.0], [1665.0, 643.0], [0.2, 0.5], [0.3]), "compression", 0),
])
def test_a_law_names_the_kernel_column_of_its_parameter(law, key, index):
    """Changing the parameter in the object moves exactly the column the law names, to the new value."""
    col = law.kernel_column(key, index)
    d = law.to_dict()
    new = 1234.5
    if index < 0:
        d[key] = new
    else:
        d[key][index] = new
    before, after = law.kernel_spec()[1], qc.dampers.from_dict(d).kernel_spec()[1]
    changed = np.nonzero(before != after)[0]
    assert changed.tolist() == [col] and after[col] == new


def test_laws_without_a_single_column_say_so():
    cont = qc.dampers.Piecewise([2775.0, 1875.0], [1665.0, 643.0], form="continuous")
    assert cont.kernel_column("rebound", 0) is None  # its bands' coefficients mix into several numbers
    assert qc.dampers.Piecewise.paper(643.0).kernel_column("rebound_breakpoints", 0) is None
    assert qc.dampers.Polynomial([1.0, 2.0]).kernel_column("coefficients", 2) is None


def test_packed_force_and_coefficient_columns_agree_with_the_objects():
    laws = [qc.dampers.Piecewise([2775.0, 1875.0, 900.0], [1665.0, 643.0], [0.2, 0.5], [0.3], form=f)
            for f in ("proportional", "continuous")]
    rng = np.random.default_rng(2)
    for law in laws:
        lp = np.repeat(law.kernel_spec()[1][None, :], 3, axis=0)
        for v in (0.0, -0.45, -0.3, 0.1, 0.2, 0.7):
            np.testing.assert_array_equal(qc.dampers.MemorylessDamper.packed_force(lp, v), law.force(v))
        cols = qc.dampers.MemorylessDamper.packed_coefficient_columns(lp[0])
        assert sorted(cols) == sorted(law.coefficient_column(b, k) for b in range(int(lp[0, 0])) for k in range(2))
        f = rng.uniform(0.5, 2.0)
        scaled = lp[:1].copy()
        scaled[0, cols] *= f  # every force coefficient times f: the whole characteristic times f
        for v in (-0.8, -0.1, 0.0, 0.35, 0.9):
            assert qc.dampers.MemorylessDamper.packed_force(scaled, v)[0] == pytest.approx(f * law.force(v),
                                                                                           rel=1e-14)
