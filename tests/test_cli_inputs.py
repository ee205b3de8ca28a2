"""The CLI through a subprocess: options that do not apply are refused, bad files get one line, no output."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import quartercar as qc
from conftest import PKG_PATH

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "src" / "quartercar" / "scenarios" / "paper.toml"
FV = ROOT / "src" / "quartercar" / "data" / "synthetic_fv_polynomial.csv"
LOOPS = ROOT / "src" / "quartercar" / "data" / "synthetic_loops_maxwell.csv"


def run(*args, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": PKG_PATH}
    return subprocess.run([sys.executable, "-m", "quartercar", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def refused(r: subprocess.CompletedProcess, *fragments: str) -> None:
    lines = [ln for ln in r.stderr.splitlines() if "compiling the simulation kernel" not in ln]
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    for f in fragments:
        assert f in lines[0], lines[0]


@pytest.fixture
def files(tmp_path):
    law = tmp_path / "law.json"
    law.write_text('{"type": "linear", "c": 2000.0}')
    optimum = tmp_path / "optimum.toml"
    optimum.write_text("# Written by 'quartercar optimise'. Usable as --damper-file; SI units.\n"
                       '[damper]\ntype = "linear"\nc = 1200.0\n\n'
                       "[car]\nm_s = 476.0\nm_u = 50.0\nk_s = 35134.6\nk_t = 220000.0\nc_t = 0.0\n\n"
                       '[result]\nobjective = "rms_body_acc"\nvalue = 2.68\nfeasible = true\n')
    return {"law": law, "optimum": optimum}


# (arguments, fragments the one refusal line must contain)
NOT_APPLICABLE = [
    (["simulate", "--coefficients", "1,2"], ["'--coefficients' does not apply to --damper linear"]),
    (["simulate", "--form", "continuous"], ["'--form' does not apply to --damper linear"]),
    (["simulate", "--damper", "piecewise", "--c-s", "100"], ["'--c-s' does not apply to --damper piecewise",
                                                             "--c-r1"]),
    (["simulate", "--damper", "polynomial", "--c-c2", "600"], ["'--c-c2' does not apply to --damper polynomial"]),
    (["simulate", "--damper", "piecewise", "--form", "bogus"], ["'--form' must be one of proportional, continuous"]),
    (["simulate", "--damper-file", "law.json", "--c-r1", "5"], ["'--c-r1' does not apply with --damper-file"]),
    (["simulate", "--damper-file", "law.json", "--damper", "polynomial"], ["'--damper' and '--damper-file'"]),
    (["simulate", "--scenario", PAPER, "--k-s", "30000"], ["'--k-s' does not apply with --scenario"]),
    (["simulate", "--scenario", PAPER, "--t-end", "3"], ["'--t-end' does not apply with --scenario"]),
    (["simulate", "--scenario", PAPER, "--damper", "linear"], ["'--damper' does not apply with --scenario"]),
    (["simulate", "--model", "linear"], ["'--model' does not apply without --scenario"]),
    (["simulate", "--damper-file", "optimum.toml", "--k-s", "30000"], ["'--k-s' conflicts with the [car] table"]),
    (["frf", "--method", "analytic", "--amplitude", "0.02"], ["'--amplitude' does not apply to --method analytic"]),
    (["frf", "--method", "random", "--points", "50"], ["'--points' does not apply to --method random"]),
    (["frf", "--method", "stepped-sine", "--profile", "white"], ["'--profile' does not apply to --method stepped"]),
    (["frf", "--method", "random", "--seed", "-1"], ["'--seed' must be a non-negative integer"]),
    (["frf", "--form", "continuous"], ["'--form' does not apply to --damper linear"]),
    (["dyno", "--coefficients", "1,2"], ["'--coefficients' does not apply to --damper linear"]),
    (["fit", FV, "--model", "linear", "--order", "3"], ["'--order' does not apply to --model linear"]),
    (["fit", FV, "--model", "polynomial", "--bins", "5"], ["'--bins' does not apply to --model polynomial"]),
    (["fit", FV, "--model", "polynomial", "--max-order", "5"], ["'--max-order' does not apply without --order"]),
    (["fit", LOOPS, "--model", "hysteresis-table", "--grid", "2.7,3.9"], ["'--grid' must be two integers"]),
]


@pytest.mark.parametrize("args,fragments", NOT_APPLICABLE, ids=[" ".join(map(str, a)) for a, _ in NOT_APPLICABLE])
def test_option_that_does_not_apply_is_refused(tmp_path, files, args, fragments):
    out = ["--save", "out.json"] if args[0] == "fit" else ["--out", "out"]
    r = run(*args, *out, cwd=tmp_path)
    refused(r, *fragments)
    assert not (tmp_path / "out").exists() and not (tmp_path / "out.json").exists()


BAD_FILES = {
    "t_end string": ('[road]\ntype = "paper-bump"\n[simulation]\nt_end = "10"\n[damper]\ntype = "linear"\nc = 1.0\n',
                     "simulation.t_end: must be a number"),
    "breakpoint string": ('[road]\ntype = "paper-bump"\n[dampers.pw]\ntype = "piecewise"\nrebound = [1.0, 2.0]\n'
                          'compression = [1.0, 2.0]\nrebound_breakpoints = ["0.2"]\n',
                          "dampers.pw.rebound_breakpoints[0]: must be a number"),
    "type list": ('[road]\ntype = ["sine"]\n[damper]\ntype = "linear"\nc = 1.0\n', "road.type: must be one of"),
    "bumps int": ('[road]\ntype = "cosine-bumps"\nbumps = 2\n[damper]\ntype = "linear"\nc = 1.0\n',
                  "road.bumps: must be a list"),
    "car int": ('car = 3\n[road]\ntype = "paper-bump"\n[damper]\ntype = "linear"\nc = 1.0\n', "car: must be a table"),
    "m_s true": ('[car]\nm_s = true\n[road]\ntype = "paper-bump"\n[damper]\ntype = "linear"\nc = 1.0\n',
                 "car.m_s: must be a number"),
    "typo": ('[road]\ntype = "paper-bump"\n[simulaton]\nt_end = 1.0\n[damper]\ntype = "linear"\nc = 1.0\n',
             "simulaton: unknown key"),
}


@pytest.mark.parametrize("name", BAD_FILES)
def test_bad_scenario_file_one_line(tmp_path, name):
    text, fragment = BAD_FILES[name]
    (tmp_path / "s.toml").write_text(text)
    refused(run("simulate", "--scenario", "s.toml", "--out", "run.csv", cwd=tmp_path), "'s.toml'", fragment)
    assert not (tmp_path / "run.csv").exists()


def test_binary_non_utf8_and_fifo_scenarios(tmp_path):
    (tmp_path / "bin.toml").write_bytes(bytes(range(256)))
    refused(run("simulate", "--scenario", "bin.toml", cwd=tmp_path), "is a binary file")
    (tmp_path / "latin.toml").write_bytes("# \xe9\n".encode("latin-1"))
    refused(run("paper", "--scenario", "latin.toml", "--out", "p", cwd=tmp_path), "is not UTF-8 text")
    os.mkfifo(tmp_path / "fifo.toml")
    refused(run("validate", "--scenario", "fifo.toml", "--out", "v", cwd=tmp_path), "is not a regular file")
    os.mkfifo(tmp_path / "fifo.json")
    refused(run("simulate", "--damper-file", "fifo.json", cwd=tmp_path), "is not a regular file")
    assert {p.name for p in tmp_path.iterdir()} == {"bin.toml", "latin.toml", "fifo.toml", "fifo.json"}


def test_scenario_given_as_damper_file_points_at_scenario(tmp_path):
    refused(run("simulate", "--damper-file", PAPER, cwd=tmp_path), "looks like a scenario file", "--scenario")


def test_optimum_file_sets_the_car_and_says_so(tmp_path, files):
    r = run("simulate", "--damper-file", "optimum.toml", "--t-end", "2", "--out", "run.csv", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "car from the [car] table of 'optimum.toml'" in r.stderr and "k_s = 35134.6 N/m" in r.stderr
    df = pd.read_csv(tmp_path / "run.csv")
    car = qc.QuarterCar(476.0, 50.0, 35134.6, 220000.0, 0.0)
    ref = qc.simulate(car, qc.dampers.Linear(1200.0), qc.roads.paper_bump(), 2.0)
    table1 = qc.simulate(qc.QuarterCar.paper(), qc.dampers.Linear(1200.0), qc.roads.paper_bump(), 2.0)
    assert np.allclose(df["body_acc"], ref.body_acc, rtol=1e-8, atol=1e-9)
    assert not np.allclose(df["body_acc"], table1.body_acc, rtol=1e-3, atol=1e-3)
    r = run("dyno", "--damper-file", "optimum.toml", "--freq", "1", "--out", "rig", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "the [car] table of 'optimum.toml' is not used" in r.stderr


def test_defaults_still_the_paper(tmp_path):
    r = run("simulate", "--damper", "piecewise", "--t-end", "1", "--out", "run.csv", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    ref = qc.simulate(qc.QuarterCar.paper(), qc.dampers.Piecewise.paper(643.0), qc.roads.paper_bump(), 1.0)
    assert np.allclose(pd.read_csv(tmp_path / "run.csv")["body_acc"], ref.body_acc, rtol=1e-8, atol=1e-9)
