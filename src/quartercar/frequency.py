"""Frequency-domain analysis of the quarter car (paper Eq. 12-13, Fig. 10).

Modes of the linear model from its state space (Eq. 6-7 with ``f = c_s v``).
"""

from __future__ import annotations

import numpy as np

from .vehicle import QuarterCar


def linear_modes(car: QuarterCar, c_s: float):
    """Damped modes of the linear quarter car.

    Eigenvalues ``lambda = -zeta w_n +- i w_n sqrt(1 - zeta^2)`` of the state
    matrix ``A`` of :meth:`QuarterCar.state_matrices`.

    Parameters
    ----------
    car : QuarterCar
    c_s : float
        Linear damping coefficient, N s/m.

    Returns
    -------
    pandas.DataFrame
        One row per mode (body first, then wheel hop) with
        ``undamped_hz`` (``|lambda| / 2 pi``), ``damped_hz``
        (``Im(lambda) / 2 pi``), ``damping_ratio`` (``-Re(lambda)/|lambda|``)
        and the mode shape ratio ``wheel_over_body`` (``|x_u / x_s|``).
        Overdamped modes (real eigenvalues) have ``damped_hz = 0``.
    """
    import pandas as pd

    a, _ = car.state_matrices(c_s)
    lam, vec = np.linalg.eig(a)
    order = np.argsort(np.abs(lam))
    rows = []
    seen = set()
    for i in order:
        lm = lam[i]
        if lm.imag < 0 or any(np.isclose(lm, s) for s in seen):
            continue
        seen.add(lm)
        wn = abs(lm)
        v = vec[:, i]
        rows.append(
            {
                "undamped_hz": wn / (2 * np.pi),
                "damped_hz": abs(lm.imag) / (2 * np.pi),
                "damping_ratio": -lm.real / wn,
                "wheel_over_body": abs(v[2]) / abs(v[0]) if abs(v[0]) > 0 else np.inf,
            }
        )
    df = pd.DataFrame(rows)
    df.insert(0, "mode", ["body", "wheel hop"][: len(df)] + [f"mode {k}" for k in range(2, len(df))])
    return df
