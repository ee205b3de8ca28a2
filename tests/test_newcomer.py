"""Newcomer papercuts: what the README, the help texts and the shipped data promise exists."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path
from conftest import PKG_PATH

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_parquet_dependency_in_the_base_install():
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    assert any(re.match(r"pyarrow\b", d) for d in deps), deps


def test_shipped_csv_headers_print_plain_numbers():
    for p in (ROOT / "src" / "quartercar" / "data").glob("*.csv"):
        header = [ln for ln in p.read_text().splitlines() if ln.startswith("#")]
        assert header and not any("np." in ln for ln in header), (p.name, header)
    head = (ROOT / "src" / "quartercar" / "data" / "synthetic_fv_polynomial.csv").read_text().splitlines()[0]
    import quartercar as qc

    assert str([float(a) for a in qc.dampers.Polynomial.paper().coefficients]) in head


def test_readme_figure_names_are_the_files_paper_writes():
    from quartercar.studies.paper import FIGURE_HOOKS

    named = set(re.findall(r"`(fig\d+[a-z_]*\.png)`", README))
    assert named and named <= set(FIGURE_HOOKS), named - set(FIGURE_HOOKS)


def _readme_commands() -> list[list[str]]:
    commands, inside, pending = [], False, ""
    for ln in README.splitlines():
        if ln.startswith("```"):
            inside = not inside
        elif inside and (pending or ln.startswith("quartercar ")):
            pending += ln.rstrip("\\") + " "
            if not ln.endswith("\\"):
                commands.append(shlex.split(pending))
                pending = ""
    return commands


def test_readme_examples_name_files_that_exist_or_an_earlier_example_writes():
    assert len(_readme_commands()) >= 10
    written: set[str] = set()
    for argv in _readme_commands():
        for i, arg in enumerate(argv):
            prev = argv[i - 1] if i else ""
            if prev in ("--out", "--save", "--plot"):
                written.add(arg)
            elif re.search(r"\.(toml|json|csv)$", arg) and not prev.startswith("--out"):
                assert (ROOT / arg).is_file() or arg in written, (arg, argv)


def test_paper_help_lists_the_figures_it_draws():
    r = subprocess.run([sys.executable, "-m", "quartercar", "paper", "--help"], capture_output=True, text=True,
                       env={"PYTHONPATH": PKG_PATH, "COLUMNS": "200", "PATH": ""}, timeout=120)
    assert r.returncode == 0, r.stderr
    text = " ".join(r.stdout.split())
    assert "Fig. 1, 3, 7, 8 and 9 (Fig. 10 with --fig10)" in text, text
