"""The paper reproduction (`quartercar paper`), checked against the paper's published tables."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pandas as pd
import pytest

from quartercar import scenario
from quartercar.cli import main
from quartercar.simulate import simulate
from quartercar.studies import paper

PUB = paper.published_tables()


def _paper_dict() -> dict:
    return tomllib.loads(scenario.builtin("paper").read_text())


@pytest.fixture(scope="module")
def study():
    return paper.run_study(scenario.load(scenario.builtin("paper")))


def _rel(study, model, metric):
    row = study.table3[(study.table3.model == model) & (study.table3.metric == metric)].iloc[0]
    return row.simulated / row.published - 1.0


@pytest.mark.parametrize("model, tol", [("linear", 0.01), ("polynomial", 0.02), ("piecewise", 0.03)])
@pytest.mark.parametrize("metric", ["peak_body_acc", "peak_body_disp", "peak_susp_defl"])
def test_table3_peaks_match_the_paper(study, model, metric, tol):
    assert abs(_rel(study, model, metric)) < tol


def test_published_tables_shipped_equal_the_reference():
    # the package copy must be the transcription in the shared reference (when that is present)
    from pathlib import Path

    ref = Path("/work/shared/reference/paper_tables.toml")
    if not ref.exists():
        pytest.skip("shared reference not present")
    assert tomllib.loads(ref.read_text()) == PUB


def test_identified_c_c2_matches_the_scenario_and_supports_the_literal_form(study):
    idn = study.identification
    stored = _paper_dict()["identified"]["c_c2"]
    for form, r in idn.results.items():
        assert abs(r.parameters["c_c2"] - stored[form]) < 1.0, form
    prop, cont = idn.results["proportional"], idn.results["continuous"]
    assert idn.best_form == "proportional"
    assert prop.rms_residual < 0.015 < cont.rms_residual
    # the scenario's piecewise law is the literal form with the stored value
    pw = study.scenario.dampers["piecewise"]
    assert pw.form == "proportional" and pw.compression[1] == stored["proportional"]


@pytest.mark.parametrize("form, true_c", [("proportional", 720.0), ("continuous", 450.0)])
def test_identification_recovers_a_known_c_c2(form, true_c):
    sc = scenario.load(scenario.builtin("paper"))
    m = simulate(sc.car, paper.with_c_c2(paper.piecewise_template(sc), true_c, form), sc.road).metrics()
    targets = {k: m[k] for k in paper.IDENTIFY_TARGETS}
    r = paper.identify_c_c2(sc, targets).results[form]
    assert r.parameters["c_c2"] == pytest.approx(true_c, abs=0.5)
    assert r.rms_residual < 1e-4


def test_rms_window_scan_recovers_a_known_window(study):
    t0, t1 = 0.40, 2.50
    fake = {m: {f"rms_{q}": study.results[m].metrics(window=(t0, t1))[f"rms_{q}"] for q in paper.RMS_QUANTITIES}
            for m in paper.SIMULINK_MODELS}
    w = paper.scan_rms_windows(study.results, fake)
    assert (w.t0, w.t1) == pytest.approx((t0, t1), abs=1e-9)
    assert w.rms_rel_error < 1e-9


def test_rms_window_used_in_table3_and_fit_quality(study):
    w = study.rms_window
    assert 0.0 <= w.t0 < w.t1 <= 10.0
    # the fitted window explains the published RMS far better than the whole run
    whole = w.candidates.set_index("definition").loc["whole run", "rms_rel_error"]
    assert w.rms_rel_error < 0.06 < 0.3 < whole
    r = study.results["piecewise"].metrics(window=(w.t0, w.t1))
    row = study.table3[(study.table3.model == "piecewise") & (study.table3.metric == "rms_body_acc")].iloc[0]
    assert row.simulated == pytest.approx(r["rms_body_acc"], rel=1e-12)


def test_table_columns_and_rows(study):
    assert list(study.table2.columns) == ["metric", "model", "published_simulink", "published_adams", "simulated",
                                          "rel_diff_simulink"]
    assert list(study.table3.columns) == ["metric", "model", "published", "simulated", "rel_diff"]
    assert set(study.table2.model) == {"linear", "piecewise"} and len(study.table2) == 8
    assert set(study.table3.model) == {"linear", "piecewise", "polynomial", "hysteresis"} and len(study.table3) == 24
    assert study.table2.set_index(["model", "metric"]).loc[("linear", "peak_body_acc"), "published_adams"] == 9.07


def test_hysteresis_column_empty_without_the_law_and_filled_with_it(study):
    # the shipped scenario has a (calibrated) hysteresis law; a copy without it leaves the column empty
    assert study.table3[study.table3.model == "hysteresis"].simulated.notna().all()
    bare = _paper_dict()
    del bare["dampers"]["hysteresis"]
    st0 = paper.run_study(scenario.from_dict(bare), identify=False)
    empty = st0.table3[st0.table3.model == "hysteresis"]
    assert empty.simulated.isna().all()
    assert any("hysteresis" in n for n in st0.notes)
    # any law named 'hysteresis' in the scenario fills the column, with no code change
    d = _paper_dict()
    d["dampers"]["hysteresis"] = {"type": "lookup", "velocity": [-2.0, 0.0, 2.0], "force": [-1500.0, 0.0, 3000.0]}
    sc = scenario.from_dict(d)
    st = paper.run_study(sc, identify=False)
    h = st.table3[st.table3.model == "hysteresis"].set_index("metric")
    direct = simulate(sc.car, sc.dampers["hysteresis"], sc.road).metrics()
    assert h.loc["peak_body_acc", "simulated"] == pytest.approx(direct["peak_body_acc"], rel=1e-12)
    assert h.simulated.notna().all()
    assert not any("hysteresis" in n for n in st.notes)
    assert "hysteresis" in st.adams_results  # Fig. 8 hook fires
    assert paper.figure8(st) is not None


def test_natural_frequencies_closed_form(study):
    nf = study.natural_frequencies.set_index("mode")
    car = study.scenario.car
    assert nf.loc["body", "eq_as_printed_hz"] == pytest.approx(1.12, abs=0.005)
    assert nf.loc["wheel hop", "eq_as_printed_hz"] == pytest.approx(11.17, abs=0.01)
    # exact undamped: roots of m_s m_u w^4 - (m_s (k_s + k_t) + m_u k_s) w^2 + k_s k_t = 0
    a, b, c = car.m_s * car.m_u, -(car.m_s * (car.k_s + car.k_t) + car.m_u * car.k_s), car.k_s * car.k_t
    w2 = sorted(np.roots([a, b, c]).real)
    assert nf.undamped_hz.to_numpy() == pytest.approx(np.sqrt(w2) / (2 * math.pi), rel=1e-9)
    assert 0 < nf.loc["body", "damping_ratio"] < 1 and nf.loc["body", "damped_hz"] < nf.loc["body", "undamped_hz"]


def test_cli_writes_everything(tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["paper", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Table 3" in text and "c_c2" in text
    for name in ("table2.csv", "table3.csv", "natural_frequencies.csv", "report.md", "fig1_damper_laws.png",
                 "fig3_road_profile.png", "fig7_linear_vs_piecewise.png", "fig9_all_models.png"):
        assert (out / name).stat().st_size > 0, name
    t3 = pd.read_csv(out / "table3.csv")
    assert list(t3.columns) == ["metric", "model", "published", "simulated", "rel_diff"]
    assert t3[t3.model == "hysteresis"].simulated.notna().all()  # the scenario's calibrated hysteresis law
    assert (out / "fig1_damper_laws.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.glob("*.part"))
    report = (out / "report.md").read_text()
    for topic in ("Sign convention", "c_c2 missing, Eq. 2 typo", "Peak = largest positive value",
                  "Initial state", "RMS window and sampling", "Table 2 vs Table 3", "Adams STEP road vs Eq. 11",
                  "Hysteresis column"):
        assert f"**{topic}" in report, topic
    for name in ("fig1_damper_laws.png", "fig3_road_profile.png", "fig7_linear_vs_piecewise.png",
                 "fig9_all_models.png"):
        assert f"]({name})" in report


def test_cli_out_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["paper", "--out", str(f)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--out" in err
    assert f.read_text() == "x"


def test_cli_unreadable_scenario(tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["paper", "--out", str(out), "--scenario", str(tmp_path / "missing.toml")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "scenario" in err
    assert not out.exists()
    bad = tmp_path / "bad.toml"
    bad.write_text("[car\n")
    assert main(["paper", "--out", str(out), "--scenario", str(bad)]) == 2
    assert not out.exists()


def test_figure_hooks_fig10_drawn_when_frequency_provides_it(study, tmp_path, monkeypatch):
    from quartercar import frequency

    path = tmp_path / "fig10.png"
    if not hasattr(frequency, "paper_fig10"):
        assert paper.FIGURE_HOOKS["fig10_frequency_response.png"](study, path) is None
    calls = []
    monkeypatch.setattr(frequency, "paper_fig10", lambda sc, out: (calls.append(sc), out.write_bytes(b"png")),
                        raising=False)
    assert paper.FIGURE_HOOKS["fig10_frequency_response.png"](study, path) == path
    assert calls == [study.scenario] and path.read_bytes() == b"png"
    md = paper.report_markdown(study, {"fig10_frequency_response.png": path, "fig8_adams_with_hysteresis.png": None})
    assert "![fig10_frequency_response.png](fig10.png)" in md and "Fig. 8 needs a hysteresis damper" in md


def test_cli_users_scenario_copy(tmp_path, capsys):
    # a user's scenario without the paper's laws: the study runs, the missing columns stay empty and say why
    sc = tmp_path / "mine.toml"
    sc.write_text('[car]\nm_s = 400.0\n[road]\ntype = "paper-bump"\n'
                  '[dampers.soft]\ntype = "linear"\nc = 1500.0\n')
    out = tmp_path / "res"
    assert main(["paper", "--out", str(out), "--scenario", str(sc), "--no-identify"]) == 0
    text = capsys.readouterr().out
    assert "no damper named 'piecewise'" in text
    t3 = pd.read_csv(out / "table3.csv")
    assert t3.simulated.isna().all()
    nf = pd.read_csv(out / "natural_frequencies.csv")
    assert nf.linear_c_s.tolist() == [1500.0, 1500.0]  # the damped modes use the scenario's linear law
    assert "soft" in (out / "report.md").read_text()


def test_cli_out_below_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["paper", "--out", str(f / "sub")]) == 2
    assert "--out" in capsys.readouterr().err


def test_adams_road_comparison(study):
    a = study.table2_adams.set_index(["model", "metric"])
    direct = simulate(study.scenario.car, study.scenario.dampers["linear"], paper._roads.adams_step_bump()).metrics()
    assert a.loc[("linear", "peak_body_acc"), "simulated"] == pytest.approx(direct["peak_body_acc"], rel=1e-12)
    assert a.loc[("linear", "peak_body_acc"), "rel_diff_adams"] == pytest.approx(direct["peak_body_acc"] / 9.07 - 1)
