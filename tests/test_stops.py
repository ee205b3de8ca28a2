"""Tyre lift-off and travel stops against an independent solve_ivp reference with its own
event location; energy balance; metrics in single runs and batches; bad input refused."""

from __future__ import annotations

import dataclasses

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp, trapezoid

import quartercar as qc
from quartercar import metrics as M
from quartercar.batch import metrics_frame, run_packed

G = qc.vehicle.STANDARD_GRAVITY
TIGHT = qc.SolverOptions(rtol=1e-10, atol=1e-12)
BUMP = (0.2, 0.3, 0.08)  # a cosine bump 8 cm high over 0.1 s (1.5 m at 54 km/h)


def road_xr(t, bump=BUMP):
    """The cosine bump written out here (not the library's road)."""
    t0, t1, a = bump
    if a == 0.0:
        return 0.0, 0.0
    w = 2 * math.pi / (t1 - t0)
    if t0 <= t <= t1:
        return 0.5 * a * (1 - math.cos(w * (t - t0))), 0.5 * a * w * math.sin(w * (t - t0))
    return 0.0, 0.0


def stop_mag(spec, p):
    """Force magnitude of a stop spec ('power', k, e) or ('table', x, f) at penetration p."""
    if p <= 0:
        return 0.0
    if spec[0] == "power":
        return spec[1] * p ** spec[2]
    x, f = spec[1], spec[2]
    if p >= x[-1]:
        return f[-1] + (f[-1] - f[-2]) / (x[-1] - x[-2]) * (p - x[-1])
    return float(np.interp(p, x, f))


def reference(par, c, t_end, y0, grav, bump=BUMP, t_eval=None):
    """Eq. 6-7 with max(0, tyre) and the stops, by solve_ivp (DOP853) restarted at every kink.

    ``par``: dict m_s, m_u, k_s, k_t, c_t, lift (bool), bump/rebound: (clearance, spec) or None.
    Returns (solution on t_eval as (4, n), list of (time, name) events).
    """
    ms, mu, ks, kt, ct = (par[k] for k in ("m_s", "m_u", "k_s", "k_t", "c_t"))
    dref = -ms * grav / ks

    def tyre_raw(t, y):
        xr, xrd = road_xr(t, bump)
        return kt * (xr - y[2]) + ct * (xrd - y[3])

    def pen(y, which):
        travel = (y[0] - y[2]) - dref
        cl = par[which][0]
        return (-travel if which == "bump" else travel) - cl

    def f(t, y):
        tyre = tyre_raw(t, y)
        if par["lift"]:
            tyre = max(tyre, 0.0)
        fs = 0.0
        if par["bump"]:
            fs -= stop_mag(par["bump"][1], pen(y, "bump"))
        if par["rebound"]:
            fs += stop_mag(par["rebound"][1], pen(y, "rebound"))
        fd = c * (y[1] - y[3]) + fs
        d = y[0] - y[2]
        return [y[1], (-ks * d - fd) / ms - grav, y[3], (ks * d + tyre + fd) / mu - grav]

    surfaces = []
    if par["lift"]:
        surfaces.append(("contact", lambda t, y: tyre_raw(t, y)))
    for which in ("bump", "rebound"):
        if par[which]:
            spec = par[which][1]
            knots = [0.0] if spec[0] == "power" else list(spec[1][:-1])
            for x in knots:
                surfaces.append((which, lambda t, y, w=which, x=x: pen(y, w) - x))
    direction = [0.0] * len(surfaces)
    t, y = 0.0, np.array(y0, float)
    breaks = [b for b in (bump[0], bump[1]) if b > 0] + [t_end]
    events, ts, ys = [], [], []
    while t < t_end:
        tb = next(b for b in breaks if b > t + 1e-15)
        evs = []
        for (name, g), dr in zip(surfaces, direction):
            e = (lambda t, y, g=g: g(t, y))
            e.terminal, e.direction = True, dr
            evs.append(e)
        sol = solve_ivp(f, (t, tb), y, method="DOP853", rtol=1e-12, atol=1e-14, events=evs, dense_output=True)
        t_stop = sol.t[-1]
        ts.append((t, t_stop))
        ys.append(sol.sol)
        hit = [i for i, te in enumerate(sol.t_events) if te.size]
        if hit:
            i = min(hit, key=lambda i: sol.t_events[i][0])
            t_stop = sol.t_events[i][0]
            ts[-1] = (t, t_stop)
            y = sol.y_events[i][0]
            tb4 = t_stop - min(1e-9, 0.5 * (t_stop - t))
            up = surfaces[i][1](tb4, sol.sol(tb4)) < 0.0
            direction[i] = -1.0 if up else 1.0  # the next crossing of this surface goes back
            events.append((t_stop, surfaces[i][0], up))
        else:
            y = sol.y[:, -1]
        t = t_stop
    if t_eval is None:
        return None, events
    out = np.empty((4, t_eval.size))
    for k, tq in enumerate(t_eval):
        for (a, b), s in zip(ts, ys):
            if a <= tq <= b:
                out[:, k] = s(tq)
                break
    return out, events


