"""Calibrate the paper scenario's hysteresis damper from Table 3 (its hysteresis column).

The paper fed measured hysteresis loops (its ref. [6]) to Adams; the loops are
not published, so the hysteresis law cannot be identified from them. Instead
its parameters are *calibrated* so that the simulated response matches the
published hysteresis response (Table 3), keeping the paper's polynomial law
(Eq. 5) as the backbone:

* Maxwell: Eq. 5 dashpot in series with a stiffness ``k_h`` (one unknown);
* Bouc-Wen: Eq. 5 plus ``alpha z`` (unknowns ``alpha``, ``beta``, ``gamma``; n = 1).

Table 3 does not say over which window its RMS values were taken. The window
used here is the one on a 0.25 s grid that best reproduces the published RMS
values of the linear, piecewise and polynomial models (simulated here); the
peaks do not depend on it. Run from the repository root:
``PYTHONPATH=src python examples/calibrate_paper_hysteresis.py``.
"""

from __future__ import annotations

import itertools
import tomllib
from pathlib import Path

import numpy as np

import quartercar as qc
from quartercar import dampers
from quartercar.calibrate import calibrate
from quartercar.scenario import builtin, load

TABLES = Path("/work/shared/reference/paper_tables.toml")
METRICS = ("peak_body_acc", "rms_body_acc", "peak_body_disp", "rms_body_disp", "peak_susp_defl", "rms_susp_defl")


def best_window(sc, table3, step=0.05):
    runs = {m: sc.run(m) for m in ("linear", "piecewise", "polynomial")}
    grid = np.round(np.arange(0.0, sc.t_end + 1e-9, step), 10)
    best = None
    for t0, t1 in itertools.combinations(grid, 2):
        if t1 - t0 < 0.5:
            continue
        err = [runs[m].metrics(window=(t0, t1))[q] / table3[m][q] - 1.0 for m in runs
               for q in ("rms_body_acc", "rms_body_disp", "rms_susp_defl")]
        c = float(np.sqrt(np.mean(np.square(err))))
        if best is None or c < best[0]:
            best = (c, (float(t0), float(t1)))
    return best


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--tables", type=Path, default=TABLES, help="the paper's tables as TOML (%(default)s)")
    table3 = tomllib.loads(ap.parse_args().tables.read_text())["table3"]
    targets = {k: table3["hysteresis"][k] for k in METRICS}
    sc = load(builtin("paper"))
    cost, window = best_window(sc, table3, step=0.25)
    print(f"RMS window (best for linear/piecewise/polynomial vs Table 3): {window} s, rms rel. error {cost:.4f}")
    sim = {"t_end": sc.t_end, "dt_out": sc.dt_out, "initial": sc.initial}
    poly = dampers.Polynomial.paper()
    m_poly = sc.run("polynomial").metrics(window=window)
    print("polynomial (Eq. 5) vs Table 3 hysteresis:", {k: round(m_poly[k] / targets[k] - 1, 4) for k in METRICS})

    mx = calibrate(lambda log10_k_h: (sc.car, dampers.Maxwell(poly, 10.0 ** log10_k_h), sc.road),
                   {"log10_k_h": (4.5, 3.0, 7.0)}, targets, window=window, simulate_kwargs=sim, starts=4)
    print(f"Maxwell: k_h = {10 ** mx.parameters['log10_k_h']:.6g} N/m, rms residual {mx.rms_residual:.4f}, "
          f"nfev {mx.nfev}")
    print(mx.to_frame().to_string(index=False))
    print("k_h profile (identifiability): k_h N/m -> rms residual")
    for k_h in (3e4, 1e5, 2e5, 4e5, 8e5, 1.5e6, 5e6):
        m = qc.simulate(sc.car, dampers.Maxwell(poly, k_h), sc.road, **sim).metrics(window=window)
        r = np.array([m[k] / targets[k] - 1 for k in METRICS])
        print(f"  {k_h:10.4g}  {np.sqrt(np.mean(r ** 2)):.4f}")

    bw = calibrate(lambda log10_alpha, log10_zmax, ratio: (
        sc.car, dampers.BoucWen(poly, 10.0 ** log10_alpha, (1 - ratio) / 2 / 10.0 ** log10_zmax,
                                (1 + ratio) / 2 / 10.0 ** log10_zmax), sc.road),
        {"log10_alpha": (4.0, 2.0, 6.0), "log10_zmax": (-2.5, -4.0, -1.0), "ratio": (0.0, -0.9, 0.9)},
        targets, window=window, simulate_kwargs=sim, starts=4)
    p = bw.parameters
    print(f"Bouc-Wen: alpha = {10 ** p['log10_alpha']:.6g} N/m, z_max = {10 ** p['log10_zmax']:.6g} m, "
          f"gamma/beta ratio param {p['ratio']:.4f}, rms residual {bw.rms_residual:.4f}, nfev {bw.nfev}")
    print(bw.to_frame().to_string(index=False))


if __name__ == "__main__":
    main()
