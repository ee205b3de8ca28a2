"""The paper study's figures (Fig. 1, 3, 7, 8, 9 and 10) and the hooks that write them."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from ... import dampers as _dampers
from ... import roads as _roads
from ...io import save_figure
from ...simulate import LABELS, UNITS
from .compute import TABLE2_MODELS, PaperStudy, piecewise_template, with_c_c2


def _colors(names):
    import matplotlib.pyplot as plt

    cyc = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {n: cyc[i % len(cyc)] for i, n in enumerate(names)}


def figure1(study: PaperStudy):
    """Fig. 1: force-velocity laws of every scenario damper.

    (a) around the 0.2 m/s breakpoints; (b) each law over the velocity range
    its run reached on the road. Hysteretic laws show their simulated loop.
    """
    import matplotlib.pyplot as plt

    res = study.results
    col = _colors(res)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    alt = None
    if study.identification is not None and "piecewise" in study.scenario.dampers:
        c = study.identification.results["continuous"].parameters["c_c2"]
        alt = (c, with_c_c2(piecewise_template(study.scenario), c, "continuous"))
    for ax, full in zip(axes, (False, True)):
        for name, d in study.scenario.dampers.items():
            r = res[name]
            lo, hi = float(r.damper_vel.min()), float(r.damper_vel.max())
            v = np.linspace(lo, hi, 801) if full else np.linspace(-0.6, 0.6, 801)
            if isinstance(d, _dampers.MemorylessDamper):
                lab = name
                if isinstance(d, _dampers.Piecewise) and d.compression.size == 2:
                    lab = f"{name} ({d.form}, c_c2 = {d.compression[1]:.0f} N s/m)"
                ax.plot(v, d.force(v), color=col[name], label=lab)
            else:
                ax.plot(r.damper_vel, r.damper_force, color=col[name], lw=0.8, label=f"{name} (simulated loop)")
        if alt is not None:
            r = res["piecewise"]
            v = np.linspace(float(r.damper_vel.min()), float(r.damper_vel.max()), 801) if full else \
                np.linspace(-0.6, 0.6, 801)
            ax.plot(v, alt[1].force(v), ":", color=col["piecewise"],
                    label=f"piecewise, continuous form (c_c2 = {alt[0]:.0f} N s/m)")
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)
        ax.set_xlabel("Damper velocity v = x_s' - x_u' [m/s] (positive = rebound)")
        ax.set_ylabel("Damper force [N]")
        ax.grid(True, alpha=0.3)
    axes[0].set_xlim(-0.6, 0.6)
    axes[0].set_ylim(-1500, 2000)
    axes[0].set_title("(a) around the 0.2 m/s breakpoints")
    axes[1].set_title("(b) over the velocity range reached on the road")
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 1: damper force-velocity laws")
    fig.subplots_adjust(left=0.075, right=0.985, bottom=0.12, top=0.86, wspace=0.2)  # fixed: no tight_layout draw
    return fig



def figure3(study: PaperStudy):
    """Fig. 3: the road profile of Eq. 11 (scenario road), the Adams STEP road, and their difference."""
    import matplotlib.pyplot as plt

    t = np.linspace(0.0, min(study.scenario.t_end, 4.0), 4001)
    xr, xa = study.scenario.road.displacement(t), _roads.adams_step_bump().displacement(t)
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    ax.plot(t, xr, label=f"scenario road ({study.scenario.road.name}; Eq. 11)")
    ax.plot(t, xa, "--", label="Adams STEP road (paper's Adams model)")
    ax.set_ylabel("Road displacement x_r [m]")
    ax.set_title("Fig. 3: road profile")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax2.plot(t, 1000 * (xa - xr), color="k", lw=1)
    ax2.set_ylabel("STEP - Eq. 11 [mm]")
    ax2.set_xlabel("Time [s]")
    ax2.grid(True, alpha=0.3)
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.1, top=0.93, hspace=0.1)
    return fig


def figure7(study: PaperStudy):
    """Fig. 7: four responses, (a) linear and (b) piecewise; Eq. 11 road vs Adams STEP road."""
    import matplotlib.pyplot as plt

    qs = ("body_acc", "body_disp", "susp_defl", "wheel_acc")
    models = [m for m in TABLE2_MODELS if m in study.results]
    if not models:
        return None
    fig, axes = plt.subplots(4, len(models), figsize=(6 * len(models), 9), sharex=True, squeeze=False)
    t_max = min(study.scenario.t_end, 6.0)
    for j, m in enumerate(models):
        for i, q in enumerate(qs):
            ax = axes[i, j]
            r = study.results[m]
            ax.plot(r.t, getattr(r, q), lw=1, label="Eq. 11 road (as Simulink)")
            if m in study.adams_results:
                a = study.adams_results[m]
                ax.plot(a.t, getattr(a, q), "--", lw=1, label="Adams STEP road")
            ax.set_ylabel(f"{LABELS[q]}\n[{UNITS[q]}]", fontsize=8)
            ax.grid(True, alpha=0.3)
            ax.set_xlim(0, t_max)
            ax.text(0.99, 0.95, f"({'i' * (i + 1) if i < 3 else 'iv'})", transform=ax.transAxes, ha="right",
                    va="top", fontsize=8)
        axes[0, j].set_title(f"({'ab'[j]}) {m}")
        axes[-1, j].set_xlabel("Time [s]")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Fig. 7: responses of the linear and piecewise dampers")
    fig.subplots_adjust(left=0.08, right=0.985, bottom=0.06, top=0.93, hspace=0.12, wspace=0.22)
    return fig


def figure9(study: PaperStudy):
    """Fig. 9: body acceleration, body displacement, suspension deflection of all scenario dampers."""
    fig, axes = _stacked_histories(study.results, ("body_acc", "body_disp", "susp_defl"), (8, 8),
                                   "Fig. 9: all damper models, scenario road", study.scenario.t_end)
    for ax, letter in zip(axes, "abc"):
        ax.text(0.5, 0.95, f"({letter})", transform=ax.transAxes, ha="center", va="top", fontsize=9)
    return fig


#: line style per overlaid history, in drawing order: a curve drawn on top of a nearly equal one (the
#: Maxwell law over Eq. 5, its backbone) is thin, dark and dotted over a wide pale band
_HISTORY_STYLES = (dict(ls="-", lw=2.0, alpha=0.8), dict(ls="--", lw=1.6), dict(ls="-", lw=4.0, alpha=0.45),
                   dict(ls=(0, (1.5, 1.5)), lw=1.1, color="k"), dict(ls="-.", lw=0.8))


def _stacked_histories(results: dict, quantities, size, title: str, t_max: float):
    """One panel per quantity, every named result overlaid (labelled axes with units)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(quantities), 1, figsize=size, sharex=True)
    for i, (name, r) in enumerate(results.items()):
        # laws that nearly coincide (Eq. 5 and the Maxwell law built on it) stay visible: each later
        # curve is drawn thinner and with another dash pattern on top of the earlier ones
        r.plot(quantities, axes=axes, label=name, **_HISTORY_STYLES[i % len(_HISTORY_STYLES)])
    for ax in axes:
        ax.yaxis.label.set_fontsize(8)
    axes[0].legend(fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlim(0, t_max)
    # left margin for the three-line labels ("Unsprung mass / acceleration / [m/s^2]") at 8 pt
    fig.subplots_adjust(left=0.14, right=0.97, bottom=0.07, top=0.95, hspace=0.12)
    return fig, axes


def figure8(study: PaperStudy):
    """Fig. 8: linear, piecewise and hysteresis on the Adams STEP road; None until a hysteresis law exists."""
    if "hysteresis" not in study.adams_results:
        return None
    fig, _ = _stacked_histories(study.adams_results, ("body_acc", "body_disp", "susp_defl", "wheel_acc"), (8, 9),
                                "Fig. 8: linear, piecewise and hysteresis dampers, Adams STEP road",
                                min(study.scenario.t_end, 6.0))
    return fig


def figure10(study: PaperStudy, path: Path) -> Path:
    """Fig. 10: body acceleration and suspension deflection in the frequency domain (:func:`.fig10.paper_fig10`)."""
    from .fig10 import paper_fig10

    paper_fig10(study.scenario, path)
    return Path(path)


def missing_figure_reason(name: str) -> str:
    """Why figure ``name`` of :data:`FIGURE_HOOKS` was not drawn (one sentence)."""
    if name in SLOW_FIGURES:
        return (f"{name}: not drawn by default (its stepped-sine runs of every law take a few minutes); run "
                "`quartercar paper --fig10`.")
    return MISSING_FIGURE_REASONS.get(name, f"{name}: not drawn.")


def _saved(builder: Callable) -> Callable:
    """Turn a builder ``study -> Figure | None`` into a hook ``(study, path) -> path | None``."""

    def hook(study: PaperStudy, path: Path) -> Path | None:
        fig = builder(study)
        if fig is None:
            return None
        save_figure(fig, path, tight=False)  # the builders set their own margins
        return Path(path)

    hook.__name__ = hook.__qualname__ = builder.__name__
    hook.__doc__ = builder.__doc__
    return hook


#: figure file name -> hook ``(study, path) -> path written, or None when its prerequisites are missing``
FIGURE_HOOKS: dict[str, Callable] = {
    "fig1_damper_laws.png": _saved(figure1),
    "fig3_road_profile.png": _saved(figure3),
    "fig7_linear_vs_piecewise.png": _saved(figure7),
    "fig8_adams_with_hysteresis.png": _saved(figure8),
    "fig9_all_models.png": _saved(figure9),
    "fig10_frequency_response.png": figure10,
}
#: hooks that cost more than the command's time budget (stepped-sine runs): drawn only when asked
SLOW_FIGURES = ("fig10_frequency_response.png",)
MISSING_FIGURE_REASONS = {
    "fig8_adams_with_hysteresis.png": "Fig. 8 needs a hysteresis damper in the scenario ([dampers.hysteresis]).",
}
