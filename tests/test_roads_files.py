"""read_profile and the CLI's roads in space: formats accepted, bad files refused in one line."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from conftest import PKG_PATH

import quartercar as qc
from quartercar.errors import InputError

R = qc.roads
D = np.array([0.0, 0.5, 1.25, 2.0, 3.5])
Z = np.array([0.0, 0.004, -0.0025, 0.001, 0.0])


@pytest.mark.parametrize("text", [
    "distance,elevation\n" + "".join(f"{d},{z}\n" for d, z in zip(D, Z)),
    "# exported by a profiler\n" + "".join(f"{d} {z}\n" for d, z in zip(D, Z)),
    "".join(f"{d}\t{z}\n" for d, z in zip(D, Z)),
    "".join(f"{d}, {z}\n" for d, z in zip(D, Z)),
    "Distance, Elevation\n" + "".join(f"{d:.6e},{z:.6e}\n" for d, z in zip(D, Z)),
])
def test_read_profile_formats(tmp_path, text):
    f = tmp_path / "p.txt"
    f.write_text(text)
    p = R.read_profile(f)
    s = np.linspace(-1.0, 4.0, 501)
    np.testing.assert_allclose(p.elevation(s), np.interp(s, D, Z), atol=1e-15)
    assert (p.start, p.end) == (0.0, 3.5)


@pytest.mark.parametrize("content, message", [
    ("distance,elevation\n0,0\n1,0.01\n0.5,0\n", "strictly increasing distance (data row 3: 0.5 m after 1 m)"),
    ("distance,elevation\n0,0\n1,0.01\n1,0\n", "strictly increasing distance"),
    ("0 0\n1 nan\n2 0\n", "not finite in data row 2"),
    ("0\n1\n2\n", "must have 2 columns"),
    ("0,0,1\n1,0,1\n", "must have 2 columns"),
    ("x,y\n0,0\n1,0\n", "header 'distance,elevation'"),
    ("0,0\n1,abc\n", "not two columns of numbers"),
    ("0,0\n", "at least 2 rows"),
    ("# nothing\n\n", "has no data"),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00", "is a binary file"),
])
def test_read_profile_refuses(tmp_path, content, message):
    f = tmp_path / "bad.csv"
    f.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(InputError, match=message.replace("(", r"\(").replace(")", r"\)")) as e:
        R.read_profile(f)
    assert "\n" not in str(e.value)


def test_cli_road_file_equals_the_api(tmp_path, cli):
    f = tmp_path / "p.csv"
    pd.DataFrame({"distance": D * 10, "elevation": Z}).to_csv(f, index=False)
    out = tmp_path / "run.csv"
    r = cli("simulate", "--road-file", f, "--speed-kmh", "60", "--out", out)
    assert r.returncode == 0, r.stderr
    road = R.read_profile(f).at_speed(60 / 3.6)
    ref = qc.simulate(qc.QuarterCar.paper(), qc.dampers.Linear(3500.0), road, t_end=35 / (60 / 3.6) + 3.0)
    df = pd.read_csv(out)
    assert len(df) == ref.t.size
    np.testing.assert_allclose(df["body_acc"], ref.body_acc, rtol=1e-9, atol=1e-12)


def test_cli_iso8608_and_hump_equal_the_api(tmp_path, cli):
    out = tmp_path / "iso.csv"
    assert cli("simulate", "--road", "iso8608", "--road-class", "D", "--length", "50", "--speed-kmh", "80",
               "--seed", "1", "--out", out).returncode == 0
    road = R.iso8608("D", 50.0, seed=1).at_speed(80 / 3.6)
    ref = qc.simulate(qc.QuarterCar.paper(), qc.dampers.Linear(3500.0), road, t_end=50 / (80 / 3.6) + 3.0)
    np.testing.assert_allclose(pd.read_csv(out)["road"], ref.road, rtol=1e-9, atol=1e-13)  # CSV: 10 digits
    out = tmp_path / "hump.csv"
    assert cli("simulate", "--road", "hump", "--hump-height", "0.08", "--hump-plateau", "0", "--obstacle-at", "5",
               "--speed-kmh", "18", "--footprint", "0.15", "--out", out).returncode == 0
    road = R.speed_hump(0.08, 1.8, 0.0, start=5.0).at_speed(5.0, footprint=0.15)
    df = pd.read_csv(out)
    np.testing.assert_allclose(df["road"], road.displacement(df["t"].to_numpy()), rtol=1e-9, atol=1e-13)
    assert df["road"].max() == pytest.approx(0.08, abs=2e-3)  # the footprint rounds the apex off


@pytest.mark.parametrize("args, message", [
    (["--road", "hump", "--seed", "3", "--speed-kmh", "20"], "'--seed' does not apply to --road hump"),
    (["--road", "paper-bump", "--speed-kmh", "20"], "'--speed-kmh' does not apply to --road paper-bump"),
    (["--road", "iso8608", "--hump-height", "0.1", "--speed-kmh", "20"], "'--hump-height' does not apply"),
    (["--road", "pothole", "--cleat-length", "0.1", "--speed-kmh", "20"], "'--cleat-length' does not apply"),
    (["--road", "iso8608"], "'--speed-kmh' is required"),
    (["--road", "iso8608", "--road-class", "Z", "--speed-kmh", "20"], "'road_class' must be one of A-H"),
    (["--road", "hump", "--speed-kmh", "-5"], "'--speed-kmh' must be positive"),
    (["--road", "hump", "--road-file", "x.csv", "--speed-kmh", "5"], "exclude each other"),
    (["--road-file", "p.csv", "--speed-kmh", "60", "--road-class", "C"], "'--road-class' does not apply to --road-file"),
    (["--road-file", "p.csv", "--speed-kmh", "60"], "strictly increasing distance"),
    (["--road-file", "missing.csv", "--speed-kmh", "60"], "Cannot read the road profile file"),
    (["--scenario", "s.toml", "--speed-kmh", "60"], "'--speed-kmh' does not apply with --scenario"),
])
def test_cli_bad_road_exits_2_one_line_no_output(tmp_path, args, message):
    (tmp_path / "p.csv").write_text("distance,elevation\n0,0\n2,0.01\n1,0\n")
    out = tmp_path / "run.csv"
    p = subprocess.run([sys.executable, "-m", "quartercar", "simulate", *args, "--out", str(out)],
                       check=False, capture_output=True, text=True, cwd=tmp_path,
                       env={**os.environ, "PYTHONPATH": PKG_PATH})
    assert p.returncode == 2, p.stderr
    assert message in p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert not out.exists() and sorted(x.name for x in tmp_path.iterdir()) == ["p.csv"]


def test_scenario_tables_of_roads_in_space():
    got = R.from_dict({"type": "speed-hump", "height": 0.07, "ramp": 1.5, "plateau": 2.5, "start": 12.0,
                       "speed": 10.0})
    np.testing.assert_array_equal(got.kernel_params(), R.speed_hump(0.07, 1.5, 2.5, start=12.0).at_speed(10.0)
                                  .kernel_params())
    iso = R.from_dict({"type": "iso8608", "road_class": "B", "length": 100.0, "seed": 3, "speed": 20.0,
                       "footprint": 0.2})
    np.testing.assert_array_equal(iso.kernel_params(),
                                  R.iso8608("B", 100.0, seed=3).at_speed(20.0, footprint=0.2).kernel_params())
    prof = R.from_dict({"type": "profile", "distance": [0.0, 1.0, 3.0], "elevation": [0.0, 0.01, 0.0], "speed": 2.0})
    np.testing.assert_allclose(prof.breakpoints(), [0.0, 0.5, 1.5])
    with pytest.raises(InputError, match="'road.heigth' does not apply"):
        R.from_dict({"type": "speed-hump", "heigth": 0.07, "speed": 5.0})
    with pytest.raises(InputError, match="missing the key 'speed'"):
        R.from_dict({"type": "cleat", "height": 0.02, "length": 0.1})
    with pytest.raises(InputError, match="'road.path' must be the path of a profile file, a string"):
        R.from_dict({"type": "profile-file", "path": 3, "speed": 5.0})
    with pytest.raises(InputError, match="needs the keys path"):
        R.from_dict({"type": "profile-file", "speed": 5.0})


def test_read_profile_refuses_a_fifo_without_waiting_and_skips_a_bom(tmp_path):
    import os

    f = tmp_path / "fifo.csv"
    os.mkfifo(f)
    with pytest.raises(InputError, match="is not a regular file"):
        R.read_profile(f)
    g = tmp_path / "bom.csv"
    g.write_bytes("\ufeffdistance,elevation\n0,0\n1,0.01\n".encode("utf-8"))
    p = R.read_profile(g)
    assert (p.start, p.end) == (0.0, 1.0)


@pytest.mark.parametrize("content, message", [
    ("distance,elevation\n0,0\n1,nan\n2,0\n", "has a value that is not finite in data row 2"),
    ("0\n1\n2\n", "must have 2 columns (distance, elevation; got 1)"),
    ("x,y\n0,0\n1,0\n", "must have the header 'distance,elevation'"),
    ("0,0\n1,abc\n", "is not two columns of numbers"),
    ("0,0\n", "needs at least 2 rows"),
    (b"\x89PNG\r\n\x1a\n\x00\x00", "is a binary file"),
])
def test_cli_bad_profile_files_exit_2_one_line_no_output(tmp_path, cli, content, message):
    f = tmp_path / "bad.csv"
    f.write_bytes(content if isinstance(content, bytes) else content.encode())
    out = tmp_path / "run.csv"
    r = cli("simulate", "--road-file", f, "--speed-kmh", "60", "--out", out)
    assert r.returncode == 2 and message in r.stderr and str(f) in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr and r.stdout == ""
    assert sorted(x.name for x in tmp_path.iterdir()) == ["bad.csv"]


def test_cli_output_never_replaces_the_profile_it_reads(tmp_path, cli):
    f = tmp_path / "p.csv"
    f.write_text("distance,elevation\n0,0\n1,0.01\n2,0\n")
    before = f.read_bytes()
    r = cli("simulate", "--road-file", f, "--speed-kmh", "60", "--out", f)
    assert r.returncode == 2 and "names the input file" in r.stderr, r.stderr
    (tmp_path / "s.toml").write_text('[road]\ntype = "profile-file"\npath = "p.csv"\nspeed = 5.0\n'
                                     '[damper]\ntype = "linear"\nc = 3500.0\n')
    r2 = cli("simulate", "--scenario", tmp_path / "s.toml", "--out", f)
    assert r2.returncode == 2 and "names the input file" in r2.stderr and len(r2.stderr.strip().splitlines()) == 1
    assert f.read_bytes() == before