def car_of(par):
    def stop(v):
        if v is None:
            return None
        cl, spec = v
        return qc.Stop(cl, spec[1], spec[2]) if spec[0] == "power" else qc.Stop.table(spec[1], spec[2], clearance=cl)
    return qc.QuarterCar(par["m_s"], par["m_u"], par["k_s"], par["k_t"], par["c_t"], lift_off=par["lift"],
                         bump_stop=stop(par["bump"]), rebound_stop=stop(par["rebound"]))


PAPER = dict(m_s=476.0, m_u=50.0, k_s=26400.0, k_t=220000.0, c_t=0.0)
ALL = dict(PAPER, c_t=80.0, lift=True, bump=(0.03, ("power", 3e5, 1.5)), rebound=(0.04, ("power", 8e4, 1.0)))
C = 1500.0


def equilibrium(par, grav):
    d = -(par["m_s"] * grav) / par["k_s"]
    xu = -(par["m_s"] + par["m_u"]) * grav / par["k_t"]
    return [xu + d, 0.0, xu, 0.0]


@pytest.fixture(scope="module")
def all_run():
    road = qc.roads.cosine_bumps([BUMP])
    res = qc.simulate(car_of(ALL), qc.dampers.Linear(C), road, 1.5, dt_out=1e-3, initial="equilibrium",
                      gravity=True, solver=TIGHT)
    return res


@pytest.fixture(scope="module")
def all_ref(all_run):
    return reference(ALL, C, 1.5, equilibrium(ALL, G), G, t_eval=all_run.t)


def test_lift_off_and_stops_against_solve_ivp(all_run, all_ref):
    ref, events = all_ref
    names = [e[1] for e in events]
    assert names.count("contact") >= 2 and "bump" in names and "rebound" in names  # the case exercises all
    err = np.abs(all_run.data[[2, 3, 5, 6]] - ref).max(axis=1)
    scale = np.abs(ref).max(axis=1)
    assert np.all(err / scale < 5e-9), err / scale  # 8.5e-10 reached
    # the wheel is off the ground where the reference's tyre force would pull
    xr = np.array([road_xr(t)[0] for t in all_run.t])
    raw = ALL["k_t"] * (xr - ref[2])
    assert not np.any(all_run.contact & (raw < -1.0)) and not np.any(~all_run.contact & (raw > 1.0))
    assert np.all(all_run.tyre_force >= 0.0) and np.all(all_run.tyre_force[~all_run.contact] == 0.0)
    assert all_run.stats["mode_switches"] == len(events)


def _final(par, t_end):
    res = qc.simulate(car_of(par), qc.dampers.Linear(C), qc.roads.cosine_bumps([BUMP]), t_end,
                      initial="equilibrium", gravity=True, solver=TIGHT, output="final")
    return bool(res.contact[-1]), float(res.stop_force[-1])


def test_switch_instants_equal_the_reference_events(all_ref):
    _, events = all_ref
    delta = 3e-9  # s: the kernel's switch lies within +-delta of solve_ivp's event (1e-9 reached)
    for te, name, up in events:
        before, after = _final(ALL, te - delta), _final(ALL, te + delta)
        if name == "contact":  # tyre force rising through 0: contact again
            assert (before[0], after[0]) == ((False, True) if up else (True, False)), (te, name)
        else:  # penetration rising through 0: the stop engages
            assert (before[1] == 0.0, after[1] == 0.0) == ((True, False) if up else (False, True)), (te, name)


