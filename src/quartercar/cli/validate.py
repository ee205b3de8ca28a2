"""``quartercar validate``: cross-check against an independent multibody engine."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from .. import scenario as _scenario
from ..errors import InputError, positive
from ..io import check_outputs, save_figure, staged_dir, write_frame

ENGINES = ("exudyn",)


def register(sub) -> None:
    p = sub.add_parser(
        "validate",
        help="cross-check the simulator against a multibody engine (Exudyn), as the paper did with Adams",
        description="Run every damper law of a scenario (default: the paper's) through quartercar and through an "
                    "Exudyn multibody model of the same quarter car (memoryless laws and the hysteresis table as "
                    "user-function connectors, Maxwell and Bouc-Wen with their internal state as an Exudyn ODE1 "
                    "coordinate), and write DIR/validation.csv (metric,model,exudyn_form,quartercar,exudyn,"
                    "rel_diff), DIR/timing.csv and one overlay plot per law (DIR/overlay_<law>.png, the paper's "
                    "Fig. 7 with Exudyn in Adams' place). A law without an Exudyn form is listed as skipped with "
                    "the reason. Exit code 1 if any metric differs by more than 0.5 %. "
                    "Needs the optional extra: pip install 'quartercar[validate]'.",
    )
    p.add_argument("--engine", choices=ENGINES, default="exudyn", help="independent engine (%(default)s)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if absent)")
    p.add_argument("--scenario", type=Path, default=None, help="TOML scenario file (default: the paper's)")
    p.add_argument("--t-end", type=float, default=None, help="end time, s (default: the scenario's)")
    p.add_argument("--exudyn-step", type=float, default=None,
                   help="largest Exudyn time step, s (default 2.5e-4, refined to divide the output spacing)")
    p.set_defaults(func=run)


def run(a: argparse.Namespace) -> int:
    from ..studies import validate as v

    sc = _scenario.load(a.scenario if a.scenario is not None else _scenario.builtin("paper"))
    t_end = positive("--t-end", a.t_end) if a.t_end is not None else sc.t_end
    step = positive("--exudyn-step", a.exudyn_step) if a.exudyn_step is not None else v.DEFAULT_STEP
    if t_end < sc.dt_out:
        raise InputError(f"The parameter '--t-end' must be at least the output spacing {sc.dt_out:g} s "
                         f"(got {t_end:g}).")
    v.run_size(t_end, sc.dt_out, step, names=("--t-end", "--exudyn-step"))
    check_outputs(dirs={"--out": a.out}, inputs=[a.scenario])
    out = Path(a.out)
    try:
        v.require_exudyn()
    except ModuleNotFoundError as e:
        print(f"quartercar validate: error: {e}", file=sys.stderr)
        return 2
    laws, skipped = v.split_laws(sc.dampers)
    for name, why in skipped.items():
        print(f"skipped {name} (not cross-checked): {why}")
    if not laws:
        raise InputError("The scenario has no damper law that the Exudyn model can run.")

    from tqdm import tqdm

    with tqdm(total=2 * len(laws), desc="validate", unit="run", file=sys.stderr) as bar:
        def tick(text: str, done: bool) -> None:
            if done:
                bar.update(1)
            bar.set_postfix_str(text)

        comps = v.cross_check(dataclasses.replace(sc, dampers=laws, t_end=t_end), step=step, progress=tick)

    table = v.validation_frame(comps)
    timing = v.timing_frame(comps)
    with staged_dir(out, inputs=[a.scenario]) as stage:  # the set appears whole or not at all
        write_frame(stage / "validation.csv", table, float_format="%.12g")
        write_frame(stage / "timing.csv", timing)
        for c in comps:
            save_figure(v.overlay_figure(c), stage / f"overlay_{c.name}.png")

    h = comps[0].exudyn.stats["step"]
    print(f"quartercar (compiled kernel) vs Exudyn (multibody model) on {sc.road.name}, t_end = {t_end:g} s, "
          f"Exudyn step = {h:g} s; {len(v.METRICS)} metrics per law (peak and RMS of {', '.join(v.QUANTITIES)})")
    width = max(len(c.name) for c in comps)
    for c in comps:
        print(f"  {c.name:<{width}s}  Exudyn: {c.form}")
        print(f"  {'':<{width}s}  max |rel_diff| = {100 * c.max_rel_diff:.4f} % ({c.worst_metric})   wall time: "
              f"quartercar {c.wall_quartercar * 1e3:.1f} ms, Exudyn {c.wall_exudyn:.2f} s "
              f"(ratio {c.wall_exudyn / c.wall_quartercar:.0f})")
    tot = timing.iloc[-1]
    print(f"  total wall time: quartercar {tot.quartercar_s * 1e3:.1f} ms, Exudyn {tot.exudyn_s:.2f} s, "
          f"ratio Exudyn/quartercar = {tot.ratio:.0f}")
    worst = max(c.max_rel_diff for c in comps)
    verdict = "PASS" if worst <= v.TOLERANCE else "FAIL"
    print(f"{verdict}: largest |rel_diff| {100 * worst:.4f} % (tolerance {100 * v.TOLERANCE:g} %) over "
          f"{len(comps)} cross-checked law(s): {', '.join(c.name for c in comps)}"
          + (f"; not cross-checked: {', '.join(skipped)}" if skipped else ""))
    print(f"wrote {out / 'validation.csv'}, {out / 'timing.csv'}, "
          + ", ".join(str(out / f"overlay_{c.name}.png") for c in comps))
    return 0 if worst <= v.TOLERANCE else 1
