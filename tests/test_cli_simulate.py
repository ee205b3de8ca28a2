"""`quartercar simulate`: CSV columns, exit codes, no output on bad input."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import quartercar as qc
from quartercar.cli import main


def test_simulate_writes_result_names(tmp_path, capsys):
    out = tmp_path / "run.csv"
    assert main(["simulate", "--damper", "piecewise", "--road", "paper-bump", "--t-end", "4", "--out", str(out)]) == 0
    df = pd.read_csv(out)
    assert list(df.columns) == list(qc.RESULT_NAMES)
    assert len(df) == 4001
    ref = qc.simulate(qc.QuarterCar.paper(), qc.dampers.Piecewise.paper(643.0), qc.roads.paper_bump(), t_end=4.0)
    assert np.allclose(df["body_acc"], ref.body_acc, rtol=1e-8, atol=1e-9)
    assert not list(tmp_path.glob("*.part"))


def test_flags_override_table1(tmp_path):
    out = tmp_path / "run.csv"
    assert main(["simulate", "--damper", "linear", "--c-s", "2000", "--m-s", "400", "--t-end", "2",
                 "--out", str(out)]) == 0
    df = pd.read_csv(out)
    ref = qc.simulate(qc.QuarterCar(400, 50, 26400, 220000), qc.dampers.Linear(2000), qc.roads.paper_bump(), 2.0)
    assert np.allclose(df["body_disp"], ref.body_disp, rtol=1e-8, atol=1e-12)


def test_scenario_file(tmp_path):
    sc = tmp_path / "s.toml"
    sc.write_text('[car]\nm_s = 400.0\n[road]\ntype = "cosine-bumps"\nbumps = [{start = 0.1, end = 0.3, amplitude = 0.02}]\n'
                  '[simulation]\nt_end = 1.0\n[damper]\ntype = "linear"\nc = 1500.0\n')
    out = tmp_path / "run.csv"
    assert main(["simulate", "--scenario", str(sc), "--out", str(out)]) == 0
    df = pd.read_csv(out)
    ref = qc.simulate(qc.QuarterCar(400, 50, 26400, 220000), qc.dampers.Linear(1500),
                      qc.roads.cosine_bumps([(0.1, 0.3, 0.02)]), 1.0)
    assert np.allclose(df["susp_defl"], ref.susp_defl, rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--m-s", "-3"], "'m_s' must be positive"),
        (["--k-t", "nan"], "'k_t' must be finite"),
        (["--c-s", "-1"], "'c' cannot be negative"),
        (["--t-end", "0"], "'t_end' must be positive"),
        (["--damper", "magic"], "'--damper' must be one of"),
        (["--road", "cobbles"], "'--road' must be one of"),
    ],
)
def test_bad_input_exits_2_without_output(tmp_path, args, message):
    out = tmp_path / "run.csv"
    p = subprocess.run([sys.executable, "-m", "quartercar", "simulate", *args, "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 2
    assert message in p.stderr
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert not out.exists() and not list(tmp_path.iterdir())


def test_bad_scenario_file(tmp_path):
    sc = tmp_path / "bad.toml"
    sc.write_text("[car\n")
    p = subprocess.run([sys.executable, "-m", "quartercar", "simulate", "--scenario", str(sc), "--out",
                        str(tmp_path / "x.csv")], capture_output=True, text=True)
    assert p.returncode == 2 and "not valid TOML" in p.stderr and not (tmp_path / "x.csv").exists()


def test_damper_file_round_trip(tmp_path):
    law = qc.dampers.Lookup([-1, 0, 1], [-900, 0, 1500], method="linear")
    import json

    f = tmp_path / "law.json"
    f.write_text(json.dumps(law.to_dict()))
    out = tmp_path / "run.csv"
    assert main(["simulate", "--damper-file", str(f), "--t-end", "1", "--out", str(out)]) == 0
    ref = qc.simulate(qc.QuarterCar.paper(), law, qc.roads.paper_bump(), 1.0)
    assert np.allclose(pd.read_csv(out)["damper_force"], ref.damper_force, rtol=1e-8, atol=1e-6)


def test_first_run_says_it_compiles(tmp_path, monkeypatch, cli):
    import quartercar.kernels as kernels

    out = tmp_path / "r.csv"
    monkeypatch.setattr(kernels, "is_cached", lambda: False)
    r = cli("simulate", "--t-end", "0.5", "--out", out)
    assert r.returncode == 0 and "first run after installing: compiling the simulation kernel" in r.stderr
    monkeypatch.setattr(kernels, "is_cached", lambda: True)
    r = cli("simulate", "--t-end", "0.5", "--out", out)
    assert r.returncode == 0 and "compiling" not in r.stderr