def test_energy_balance_with_stops_and_lift_off():
    """Tyre work = change of kinetic, spring, stop and gravity energy + damper dissipation;
    while airborne the tyre does no work."""
    car = car_of(ALL)
    res = qc.simulate(car, qc.dampers.Linear(C), qc.roads.cosine_bumps([BUMP]), 1.5, dt_out=2e-5,
                      initial="equilibrium", gravity=True, solver=TIGHT)
    assert (~res.contact).sum() > 100 and (res.stop_force != 0).sum() > 100
    dref = -car.m_s * G / car.k_s
    travel = res.susp_defl - dref
    e_stop = car.bump_stop.energy(-travel - car.bump_stop.clearance) + \
        car.rebound_stop.energy(travel - car.rebound_stop.clearance)
    energy = (0.5 * car.m_s * res.body_vel**2 + 0.5 * car.m_u * res.wheel_vel**2 + 0.5 * car.k_s * res.susp_defl**2
              + e_stop + G * (car.m_s * res.body_disp + car.m_u * res.wheel_disp))
    work_tyre = trapezoid(res.tyre_force * res.wheel_vel, res.t)
    dissipated = trapezoid(res.damper_force * res.damper_vel, res.t)
    balance = work_tyre - dissipated - (energy[-1] - energy[0])
    assert abs(balance) / dissipated < 5e-8, abs(balance) / dissipated  # 1.4e-8 reached (trapezoid rule on the 20 us grid)


def test_tabulated_stop_equals_a_finely_sampled_power_law():
    x = np.linspace(0.0, 0.1, 501)  # beyond the largest penetration (7.3 cm)
    power = dict(PAPER, lift=False, bump=(0.02, ("power", 3e5, 1.5)), rebound=None)
    table = dict(power, bump=(0.02, ("table", x, 3e5 * x**1.5)))
    road = qc.roads.cosine_bumps([(0.2, 0.3, 0.1)])
    a, b = (qc.simulate(car_of(p), qc.dampers.Linear(C), road, 1.0, solver=TIGHT) for p in (power, table))
    assert (a.stop_force != 0).sum() > 20
    # linear interpolation of p^1.5 on a 0.2 mm grid: force error below k h^2 / (8 sqrt(p)), 0.11 N at p = h
    assert np.abs(a.stop_force - b.stop_force).max() < 0.2
    assert np.abs(a.body_acc - b.body_acc).max() < 3e-5 * np.abs(a.body_acc).max()  # 1.1e-5 reached
    st = qc.Stop.table(x, 3e5 * x**1.5, clearance=0.02)
    p = np.linspace(-0.01, 0.1, 777)
    np.testing.assert_allclose(st.force_at(p), qc.Stop(0.02, 3e5, 1.5).force_at(p), rtol=0, atol=3e5 * 2e-4**1.5 * 3)


def test_tabulated_stop_against_solve_ivp():
    par = dict(PAPER, lift=False, bump=(0.02, ("table", [0.0, 0.005, 0.015, 0.03], [0.0, 400.0, 3000.0, 12000.0])),
               rebound=None)
    res = qc.simulate(car_of(par), qc.dampers.Linear(C), qc.roads.cosine_bumps([(0.2, 0.3, 0.1)]), 1.0, solver=TIGHT)
    ref, events = reference(par, C, 1.0, [0, 0, 0, 0], 0.0, bump=(0.2, 0.3, 0.1), t_eval=res.t)
    assert len(events) >= 4  # several table knots crossed
    err = np.abs(res.data[[2, 3, 5, 6]] - ref).max(axis=1) / np.abs(ref).max(axis=1)
    assert np.all(err < 5e-10), err  # 8e-11 reached


def test_exact_linear_path_does_not_cross_a_stop():
    """A flat road and a linear damper (the exact path's case) with the rebound stop hit
    after a push: the exact path must step it, not jump it."""
    par = dict(PAPER, lift=False, bump=None, rebound=(0.01, ("power", 1e5, 1.0)))
    y0 = [0.0, 0.6, 0.0, 0.0]
    runs = [qc.simulate(car_of(par), qc.dampers.Linear(C), qc.roads.flat(50.0).at_speed(10.0), 3.0, y0=y0,
                        solver=qc.SolverOptions(rtol=1e-10, atol=1e-12, exact_linear=e)) for e in (True, False)]
    ref, events = reference(par, C, 3.0, y0, 0.0, bump=(0.0, 0.0, 0.0), t_eval=runs[0].t)
    assert events
    for r in runs:
        assert (r.stop_force > 0).any()
        assert np.abs(r.body_disp - ref[0]).max() < 1e-7 * np.abs(ref[0]).max()


