"""Calibrate the paper scenario's hysteresis damper from Table 3 (its hysteresis column).

The paper fed measured hysteresis loops (its ref. [6]) to Adams; the loops are
not published, so the hysteresis law cannot be identified from them. Instead
its parameters are *calibrated* so that the simulated response matches the
published hysteresis response (Table 3), keeping the paper's polynomial law
(Eq. 5) as the backbone:

* Maxwell: Eq. 5 dashpot in series with a stiffness ``k_h`` (one unknown);
* Bouc-Wen: Eq. 5 plus ``alpha z`` (unknowns ``alpha``, ``beta``, ``gamma``; n = 1).

Table 3 does not say over which window its RMS values were taken. The window
used here is the one ``quartercar paper`` uses (``studies.paper.scan_rms_windows``:
the window on a 10 ms grid that best reproduces the published RMS values of the
linear, piecewise and polynomial models); the peaks do not depend on it.
Run from the repository root:
``PYTHONPATH=src python examples/calibrate_paper_hysteresis.py``.
"""

from __future__ import annotations

import numpy as np

import quartercar as qc
from quartercar import dampers
from quartercar.calibrate import calibrate
from quartercar.scenario import builtin, load
from quartercar.studies.paper import published_tables, scan_rms_windows

METRICS = ("peak_body_acc", "rms_body_acc", "peak_body_disp", "rms_body_disp", "peak_susp_defl", "rms_susp_defl")


def study_window(sc, table3):
    """The RMS window of ``quartercar paper`` (same scan, same models)."""
    runs = {m: sc.run(m) for m in ("linear", "piecewise", "polynomial")}
    w = scan_rms_windows(runs, table3)
    return w.rms_rel_error, (w.t0, w.t1)


def main() -> None:
    table3 = published_tables()["table3"]
    targets = {k: table3["hysteresis"][k] for k in METRICS}
    sc = load(builtin("paper"))
    cost, window = study_window(sc, table3)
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
