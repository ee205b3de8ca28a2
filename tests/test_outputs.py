"""What quartercar writes: refused output paths, the user's own files, stdout and pipes, sets of files."""

from __future__ import annotations

import io
import json
import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import quartercar as qc
from quartercar import io as qio
from quartercar.errors import InputError
from conftest import PKG_PATH

ROOT = Path(__file__).resolve().parents[1]
SIM = ["simulate", "--t-end", "0.3"]


def run_cli(*args, cwd=None, timeout=300, **kw):
    env = {**os.environ, "PYTHONPATH": PKG_PATH}
    return subprocess.run([sys.executable, "-m", "quartercar", *map(str, args)], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=timeout, **kw)


def one_line_refusal(p, *words):
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    for w in words:
        assert w in p.stderr, p.stderr


def reference_csv(tmp_path) -> pd.DataFrame:
    ref = tmp_path / "ref.csv"
    qio.write_frame(ref, qc.simulate(qc.QuarterCar.paper(), qc.dampers.Linear(3500.0), qc.roads.paper_bump(),
                                     0.3).to_frame())
    return pd.read_csv(ref)


# ------------------------------------------------------------------ refused output paths (issue 15)
@pytest.mark.parametrize("out, words", [("", ("'--out'", "empty")), (".", ("'--out'", "directory")),
                                        ("no_such_dir/run.csv", ("'--out'", "not an existing directory"))])
def test_simulate_refuses_bad_out(tmp_path, out, words):
    p = run_cli(*SIM, "--out", out, cwd=tmp_path)
    one_line_refusal(p, *words)
    assert list(tmp_path.iterdir()) == []  # no file, no directory created


def test_unwritable_place_is_refused_before_work(tmp_path, monkeypatch):
    def no_space(*a, **k):  # a read-only file system or /proc: creating a file fails
        raise OSError(30, "Read-only file system")

    monkeypatch.setattr(qio.tempfile, "mkstemp", no_space)
    with pytest.raises(InputError, match="'--out' must be a writable place.*Read-only file system"):
        qio.check_outputs(files={"--out": tmp_path / "x.csv"})
    with pytest.raises(InputError, match="'--out' must be a writable place"):
        qio.check_outputs(dirs={"--out": tmp_path / "new"})


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only directory")
def test_read_only_directory_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        one_line_refusal(run_cli(*SIM, "--out", ro / "run.csv"), "'--out'", "writable")
    finally:
        ro.chmod(0o755)


@pytest.mark.parametrize("cmd", [["dyno", "--freq", "1"], ["frf", "--points", "5"]])
def test_set_commands_refuse_bad_out(tmp_path, cmd):
    (tmp_path / "file").write_text("mine")
    for out, words in (("", ("'--out'", "empty")), ("file", ("'--out'", "must be a directory")),
                       ("a/b/c", ("'--out'", "parent exists"))):
        one_line_refusal(run_cli(*cmd, "--out", out, cwd=tmp_path), *words)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["file"] and (tmp_path / "file").read_text() == "mine"


# ------------------------------------------------------------------ the user's own files (issue 21)
def test_simulate_out_equal_to_scenario_refused(tmp_path):
    sc = tmp_path / "my.toml"
    text = '[road]\ntype = "paper-bump"\n[simulation]\nt_end = 0.3\n[damper]\ntype = "linear"\nc = 1500.0\n'
    sc.write_text(text)
    link = tmp_path / "alias.toml"
    os.link(sc, link)  # the same inode under another name
    for out in (sc, tmp_path / "." / "my.toml", link):
        one_line_refusal(run_cli("simulate", "--scenario", sc, "--out", out), "'--out'", "input")
    assert sc.read_text() == text


def test_simulate_out_equal_to_damper_file_refused(tmp_path):
    law = tmp_path / "law.json"
    text = json.dumps(qc.dampers.Linear(2000.0).to_dict())
    law.write_text(text)
    sym = tmp_path / "sym.json"
    sym.symlink_to(law)
    for out in (law, sym):
        one_line_refusal(run_cli(*SIM, "--damper-file", law, "--out", out), "'--out'", "input")
    assert law.read_text() == text


def test_fit_save_equal_to_data_refused(tmp_path):
    data = tmp_path / "data.json"  # a CSV under a .json name, as --save would accept
    v = np.linspace(-1, 1, 21)
    text = "velocity,force\n" + "".join(f"{a:.3f},{1500 * a:.3f}\n" for a in v)
    data.write_text(text)
    one_line_refusal(run_cli("fit", data, "--model", "linear", "--save", data), "'--save'", "input")
    assert data.read_text() == text