def test_batch_metrics_agree_with_single_runs(all_run):
    road = qc.roads.cosine_bumps([BUMP])
    cars = [car_of(ALL), car_of(dict(ALL, lift=False)), qc.QuarterCar.paper()]
    b = qc.simulate_batch(cars, qc.dampers.Linear(C), road, 1.5, initial="equilibrium", gravity=True, solver=TIGHT)
    m = all_run.metrics()
    assert m["liftoff_count"] >= 1 and m["stop_contacts"] >= 2 and m["airborne_time"] > 0.01
    for col in ("airborne_time", "liftoff_count", "stop_contacts", "peak_body_acc", "rms_tyre_force"):
        assert b.metrics.loc[0, col] == pytest.approx(m[col], rel=1e-9, abs=1e-12), col
    assert b.metrics.loc[1, "airborne_time"] == 0.0 and b.metrics.loc[1, "stop_contacts"] >= 2
    assert b.metrics.loc[2, ["airborne_time", "liftoff_count", "stop_contacts"]].sum() == 0.0
    _, events = reference(ALL, C, 1.5, equilibrium(ALL, G), G)
    lifts = [e[0] for e in events if e[1] == "contact"]
    air = sum(b - a for a, b in zip(lifts[::2], lifts[1::2]))
    assert m["airborne_time"] == pytest.approx(air, abs=len(lifts) * 1e-3)  # grid points of 1 ms
    assert m["liftoff_count"] == len(lifts) // 2


def test_airborne_time_on_given_output_times(all_run):
    """t_eval with 1 ms spacing up to the bump and 5 ms after it: each point counts the time around it,
    so the airborne time is the located one to a few spacings (the first spacing for all was a fifth of it)."""
    times = np.concatenate([np.arange(0.0, 0.25, 1e-3), np.linspace(0.25, 1.5, 251)])
    r = qc.simulate(car_of(ALL), qc.dampers.Linear(C), qc.roads.cosine_bumps([BUMP]), 1.5, t_eval=times,
                    initial="equilibrium", gravity=True, solver=TIGHT)
    _, events = reference(ALL, C, 1.5, equilibrium(ALL, G), G)
    lifts = [e[0] for e in events if e[1] == "contact"]
    air = sum(b - a for a, b in zip(lifts[::2], lifts[1::2]))
    assert min(lifts) > 0.25  # the wheel leaves the ground where the spacing is 5 ms
    m = r.metrics()
    assert m["airborne_time"] == pytest.approx(air, abs=len(lifts) * 5e-3)
    assert m["liftoff_count"] == len(lifts) // 2
    w = M.point_durations(times)
    assert w.sum() == pytest.approx(times[-1] - times[0] + 0.5 * (1e-3 + 5e-3), rel=1e-12)
    assert M.point_durations(all_run.t) == pytest.approx(np.full(all_run.t.size, 1e-3), rel=1e-9)


def test_lift_off_needs_gravity():
    car = qc.QuarterCar.paper().__class__(476.0, 50.0, 26400.0, 220000.0, lift_off=True)
    with pytest.raises(qc.InputError, match="'lift_off' needs gravity"):
        qc.simulate(car, qc.dampers.Linear(C), qc.roads.paper_bump(), 1.0)
    with pytest.raises(qc.InputError, match="'lift_off' needs gravity"):
        qc.simulate_batch([car], qc.dampers.Linear(C), qc.roads.paper_bump(), 1.0)


