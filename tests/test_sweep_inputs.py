"""Sweep and optimiser inputs refused up front with one line naming the key path;
failed rows carry their reason; sizes bounded before anything is allocated."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import quartercar as qc
from quartercar.errors import InputError
from quartercar.kernels import integrator as ki
from quartercar.studies import sweep as sw
from conftest import PKG_PATH

ROOT = Path(__file__).resolve().parents[1]
ENV = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}
EXAMPLE = ROOT / "examples" / "sweep_linear.toml"


def cli(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "quartercar", *args], capture_output=True, text=True, env=ENV,
                          timeout=timeout)


def one_line(r, *needles):
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert lines[0].startswith("quartercar "), r.stderr
    for n in needles:
        assert n in lines[0], r.stderr
    return lines[0]


# --------------------------------------------------------------------------- sizes
def test_cli_huge_sample_count_is_refused_with_its_size(tmp_path):
    out = tmp_path / "r.csv"
    per = sw.variant_bytes(sw.load_spec(EXAMPLE, samples=10))
    line = one_line(cli("sweep", str(EXAMPLE), "--samples", "1e12", "--out", str(out)),
                    "1,000,000,000,000 variants (samples 1000000000000)", f"about {1e12 * per / 2**50:.3g} PiB")
    assert "limits: 50,000,000 variants" in line
    assert not out.exists() and not sw.chunk_dir(out).exists()
    one_line(cli("sweep", str(EXAMPLE), "--samples", "2.7", "--out", str(out)),
             "'--samples' must be a positive integer (got '2.7')")


def test_huge_grid_is_refused_before_it_is_built():
    with pytest.raises(InputError) as e:
        sw.spec_from_dict({"base": {"scenario": "paper", "damper": "linear"},
                           "parameters": {"k_s": {"min": 1e4, "max": 4e4, "count": 100_000},
                                          "c_s": {"min": 500.0, "max": 6000.0, "count": 100_000}}})
    assert "10,000,000,000 variants (k_s 100000 x c_s 100000)" in str(e.value) and "\n" not in str(e.value)


def test_size_estimate_against_the_packed_arrays():
    """The estimate counts at least the bytes the packed kernel inputs and the
    metric rows take, and at most a small multiple of them."""
    s = sw.spec_from_dict({"base": {"scenario": "paper", "damper": "piecewise"}, "sweep": {"samples": 50},
                           "parameters": {"c_r1": {"min": 1e3, "max": 3e3}}})
    packed = sw.pack_design(s.base, s.design())
    floor = sum(getattr(packed, f).nbytes for f in packed.__dataclass_fields__) / 50 + 8 * (len(sw.METRIC_COLUMNS) + 1)
    assert floor < sw.variant_bytes(s) < 10 * floor
    # the largest accepted sweep of this kind fits the memory limit
    n_max = min(sw.MAX_VARIANTS, sw.MAX_MEMORY // sw.variant_bytes(s))
    sw.spec_from_dict({**s.raw, "sweep": {"samples": int(n_max)}})
    with pytest.raises(InputError, match="too large"):
        sw.spec_from_dict({**s.raw, "sweep": {"samples": int(n_max) + 1}})


# --------------------------------------------------------------------------- status
def test_help_explains_the_status_column():
    r = cli("sweep", "--help")
    text = " ".join(r.stdout.split()).replace("- ", "-")  # argparse may wrap after a hyphen
    assert r.returncode == 0
    assert "status: 0 = completed; 1 = the state became non-finite" in text
    assert f"{sw.STATUS_NONFINITE_METRICS} = the run completed with non-finite or self-contradicting metrics" in text
    assert sw.STATUS_NONFINITE_METRICS not in (ki.STATUS_OK, ki.STATUS_NONFINITE, ki.STATUS_MAXSTEPS)


@pytest.mark.parametrize("params, status", [
    ({"c_s": {"values": [3500.0, 1e20]}}, ki.STATUS_DIVERGED), ({"k_t": {"values": [2.2e5, 1e50]}}, ki.STATUS_DIVERGED),
    ({"k_s": {"values": [2.64e4, 1e50]}}, ki.STATUS_DIVERGED),
    ({"c_s": {"values": [3500.0, 1e19]}}, sw.STATUS_NONFINITE_METRICS)])
def test_absurd_linear_variants_are_failed_rows_not_successes(tmp_path, params, status):
    """The exact linear path gave NaN RMS (and a 1e114 peak) for these without a
    kernel status, or (c_s = 1e19) an RMS body acceleration of 8.6e7 m/s^2 under a
    peak of 224: the row must say it failed (the kernel's bound on the state, or the
    sweep's check of the metrics), with NaN metrics."""
    s = sw.spec_from_dict({"base": {"scenario": "paper", "damper": "linear"}, "parameters": params})
    frame = sw.run_sweep(s, tmp_path / "r.csv", progress=False)
    assert frame["status"].tolist() == [0, status]
    assert np.isnan(frame.loc[1, list(sw.METRIC_COLUMNS)].to_numpy(dtype=float)).all()
    car, law = sw.design_objects(s.base, s.design(), 0)
    m = qc.simulate(car, law, s.base.road, s.base.t_end).metrics()
    assert frame.loc[0, "rms_body_acc"] == pytest.approx(m["rms_body_acc"], rel=1e-12)


def test_cli_reports_failed_rows_with_their_reason(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('[base]\nscenario = "paper"\ndamper = "linear"\n[parameters.c_s]\nvalues = [3500.0, 1e20]\n')
    r = cli("sweep", str(p), "--out", str(tmp_path / "r.csv"), "--no-plot", "--no-progress")
    assert r.returncode == 0, r.stderr
    assert "1 failed, NaN metrics" in r.stdout
    assert f"status {ki.STATUS_DIVERGED} (the state left the physical bounds" in r.stdout
    p.write_text('[base]\nscenario = "paper"\ndamper = "linear"\n[parameters.c_s]\nvalues = [1e20]\n')
    r = cli("sweep", str(p), "--out", str(tmp_path / "r.csv"), "--no-plot", "--no-progress")
    assert r.returncode == 1 and "every variant failed" in r.stderr


def test_rms_above_peak_is_a_contradiction_and_equal_is_not():
    cols = list(sw.METRIC_COLUMNS)
    ok = np.ones((3, len(cols)))
    ok[1, cols.index("rms_tyre_force")] = 1.0 + 1e-6  # above its peak magnitude
    ok[2, cols.index("peak_tyre_force")] = -5.0  # peak (signed) below the RMS is possible
    rows = sw.with_status(ok, np.zeros(3))
    assert rows[:, -1].tolist() == [0, sw.STATUS_NONFINITE_METRICS, 0]
    assert np.isnan(rows[1, :-1]).all() and (rows[[0, 2], :-1] == ok[[0, 2]]).all()
    # a kernel status is kept as it is
    assert sw.with_status(ok[:1], np.array([2.0]))[0, -1] == 2


# --------------------------------------------------------------------------- types in the spec
def _good():
    return {"base": {"scenario": "paper", "damper": "linear", "car": {"m_s": 476.0},
                     "simulation": {"t_end": 2.0, "gravity": True}},
            "sweep": {"samples": 4, "seed": 1, "chunk_size": 2, "window": [0.0, 2.0]},
            "parameters": {"c_s": {"min": 500.0, "max": 6000.0}, "k_s": {"values": [2e4, 3e4]}}}


def _set(d, path, value):
    keys = path.split(".")
    for k in keys[:-1]:
        d = d[k]
    d[keys[-1]] = value


@pytest.mark.parametrize("path, value, message", [
    ("parameters.k_s.values", [2e4, "abc"], "'parameters.k_s.values[1]' must be a number (got 'abc')"),
    ("parameters.k_s.values", [True, 3e4], "'parameters.k_s.values[0]' must be a number (got true)"),
    ("parameters.k_s.values", [[2e4], 3e4], "'parameters.k_s.values[0]' must be a number (got a list)"),
    ("parameters.k_s.values", 2e4, "'parameters.k_s.values' must be a list (got 20000.0)"),
    ("parameters.c_s.min", "500", "'parameters.c_s.min' must be a number (got '500')"),
    ("parameters.c_s.max", True, "'parameters.c_s.max' must be a number (got true)"),
    ("parameters.c_s.count", 2.7, "'parameters.c_s.count' must be an integer (got 2.7)"),
    ("parameters.c_s.count", True, "'parameters.c_s.count' must be an integer (got true)"),
    ("parameters.c_s.log", 1, "'parameters.c_s.log' must be true or false (got 1)"),
    ("parameters.c_s.step", 1.0, "Unknown key(s) in [parameters.c_s]: step"),
    ("parameters.c_s", 3.0, "'parameters.c_s' must be a table (got 3.0)"),
    ("parameters", [1], "'parameters' must be a table (got a list)"),
    ("sweep.samples", 4.0, "'sweep.samples' must be an integer (got 4.0)"),
    ("sweep.samples", True, "'sweep.samples' must be an integer (got true)"),
    ("sweep.seed", "1", "'sweep.seed' must be an integer (got '1')"),
    ("sweep.chunk_size", 2.5, "'sweep.chunk_size' must be an integer (got 2.5)"),
    ("sweep.window", [0.0, "2"], "'sweep.window[1]' must be a number (got '2')"),
    ("sweep.window", [0.0, 1.0, 2.0], "'sweep.window' must have 2 entries (got 3)"),
    ("sweep.windows", [0.0, 1.0], "Unknown key(s) in [sweep]: windows"),
    ("sweep", 5, "'sweep' must be a table (got 5)"),
    ("base.car.m_s", True, "'base.car.m_s' must be a number (got true)"),
    ("base.car.m_s", "476", "'base.car.m_s' must be a number (got '476')"),
    ("base.car.mass", 476.0, "Unknown key(s) in [base.car]: mass"),
    ("base.simulation.t_end", [2.0], "'base.simulation.t_end' must be a number (got a list)"),
    ("base.simulation.gravity", "yes", "'base.simulation.gravity' must be true, false or a number (m/s^2)"),
    ("base.scenario", 3, "'base.scenario' must be a string (got 3)"),
    ("base.damper", 3, "'base.damper' must be a damper name or a [base.damper] table (got 3)"),
    ("base.road", "bump", "'base.road' must be a table (got 'bump')"),
    ("base.cars", {}, "Unknown key(s) in [base]: cars"),
    ("base", "paper", "'base' must be a table (got 'paper')"),
    ("extra", {}, "Unknown table(s) in the spec: extra"),
])
def test_wrong_types_anywhere_are_refused_naming_the_key_path(path, value, message):
    d = _good()
    sw.spec_from_dict(d)  # the unmodified spec is accepted
    _set(d, path, value)
    with pytest.raises(InputError) as e:
        sw.spec_from_dict(d)
    assert message in str(e.value) and "\n" not in str(e.value)


@pytest.mark.parametrize("path, value, message", [
    ("optimise.tol", True, "'optimise.tol' must be a number (got true)"),
    ("optimise.popsize", 3.0, "'optimise.popsize' must be an integer (got 3.0)"),
    ("optimise.limits.peak_abs_susp_defl", "0.08", "'optimise.limits.peak_abs_susp_defl' must be a number"),
    ("optimise.limits.peak_abs_susp_defl", False, "'optimise.limits.peak_abs_susp_defl' must be a number (got false)"),
    ("optimise.objective", 1, "'optimise.objective' must be a string (got 1)"),
    ("pareto.samples", 6.5, "'pareto.samples' must be an integer (got 6.5)"),
    ("pareto", [], "'pareto' must be a table (got a list)"),
])
def test_wrong_types_in_an_optimise_spec(tmp_path, path, value, message):
    import tomllib

    from quartercar.studies import optimise as opt

    d = tomllib.loads((ROOT / "examples" / "optimise_piecewise.toml").read_text())
    _set(d, path, value)
    p = tmp_path / "o.toml"
    p.write_text(_toml(d))
    with pytest.raises(InputError) as e:
        opt.load_optimise_spec(p)
    assert message in str(e.value) and "\n" not in str(e.value)


def _toml(d, prefix=""):
    from quartercar.studies.optimise import _toml_value

    scalars = {k: v for k, v in d.items() if not isinstance(v, dict)}
    out = (f"[{prefix}]\n" if prefix and scalars else "") + "".join(f"{k} = {_toml_value(v)}\n"
                                                                      for k, v in scalars.items())
    for k, v in d.items():
        if isinstance(v, dict):
            out += _toml(v, f"{prefix}.{k}" if prefix else k) if v else f"[{prefix + '.' if prefix else ''}{k}]\n"
    return out


def test_cli_spec_files_that_are_not_text_or_not_files(tmp_path):
    import os

    out = tmp_path / "r.csv"
    binary = tmp_path / "b.toml"
    binary.write_bytes(bytes(range(256)))
    one_line(cli("sweep", str(binary), "--out", str(out)), f"The spec file '{binary}' is not UTF-8 text")
    latin = tmp_path / "l.toml"
    latin.write_bytes("# caf\xe9\n[base]\n".encode("latin-1"))
    one_line(cli("sweep", str(latin), "--out", str(out)), "is not UTF-8 text")
    fifo = tmp_path / "f.toml"
    os.mkfifo(fifo)
    one_line(cli("sweep", str(fifo), "--out", str(out), timeout=60), f"The spec file '{fifo}' is not a regular file")
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * (1 << 20) + "\n")
    one_line(cli("sweep", str(big), "--out", str(out)), "is too large (1048579 bytes; at most 1048576)")
    typed = tmp_path / "t.toml"
    typed.write_text(EXAMPLE.read_text().replace("min = 500.0", 'min = "500"'))
    one_line(cli("sweep", str(typed), "--out", str(out)), "'parameters.c_s.min' must be a number (got '500')")
    assert not out.exists() and not sw.chunk_dir(out).exists()


def test_cli_out_that_is_an_input_is_refused(tmp_path):
    text = EXAMPLE.read_text().replace("samples = 100000", "samples = 4")
    spec = tmp_path / "s.csv"  # a spec with a results-file name
    spec.write_text(text)
    one_line(cli("sweep", str(spec), "--out", str(spec)), "'--out' would overwrite the input")
    link = tmp_path / "link.csv"
    link.hardlink_to(spec)
    one_line(cli("sweep", str(spec), "--out", str(link)), "'--out' would overwrite the input")
    scen = tmp_path / "scen.csv"  # the base scenario file, named like a results file
    scen.write_text((ROOT / "src" / "quartercar" / "scenarios" / "paper.toml").read_text())
    s2 = tmp_path / "s2.toml"
    s2.write_text(text.replace('scenario = "paper"', 'scenario = "scen.csv"'))
    one_line(cli("sweep", str(s2), "--out", str(scen)), "'--out' would overwrite the input")
    assert spec.read_text() == text and scen.read_text().startswith("# The paper")