def test_two_outputs_the_same_file_refused():
    with pytest.raises(InputError, match="'--save' and '--plot' name the same output"):
        qio.check_outputs(files={"--save": "a.json", "--plot": "./a.json"})


def test_write_protected_file_refused(tmp_path):
    out = tmp_path / "keep.csv"
    out.write_text("precious\n")
    out.chmod(0o444)
    one_line_refusal(run_cli(*SIM, "--out", out), "'--out'", "write-protected")
    assert out.read_text() == "precious\n" and stat.S_IMODE(out.stat().st_mode) == 0o444


def test_symlink_is_followed_not_replaced(tmp_path):
    target = tmp_path / "real.csv"
    target.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    p = run_cli(*SIM, "--out", link)
    assert p.returncode == 0, p.stderr
    assert link.is_symlink() and os.readlink(link) == str(target)
    pd.testing.assert_frame_equal(pd.read_csv(target), reference_csv(tmp_path))
    assert not list(tmp_path.glob(".*.part"))


def test_hard_link_keeps_identity(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    a.write_text("old\n")
    os.link(a, b)
    ino = a.stat().st_ino
    assert run_cli(*SIM, "--out", a).returncode == 0
    assert a.stat().st_ino == ino and a.stat().st_nlink == 2
    assert b.read_text() == a.read_text() and b.read_text().startswith("t,road,")


def test_existing_file_keeps_its_mode(tmp_path):
    out = tmp_path / "run.csv"
    out.write_text("old\n")
    out.chmod(0o640)
    assert run_cli(*SIM, "--out", out).returncode == 0
    assert stat.S_IMODE(out.stat().st_mode) == 0o640 and out.read_text().startswith("t,road,")


def test_fifo_is_written_not_replaced(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = {}

    def reader():
        with open(fifo) as fh:
            got["text"] = fh.read()

    th = threading.Thread(target=reader)
    th.start()
    p = run_cli(*SIM, "--out", fifo, timeout=120)
    th.join(60)
    assert p.returncode == 0, p.stderr
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    pd.testing.assert_frame_equal(pd.read_csv(io.StringIO(got["text"])), reference_csv(tmp_path))


# ------------------------------------------------------------------ stdout and closed pipes (issue 15)
def test_out_dash_writes_csv_to_stdout(tmp_path):
    p = run_cli(*SIM, "--out", "-", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    pd.testing.assert_frame_equal(pd.read_csv(io.StringIO(p.stdout)), reference_csv(tmp_path))
    assert "wrote standard output" in p.stderr and not (tmp_path / "-").exists()


@pytest.mark.parametrize("out", ["-", "run.csv"])
def test_closed_pipe_ends_quietly(tmp_path, out):
    env = {**os.environ, "PYTHONPATH": PKG_PATH}
    proc = subprocess.Popen([sys.executable, "-m", "quartercar", "simulate", "--t-end", "2", "--out", out],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, cwd=tmp_path)
    first = proc.stdout.readline().decode()
    proc.stdout.close()  # what `| head -1` does
    err = proc.stderr.read().decode()
    code = proc.wait(120)
    assert "Traceback" not in err and "BrokenPipe" not in err, err
    # 128 + SIGPIPE when output was left unread; the short summary may fit the pipe's buffer and end 0
    assert code == 141 if out == "-" else code in (0, 141)
    assert first.startswith("t,road,body_disp," if out == "-" else "wrote run.csv")


def test_no_negative_zero_in_csv(tmp_path):
    out = tmp_path / "z.csv"
    qio.write_frame(out, pd.DataFrame({"a": [-0.0, 1.5, -2.0], "b": [np.nan, -0.0, 0.0], "n": [1, 2, 3]}))
    assert out.read_text().splitlines() == ["a,b,n", "0,,1", "1.5,0,2", "-2,0,3"]


# ------------------------------------------------------------------ sets of files (issue 21)
def _dyno(tmp_path, out, monkeypatch=None, fail_after=None):
    from quartercar.cli import dyno as cli_dyno
    from quartercar.cli import main

    if fail_after is not None:
        real, calls = cli_dyno.save_figure, []

        def failing(fig, path, *a, **k):
            calls.append(path)
            if len(calls) > fail_after:
                raise KeyboardInterrupt
            real(fig, path, *a, **k)

        monkeypatch.setattr(cli_dyno, "save_figure", failing)
    return main(["dyno", "--freq", "1,2", "--out", str(out)])


def test_dyno_interrupted_leaves_no_partial_set(tmp_path, monkeypatch, capsys):
    new = tmp_path / "rig"
    assert _dyno(tmp_path, new, monkeypatch, fail_after=1) == 130
    assert not new.exists() and list(tmp_path.iterdir()) == []
    old = tmp_path / "old"
    old.mkdir()
    (old / "mine.txt").write_text("mine")
    assert _dyno(tmp_path, old, monkeypatch, fail_after=2) == 130
    assert [x.name for x in old.iterdir()] == ["mine.txt"]  # nothing new, nothing hidden left


def test_dyno_set_complete_and_other_files_kept(tmp_path, capsys):
    out = tmp_path / "rig"
    out.mkdir()
    (out / "mine.txt").write_text("mine")
    assert _dyno(tmp_path, out) == 0
    names = sorted(x.name for x in out.iterdir())
    assert names == ["dyno_1hz.csv", "dyno_2hz.csv", "loops_1hz.png", "loops_2hz.png", "loops_all.png", "mine.txt",
                     "peak_force_velocity.png", "summary.csv"]
    c = 3500.0  # the default linear law: peak force c X w, energy pi c w X^2 per cycle
    s = pd.read_csv(out / "summary.csv")
    w = 2 * np.pi * s["frequency_hz"]
    np.testing.assert_allclose(s["peak_rebound_force_n"], c * 0.05 * w, rtol=1e-9)  # a sample sits on the peak
    np.testing.assert_allclose(s["energy_per_cycle_j"], np.pi * c * w * 0.05 ** 2, rtol=1e-9)


def test_paper_failure_leaves_no_partial_set(tmp_path, monkeypatch, capsys):
    from quartercar.cli import main
    from quartercar.studies.paper import report as paper

    def broken(*a, **k):  # report.md is the last file of the set
        raise KeyboardInterrupt

    monkeypatch.setattr(paper, "write_text", broken)
    out = tmp_path / "paper"
    assert main(["paper", "--no-identify", "--out", str(out)]) == 130
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_optimise_failure_leaves_no_partial_set(tmp_path, monkeypatch, capsys):
    from quartercar.cli import main
    from quartercar.studies import optimise as opt

    spec = tmp_path / "o.toml"
    spec.write_text((ROOT / "examples" / "optimise_piecewise.toml").read_text()
                    .replace("maxiter = 40", "maxiter = 1").replace("samples = 2000", "samples = 8")
                    .replace("popsize = 10", "popsize = 2"))

    def broken(*a, **k):  # the Pareto figure comes after optimum.toml and pareto.csv
        raise KeyboardInterrupt

    monkeypatch.setattr(opt, "plot_pareto", broken)
    out = tmp_path / "o"
    assert main(["optimise", str(spec), "--out", str(out), "--no-progress"]) == 130
    # none of the set is in place; the Pareto sweep's chunks wait in .partial/ for a resume
    assert [x.name for x in out.iterdir()] == [opt.SWEEP_RESUME]
    assert sorted(x.name for x in tmp_path.iterdir()) == ["o", "o.toml"]
    assert main(["optimise", str(spec), "--out", str(spec)]) == 2  # the spec is the input


def test_staged_commit_refuses_to_overwrite_an_input(tmp_path):
    out = tmp_path / "set"
    out.mkdir()
    law = out / "summary.csv"
    law.write_text("input")
    with pytest.raises(InputError, match="is an input"):
        with qio.staged_dir(out, inputs=[law]) as stage:
            (stage / "a.csv").write_text("new")
            (stage / "summary.csv").write_text("new")
    assert sorted(x.name for x in out.iterdir()) == ["summary.csv"] and law.read_text() == "input"


def test_staged_replace_swaps_the_whole_folder_or_leaves_it(tmp_path):
    out = tmp_path / "set"
    out.mkdir()
    (out / "old.csv").write_text("old")
    with pytest.raises(KeyboardInterrupt), qio.staged_dir(out, replace=True) as stage:
        assert stage.parent == tmp_path  # beside out, so the swap is a rename
        (stage / "new.csv").write_text("new")
        raise KeyboardInterrupt
    assert [x.name for x in tmp_path.iterdir()] == ["set"] and [x.name for x in out.iterdir()] == ["old.csv"]
    with qio.staged_dir(out, replace=True) as stage:
        (stage / "new.csv").write_text("new")
    assert [x.name for x in tmp_path.iterdir()] == ["set"] and [x.name for x in out.iterdir()] == ["new.csv"]
    assert (out / "new.csv").read_text() == "new"


def test_disk_full_is_one_line_and_leaves_nothing(tmp_path, monkeypatch):
    def full(self, *a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(pd.DataFrame, "to_csv", full)
    with pytest.raises(InputError, match="Cannot write .*No space left on device"):
        qio.write_frame(tmp_path / "x.csv", pd.DataFrame({"a": [1.0]}))
    assert list(tmp_path.iterdir()) == []