@pytest.mark.parametrize("make, match", [
    (lambda: qc.Stop(-0.01, 1e5), "'clearance' cannot be negative"),
    (lambda: qc.Stop(0.01, 0.0), "'stiffness' must be positive"),
    (lambda: qc.Stop(0.01, 1e5, 0.5), "'exponent' must be at least 1"),
    (lambda: qc.Stop(0.01, math.inf), "'stiffness' must be finite"),
    (lambda: qc.Stop.table([0, 0.01, 0.005], [0, 1, 2], clearance=0.01), "'deflection' must be strictly increasing"),
    (lambda: qc.Stop.table([0, 0.01, 0.02], [0, 2, 1], clearance=0.01), "'force' must be strictly increasing"),
    (lambda: qc.Stop.table([0.001, 0.01], [0, 1], clearance=0.01), "must start at deflection 0 with force 0"),
    (lambda: qc.Stop.table([0, 0.01], [5, 10], clearance=0.01), "must start at deflection 0 with force 0"),
    (lambda: qc.Stop.table([0, 0.01, 0.02], [0, 1], clearance=0.01), "same length"),
    (lambda: qc.Stop.table([0], [0], clearance=0.01), "at least 2"),
    (lambda: qc.Stop.table([0, 0.01], [0, 1.0], clearance=None), "'clearance' must be a number"),
    (lambda: qc.QuarterCar(476.0, 50.0, 26400.0, 220000.0, lift_off="yes"), "'lift_off' must be True or False"),
    (lambda: qc.QuarterCar(476.0, 50.0, 26400.0, 220000.0, bump_stop=(0.01, 1e5)), "'bump_stop' must be"),
])
def test_bad_stop_input_refused(make, match):
    with pytest.raises(qc.InputError, match=match):
        make()


def test_car_row_columns_and_zero_travel_without_gravity():
    car = qc.QuarterCar(476.0, 50.0, 26400.0, 220000.0, bump_stop=qc.Stop.table([0, 0.01], [0, 100.0],
                                                                                clearance=0.02),
                        rebound_stop=qc.Stop(0.03, 5e4, 2.0))
    row = car.as_array()
    assert row[car.kernel_column("rebound_clearance")] == 0.03 and row[car.kernel_column("rebound_stiffness")] == 5e4
    with pytest.raises(qc.InputError, match="power-law bump stop"):
        car.kernel_column("bump_stiffness")
    assert qc.QuarterCar.paper().as_array().size == 5
    # at rest without gravity nothing moves: zero travel, no stop force
    res = qc.simulate(car, qc.dampers.Linear(C), qc.roads.step(5.0, 0.0), 1.0)
    assert np.all(res.stop_force == 0.0) and np.all(res.contact) and np.all(res.body_disp == 0.0)


# --------------------------------------------------------------- CLI and scenario files
def test_cli_lift_off_and_stops(cli, tmp_path):
    out = tmp_path / "run.csv"
    r = cli("simulate", "--gravity", "--lift-off", "--bump-stop", "0.03,2e5,1.5", "--rebound-stop", "0.04,8e4",
            "--initial", "equilibrium", "--road", "hump", "--hump-height", "0.1", "--hump-ramp", "0.3",
            "--hump-plateau", "1", "--speed-kmh", "40", "--t-end", "2", "--out", out)
    assert r.returncode == 0, r.stderr
    import pandas as pd

    df = pd.read_csv(out)
    assert {"contact", "stop_force"} <= set(df.columns) and (df.contact == 0).any() and (df.stop_force != 0).any()
    assert "liftoff_count 1" in r.stdout


@pytest.mark.parametrize("args, match", [
    (["--lift-off"], "'--lift-off' needs --gravity"),
    (["--bump-stop", "0.03"], "'--bump-stop' must be CLEARANCE,STIFFNESS"),
    (["--rebound-stop", "0.03,1e5,0.5"], "'--rebound-stop': The parameter 'exponent' must be at least 1"),
    (["--scenario", "SCEN", "--bump-stop", "0.03,1e5"], "'--bump-stop' does not apply with --scenario"),
])
def test_cli_refuses_bad_stop_options(cli, tmp_path, args, match):
    from quartercar import scenario

    out = tmp_path / "run.csv"
    args = [str(scenario.builtin()) if a == "SCEN" else a for a in args]
    r = cli("simulate", *args, "--out", out)
    assert r.returncode == 2 and match in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_scenario_car_with_stops(tmp_path):
    from quartercar import scenario

    doc = {"car": {"lift_off": True, "bump_stop": {"clearance": 0.03, "stiffness": 3e5, "exponent": 1.5},
                   "rebound_stop": {"clearance": 0.04, "deflection": [0.0, 0.01, 0.02], "force": [0.0, 500.0, 2000.0]}},
           "road": {"type": "paper-bump"}, "damper": {"type": "linear", "c": 1500.0},
           "simulation": {"gravity": True, "initial": "equilibrium"}}
    sc = scenario.from_dict(doc)
    assert sc.car.lift_off and sc.car.bump_stop == qc.Stop(0.03, 3e5, 1.5)
    assert sc.car.rebound_stop == qc.Stop.table([0.0, 0.01, 0.02], [0.0, 500.0, 2000.0], clearance=0.04)
    bad = [({"simulation": {}}, "'lift_off' needs gravity"),
           ({"car": {"bump_stop": {"stiffness": 1e5}}}, "car.bump_stop.clearance: is missing"),
           ({"car": {"bump_stop": {"clearance": 0.1, "stiffness": 1e5, "force": [0, 1]}}}, "not both"),
           ({"car": {"lift_off": 1}}, "car.lift_off: must be true or false")]
    for change, match in bad:
        d = {**doc, **change}
        with pytest.raises(qc.InputError, match=match):
            scenario.from_dict(d)


