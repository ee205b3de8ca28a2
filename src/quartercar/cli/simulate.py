"""``quartercar simulate``: one run, time histories to CSV."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import scenario as _scenario
from ..errors import InputError
from ..io import check_outputs, is_stdout, write_frame
from ..simulate import SolverOptions, simulate
from . import common


def register(sub) -> None:
    p = sub.add_parser("simulate", help="simulate one damper law over a road, write the time histories (CSV)",
                       description="Simulate the quarter car (Eq. 6-7) and write t, road, body_disp, ... "
                                   "(SI units) to a CSV file.")
    p.add_argument("--scenario", type=Path,
                   help="TOML scenario file: it sets the car, damper, road and run settings (the options below "
                        "are refused beside it)")
    p.add_argument("--model", help="which [dampers.<name>] of the scenario to run (default: the first)")
    common.add_car_options(p)
    common.add_stop_options(p)
    common.add_damper_options(p)
    common.add_road_option(p)
    p.add_argument("--t-end", type=float, help="end time, s (10; for a road in space: its driving time + 3 s)")
    p.add_argument("--dt-out", type=float, help="output spacing, s (0.001)")
    p.add_argument("--initial", help="rest | equilibrium (rest)")
    p.add_argument("--rtol", type=float, help=f"relative tolerance ({SolverOptions.rtol:g})")
    p.add_argument("--out", default="run.csv",
                   help="output CSV; '-' writes it to standard output and the summary to stderr (%(default)s)")
    p.add_argument("--no-progress", action="store_true",
                   help="no report of the simulated time on stderr (shown for runs longer than 2 s)")
    p.set_defaults(func=run)


#: options that --scenario sets from its file
_RUN_DESTS = ("t_end", "dt_out", "initial", "rtol")


def run(a: argparse.Namespace) -> int:
    check_outputs(files={"--out": a.out}, inputs=[a.scenario, a.damper_file, a.road_file], stdout_ok=["--out"])
    if a.scenario is not None:
        common.refuse_given(a, ("damper", "damper_file", *common.ALL_LAW_DESTS, *common.CAR_DESTS,
                                *common.STOP_DESTS, *common.ROAD_DESTS, *_RUN_DESTS),
                            f"with --scenario (the scenario file '{a.scenario}' sets it; edit a copy of the file)")
        sc = _scenario.load(a.scenario)
        road = sc.raw.get("road") or {}
        if road.get("type") == "profile-file":  # the measured profile the scenario names is an input too
            check_outputs(files={"--out": a.out}, inputs=[road["path"]], stdout_ok=["--out"])
        if a.model is not None and a.model not in sc.dampers:
            raise InputError(f"The parameter '--model' must be one of {', '.join(sc.dampers)} (got {a.model!r}).")
        res = sc.run(a.model, progress=not a.no_progress)
    else:
        common.refuse_given(a, ("model",), "without --scenario (it picks one of the scenario's dampers)")
        common.fill_defaults(a, {"dt_out": 1e-3, "initial": "rest", "rtol": SolverOptions.rtol})
        car, damper = common.car_and_damper_from_args(a)
        car = common.with_stops_from_args(a, car)
        road = common.road_from_args(a)
        res = simulate(car, damper, road, common.road_t_end(road, a.t_end), dt_out=a.dt_out, initial=a.initial,
                       gravity=bool(a.gravity), solver=SolverOptions(rtol=a.rtol), progress=not a.no_progress)
    m = res.metrics()
    write_frame(a.out, res.to_frame())
    log = sys.stderr if is_stdout(a.out) else sys.stdout  # stdout carries only the CSV then
    print(f"wrote {'standard output' if is_stdout(a.out) else a.out} ({res.t.size} samples)", file=log)
    for q in ("body_acc", "body_disp", "susp_defl", "wheel_acc"):
        print(f"  peak_{q:<10s} {m['peak_' + q] + 0.0:>10.5g}   rms_{q:<10s} {m['rms_' + q] + 0.0:>10.5g}", file=log)
    if res.stats.get("mode_switches") or car_has_modes(res):
        print(f"  airborne_time {m['airborne_time']:.4g} s   liftoff_count {m['liftoff_count']}   "
              f"stop_contacts {m['stop_contacts']}", file=log)
    return 0


def car_has_modes(res) -> bool:
    """True if the run left the ground or touched a stop."""
    return bool((~res.contact).any() or (res.stop_force != 0.0).any())
