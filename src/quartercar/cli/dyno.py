"""``quartercar dyno``: virtual damper test rig (sinusoidal displacement tests)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .. import dyno as _dyno
from ..errors import InputError
from ..io import save_figure, write_frame
from . import common


def register(sub) -> None:
    p = sub.add_parser(
        "dyno", help="virtual damper test rig: sinusoidal tests, loops, peak force vs peak velocity",
        description="Drive a damper law with the standard sinusoidal displacement x(t) = X sin(2 pi f t) "
                    "(X = --stroke, the displacement amplitude in m; peak velocity X 2 pi f). Laws with "
                    "internal state are run to a periodic steady state before one cycle is recorded. Writes "
                    "per frequency DIR/dyno_<f>hz.csv (t,displacement,velocity,force in s, m, m/s, N) and "
                    "DIR/loops_<f>hz.png (F-x and F-v loops), plus DIR/loops_all.png, "
                    "DIR/peak_force_velocity.png and DIR/summary.csv (peak forces, energy per cycle).")
    common.add_damper_options(p)
    p.add_argument("--stroke", type=float, default=0.05,
                   help="displacement amplitude X of x = X sin(w t), m (%(default)s)")
    p.add_argument("--freq", default="0.5,1,2,4", help="test frequencies, Hz, comma-separated (%(default)s)")
    p.add_argument("--samples-per-cycle", type=int, default=2000,
                   help="samples (RK4 steps) per cycle; raised automatically for fast internal states (%(default)s)")
    p.add_argument("--out", type=Path, default=Path("dyno"), help="output directory (%(default)s)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=run)


def run(a: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    try:
        freqs = [float(x) for x in a.freq.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"The parameter '--freq' must be comma-separated numbers, Hz (got {a.freq!r}).") from None
    if not freqs or any(not f > 0 for f in freqs):
        raise InputError(f"The parameter '--freq' must hold positive frequencies, Hz (got {a.freq!r}).")
    if not a.stroke > 0:
        raise InputError(f"The parameter '--stroke' must be positive, m (got {a.stroke:g}).")
    if a.out.exists() and not a.out.is_dir():
        raise InputError(f"The parameter '--out' must be a directory (got the file '{a.out}').")
    law = common.damper_from_args(a)
    cycles = _dyno.sweep(law, a.stroke, freqs, progress=True, samples_per_cycle=a.samples_per_cycle)
    for c in cycles:  # everything computed; now write
        tag = f"{c.frequency:g}hz"
        write_frame(a.out / f"dyno_{tag}.csv", c.to_frame())
        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
        c.plot(axes)
        fig.suptitle(f"{law.name}: {c.frequency:g} Hz, energy per cycle {c.energy:.4g} J")
        save_figure(fig, a.out / f"loops_{tag}.png")
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for c in cycles:
        c.plot(axes)
    fig.suptitle(f"{law.name}: stroke {a.stroke * 1e3:g} mm")
    save_figure(fig, a.out / "loops_all.png")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    _dyno.plot_peak_curve(cycles, ax)
    save_figure(fig, a.out / "peak_force_velocity.png")
    table = _dyno.peak_curve(cycles)
    write_frame(a.out / "summary.csv", table)
    if a.json:
        print(json.dumps({"damper": law.to_dict(), "stroke_m": a.stroke, "tests": table.to_dict("records")}))
    else:
        print(f"damper: {law!r}, stroke X = {a.stroke:g} m")
        print(table.to_string(index=False, float_format=lambda x: f"{x:.5g}"))
        print(f"wrote {len(cycles)} tests to {a.out}/")
    return 0