# --------------------------------------------------------------- sweep parameters
def test_sweep_stop_parameters_pack_as_objects_and_run_as_single_runs():
    import dataclasses

    from quartercar.batch import pack, run_packed, metrics_frame
    from quartercar.studies import sweep as sw

    base = sw.Base.paper("linear")
    base.car = dataclasses.replace(base.car, bump_stop=qc.Stop(0.03, 2e5, 1.5), rebound_stop=qc.Stop(0.04, 8e4))
    design = {"bump_clearance": np.array([0.01, 0.03, 0.05]), "rebound_stiffness": np.array([2e4, 8e4, 3e5])}
    fast = sw.pack_design(base, design)
    objs = [sw.design_objects(base, design, i) for i in range(3)]
    ref = pack([c for c, _ in objs], [d for _, d in objs], base.road, initial=base.initial, gravity=base.gravity)
    np.testing.assert_array_equal(fast.car, ref.car)
    assert objs[0][0].bump_stop.clearance == 0.01 and objs[2][0].rebound_stop.stiffness == 3e5
    acc, info, *_ = run_packed(fast, base.t_end, dt_out=base.dt_out, solver=base.solver)
    frame = metrics_frame(acc)
    for i, (car, law) in enumerate(objs):
        m = qc.simulate(car, law, base.road, base.t_end, dt_out=base.dt_out, solver=base.solver).metrics()
        assert frame.loc[i, "stop_contacts"] == m["stop_contacts"]
        assert frame.loc[i, "peak_abs_body_acc"] == pytest.approx(m["peak_abs_body_acc"], rel=1e-12)
    assert frame["stop_contacts"].iloc[0] > frame["stop_contacts"].iloc[2]  # a smaller clearance: more contacts
    with pytest.raises(qc.InputError, match="needs a car with a power-law bump stop"):
        sw.pack_design(sw.Base.paper("linear"), {"bump_clearance": np.array([0.01])})


def test_sweep_spec_file_sets_the_stops_of_its_base_car_and_sweeps_their_clearance():
    from quartercar.studies import sweep as sw

    car = {"bump_stop": {"clearance": 0.03, "stiffness": 2e5, "exponent": 1.5}, "lift_off": True}
    data = {"base": {"scenario": "paper", "damper": "linear", "car": car,
                     "simulation": {"t_end": 3.0, "gravity": True, "initial": "equilibrium"}},
            "parameters": {"bump_clearance": {"values": [0.005, 0.2]}}}
    s = sw.spec_from_dict(data)
    assert s.base.car.lift_off and s.base.car.bump_stop == qc.Stop(0.03, 2e5, 1.5)
    acc, info, *_ = run_packed(sw.pack_design(s.base, s.design()), s.base.t_end, solver=s.base.solver)
    frame = metrics_frame(acc)
    for i, clearance in enumerate((0.005, 0.2)):
        c = dataclasses.replace(s.base.car, bump_stop=qc.Stop(clearance, 2e5, 1.5))
        m = qc.simulate(c, s.base.damper, s.base.road, 3.0, gravity=True, initial="equilibrium",
                        solver=s.base.solver).metrics()
        assert frame.loc[i, "stop_contacts"] == m["stop_contacts"]
        assert frame.loc[i, "peak_abs_body_acc"] == pytest.approx(m["peak_abs_body_acc"], rel=1e-12)
    assert frame.loc[0, "stop_contacts"] > 0 == frame.loc[1, "stop_contacts"]
    data["base"]["car"] = {"bump_stop": {"clearance": 0.03, "stiffnes": 2e5}}
    with pytest.raises(qc.InputError, match="base.car.bump_stop"):
        sw.spec_from_dict(data)
