"""``quartercar sweep``: many variants from a TOML spec, metrics to CSV/Parquet."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..studies import sweep as _sweep


def register(sub) -> None:
    p = sub.add_parser(
        "sweep", help="run a parameter sweep from a TOML spec, write one metrics row per variant",
        description="Vary car, damper and road parameters (lists, ranges or a Latin hypercube) around a base scenario, "
                    "run every variant with the batched kernel and write the varied parameters and the metrics "
                    "(peak_body_acc, rms_body_acc, ... SI units) to CSV or Parquet. An interrupted sweep resumes "
                    "from the chunks kept in <out>.chunks/.")
    p.add_argument("spec", type=Path, help="sweep spec (TOML): [base], [sweep], [parameters.<name>]")
    p.add_argument("--out", type=Path, required=True, help="results file, .csv or .parquet")
    p.add_argument("--samples", type=int, default=None, help="Latin-hypercube samples (overrides [sweep] samples)")
    p.add_argument("--scheduler", default=None,
                   help="Dask scheduler address, e.g. tcp://127.0.0.1:8786 (default: run here, on all cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-plot", action="store_true",
                   help="skip the figure <out>.png (metric against each parameter, comfort against road holding)")
    p.set_defaults(func=run)


def run(a: argparse.Namespace) -> int:
    spec = _sweep.load_spec(a.spec, samples=a.samples)
    frame = _sweep.run_sweep(spec, a.out, scheduler=a.scheduler, progress=not a.no_progress)
    failed = int((frame["status"] != 0).sum())
    print(f"wrote {a.out} ({len(frame)} variants, {len(spec.names)} parameters: {', '.join(spec.names)}"
          + (f"; {failed} failed, NaN metrics" if failed else "") + ")")
    if not a.no_plot:
        png = a.out.with_suffix(".png")
        _sweep.plot_sweep(frame, spec.names, png)
        print(f"wrote {png}")
    best = frame["rms_body_acc"].idxmin()
    print("  lowest rms_body_acc {:.5g} m/s^2 at {}".format(
        frame.loc[best, "rms_body_acc"], ", ".join(f"{n} = {frame.loc[best, n]:.6g}" for n in spec.names)))
    return 0
