"""Cross-check against an independent multibody engine (Exudyn), as the paper
checked its Simulink model against Adams (Table 2, Fig. 7).

The quarter car is rebuilt in Exudyn as a multibody model in the way the paper
built it in Adams (its Fig. 6):

* three point masses (``NodePoint`` + ``ObjectMassPoint``) stacked on a
  vertical line: the road base, the unsprung mass ``m_u`` and the sprung mass
  ``m_s``;
* each mass is restricted to vertical motion by two coordinate constraints
  (``CoordinateConstraint`` fixing its x and y to the ground), the counterpart
  of Adams' translational joints;
* the base's vertical coordinate is prescribed by the road: a coordinate
  constraint to the ground whose offset is a Python user function returning
  ``road.displacement(t)`` (and ``road.velocity(t)`` for its time
  derivative), like Adams' motion on the base joint;
* the tyre is a linear ``ObjectConnectorSpringDamper`` (``k_t``, ``c_t``)
  between base and unsprung mass, the suspension spring another one
  (``k_s``) between unsprung and sprung mass, and the shock absorber a third
  one in parallel whose force is a Python user function calling the law's
  ``force(v)`` with the connector's elongation rate ``v = x_s' - x_u'``
  (the hysteresis table ``force(x, v)`` also with its elongation
  ``x = x_s - x_u``);
* a law with an internal state (Maxwell, Bouc-Wen) adds that state as an
  ODE1 coordinate (``NodeGenericODE1`` + ``ObjectGenericODE1``) whose
  right-hand side is a Python user function of the state and of the damper
  velocity read from the nodes at the solver's current iterate; the damper
  connector reads the state the same way. Their equations are written again
  here from the laws' parameters (:func:`exudyn_law`), not taken from the
  kernel. Exudyn's implicit solver integrates the ODE1 coordinate in the same
  Newton iteration as the mechanical ones (with a system-wide numerical
  Jacobian, since the coupling is hidden in user functions); the tests check
  that the model stays second order in the step with these laws too.

Exudyn integrates this index-3 DAE with its implicit generalized-alpha solver
(here with spectral radius 1, the trapezoidal/Newmark limit: second order,
no numerical damping) at a fixed step that divides the output spacing, so
that its sensors sample exactly the grid of :func:`quartercar.simulate`.
The default step, 0.25 ms, puts Exudyn's own discretisation error on the
paper case well inside the 0.5 % the cross-check asks for (the disagreement
falls about fourfold per halving of the step; the command prints what is
reached per law and the tests hold each law to a small multiple of it). The
piecewise law's force jumps at +-0.2 m/s (Eq. 1-2) are not located by
Exudyn; they cost it one order of accuracy locally, which this step absorbs.
Accelerations are Exudyn's own node accelerations, which satisfy the equations
of motion at the sampled state (the tests check them against the connector
forces, Newton's second law), so peaks of the acceleration are compared at
consistent states even across the force jumps of the piecewise law.

Exudyn is optional (``pip install quartercar[validate]``); it is imported only
inside the functions that need it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..dampers.base import Damper
from ..errors import InputError, SimulationError, positive
from ..roads import Road
from ..scenario import Scenario
from ..simulate import RESULT_NAMES, SimulationResult, check_model, initial_state, run_result, simulate
from ..vehicle import QuarterCar, gravity_value

#: the four time histories of the paper's Fig. 7, in its order (i)-(iv)
QUANTITIES = ("body_acc", "body_disp", "susp_defl", "wheel_acc")
#: compared metrics: peak and RMS of each quantity (names as in SimulationResult.metrics())
METRICS = tuple(f"{kind}_{q}" for q in QUANTITIES for kind in ("peak", "rms"))
#: default largest Exudyn step, s (refined so that it divides dt_out)
DEFAULT_STEP = 2.5e-4
#: agreement the cross-check must reach on every metric (relative)
TOLERANCE = 5e-3
#: largest Exudyn run allowed, steps (a few minutes of Exudyn for the quarter car)
MAX_EXUDYN_STEPS = 1_000_000
#: largest output grid allowed (samples; the sensors of both engines hold every sample)
MAX_SAMPLES = 250_000
# bytes per output sample: 13 Exudyn sensors of 4 columns and both engines' results of 12 rows
_BYTES_PER_SAMPLE = 8 * (13 * 4 + 2 * 12)

INSTALL_HINT = "install the extra with: pip install 'quartercar[validate]'"

# vertical reference positions of base, unsprung and sprung mass, m: they only
# give the springs a length (their reference length), forces depend on changes
_Z_BASE, _Z_WHEEL, _Z_BODY = 0.0, 0.3, 0.8


def require_exudyn():
    """Import and return the ``exudyn`` module.

    Raises
    ------
    ModuleNotFoundError
        With a one-line message on how to install the optional extra.
    """
    try:
        import exudyn
    except ImportError as e:
        raise ModuleNotFoundError(f"Exudyn is not available ({e}); {INSTALL_HINT}") from None
    return exudyn


def exudyn_step(dt_out: float, max_step: float = DEFAULT_STEP) -> float:
    """Largest step <= ``max_step`` (s) that divides ``dt_out`` (s) a whole number of times."""
    dt_out = positive("dt_out", dt_out)
    max_step = positive("step", max_step)
    return dt_out / math.ceil(dt_out / max_step - 1e-9)


def run_size(t_end: float, dt_out: float, step: float = DEFAULT_STEP, *,
             names: tuple[str, str] = ("t_end", "step")) -> tuple[float, int, int]:
    """Exudyn step (s), output samples and Exudyn steps of a run, checked against the limits.

    Raises
    ------
    InputError
        Naming ``names`` (end time, largest step) if the run needs more than
        :data:`MAX_EXUDYN_STEPS` steps or :data:`MAX_SAMPLES` output samples,
        with the size and memory it would need.
    """
    t_end = positive(names[0], t_end)
    h = exudyn_step(dt_out, positive(names[1], step))
    n_out = math.floor(t_end / dt_out + 1e-9) + 1
    n_steps = round((n_out - 1) * dt_out / h)
    if n_steps > MAX_EXUDYN_STEPS or n_out > MAX_SAMPLES:
        raise InputError(
            f"The parameters '{names[0]}' = {t_end:g} s and '{names[1]}' = {step:g} s ask for {n_steps:.3g} Exudyn "
            f"steps and {n_out:.3g} output samples (about {n_out * _BYTES_PER_SAMPLE / 1e6:.3g} MB); the cross-check "
            f"allows at most {MAX_EXUDYN_STEPS:,} steps and {MAX_SAMPLES:,} samples "
            f"(here '{names[0]}' up to {min(MAX_EXUDYN_STEPS * h, (MAX_SAMPLES - 1) * dt_out):.6g} s).")
    return h, n_out, n_steps


@dataclass(frozen=True)
class ExudynLaw:
    """A damper law as the Exudyn model evaluates it.

    ``force(x, v, z)``: force, N, of the damper displacement ``x = x_s - x_u``
    (m), velocity ``v`` (m/s) and internal state ``z``; ``rate(v, z)``: the
    state's derivative, or None for a memoryless law. The hysteresis laws'
    equations are written here again from their parameters (Notes of
    :class:`~quartercar.dampers.Maxwell` and :class:`~quartercar.dampers.BoucWen`),
    not taken from the kernel's code.
    """

    force: object
    rate: object = None
    #: how the law is built in the Exudyn model (one line, for tables)
    form: str = ""


def exudyn_law(damper: Damper) -> ExudynLaw:
    """The Exudyn model's form of ``damper`` (see :class:`ExudynLaw`).

    Raises
    ------
    InputError
        For a law with internal states that has no Exudyn form here.
    """
    from numpy.polynomial import polynomial as P

    from ..dampers import BoucWen, HysteresisTable, Maxwell, MemorylessDamper

    if isinstance(damper, MemorylessDamper) and not damper.n_states:
        return ExudynLaw(lambda x, v, z: float(damper.force(v)), form="connector force f(v)")
    if isinstance(damper, HysteresisTable) and not damper.n_states:
        return ExudynLaw(lambda x, v, z: float(damper.force(x, v)), form="connector force F(x, v)")
    if isinstance(damper, Maxwell):
        g, k_h = damper.backbone.copy(), damper.k_h
        dg = P.polyder(g)
        # dashpot velocity z: f = g(z) = k_h * spring stretch, so f' = k_h (v - z) = g'(z) z'
        return ExudynLaw(lambda x, v, z: float(P.polyval(z, g)),
                         lambda v, z: k_h * (v - z) / P.polyval(z, dg),
                         form="connector force g(z) + ODE1 state z (dashpot velocity)")
    if isinstance(damper, BoucWen):
        g, alpha, A, beta, gamma, n = (damper.backbone.copy(), damper.alpha, damper.A, damper.beta, damper.gamma,
                                       damper.n)
        return ExudynLaw(lambda x, v, z: float(P.polyval(v, g) + alpha * z),
                         lambda v, z: A * v - beta * abs(v) * abs(z) ** (n - 1.0) * z - gamma * v * abs(z) ** n,
                         form="connector force g(v) + alpha z + ODE1 state z (Bouc-Wen)")
    raise InputError(f"The parameter 'damper' has no Exudyn model here (got {type(damper).__name__} with "
                     f"{damper.n_states} internal state(s)); Exudyn runs the memoryless laws, the hysteresis table, "
                     "Maxwell and Bouc-Wen.")


def simulate_exudyn(
    car: QuarterCar,
    damper: Damper,
    road: Road,
    t_end: float = 10.0,
    *,
    dt_out: float = 1e-3,
    initial: str = "rest",
    gravity: bool | float = False,
    step: float = DEFAULT_STEP,
    label: str = "",
) -> SimulationResult:
    """Simulate the quarter car (Eq. 6-7) as an Exudyn multibody model.

    Parameters
    ----------
    car : QuarterCar
    damper : Damper
        A law :func:`exudyn_law` has a form for: memoryless, hysteresis
        table, Maxwell or Bouc-Wen.
    road : Road
        Prescribed vertical motion of the tyre base, m.
    t_end : float
        End time, s; the run ends on the last output sample ``<= t_end``.
    dt_out : float
        Output (sensor) spacing, s.
    initial : {"rest", "equilibrium"}
        Initial state, as in :func:`quartercar.simulate`.
    gravity : bool or float
        As in :func:`quartercar.simulate`: True = 9.80665 m/s^2, or a value
        (off: coordinates from static equilibrium, the paper's setting).
    step : float
        Largest time step of the generalized-alpha solver, s; refined to
        divide ``dt_out`` (see :func:`exudyn_step`).
    label : str

    Returns
    -------
    SimulationResult
        Same arrays and units as :func:`quartercar.simulate`, every one taken
        from Exudyn's sensors (node displacements, velocities, accelerations
        and connector forces). ``stats`` holds ``step`` (s), ``steps``,
        ``wall_time`` (s, model build and solve), ``spring_force`` (N,
        tension of the suspension spring connector on the output grid) and
        ``state`` (the law's internal state on the grid, its unit as the
        law's ``z``; None for a memoryless law).

    Raises
    ------
    ModuleNotFoundError
        If Exudyn is not installed.
    InputError
        If the law has no Exudyn form (:func:`exudyn_law`).
    SimulationError
        If Exudyn's solver fails or its sensors miss the output grid.
    """
    exu = require_exudyn()
    from exudyn.itemInterface import (
        CoordinateConstraint,
        LoadMassProportional,
        MarkerBodyMass,
        MarkerBodyPosition,
        MarkerNodeCoordinate,
        NodeGenericODE1,
        NodePoint,
        NodePointGround,
        ObjectConnectorSpringDamper,
        ObjectGenericODE1,
        ObjectMassPoint,
        SensorNode,
        SensorObject,
    )

    check_model(car, damper, road)
    law = exudyn_law(damper)
    t_end = positive("t_end", t_end)
    dt_out = positive("dt_out", dt_out)
    if dt_out > t_end:
        raise InputError(f"The parameter 'dt_out' must not exceed 't_end' ({dt_out:g} > {t_end:g}).")
    gravity = gravity_value(gravity)
    h, n_out, n_steps = run_size(t_end, dt_out, step)
    t_last = (n_out - 1) * dt_out
    y0 = initial_state(car, damper, road, initial, gravity)

    wall0 = time.perf_counter()
    ov = exu.OutputVariableType
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))

    def mass_point(z_ref: float, mass: float, x0: float, v0: float):
        node = mbs.AddNode(NodePoint(referenceCoordinates=[0.0, 0.0, z_ref], initialCoordinates=[0.0, 0.0, x0],
                                     initialVelocities=[0.0, 0.0, v0]))
        body = mbs.AddObject(ObjectMassPoint(mass=mass, nodeNumber=node))
        for axis in (0, 1):  # x and y fixed: vertical motion only (Adams' translational joint)
            m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=axis))
            mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, m]))
        return node, body

    xr0 = float(road.displacement(0.0)[0])
    vr0 = float(road.velocity(0.0)[0])
    # the base's mass is irrelevant: its motion is prescribed by the constraint below
    n_base, b_base = mass_point(_Z_BASE, 1.0, xr0, vr0)
    n_wheel, b_wheel = mass_point(_Z_WHEEL, car.m_u, y0[2], y0[3])
    n_body, b_body = mass_point(_Z_BODY, car.m_s, y0[0], y0[1])

    road_x = _RoadTable(road, h, n_steps)
    road_v = road_x.velocity

    def road_offset(mbs, t, item, l_off):
        return road_x.displacement(t)

    def road_offset_t(mbs, t, item, l_off):
        return road_v(t)

    m_base_z = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_base, coordinate=2))
    mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, m_base_z], offsetUserFunction=road_offset,
                                       offsetUserFunction_t=road_offset_t))

    mk_base, mk_wheel, mk_body = (mbs.AddMarker(MarkerBodyPosition(bodyNumber=b)) for b in (b_base, b_wheel, b_body))
    tyre = mbs.AddObject(ObjectConnectorSpringDamper(markerNumbers=[mk_base, mk_wheel],
                                                     referenceLength=_Z_WHEEL - _Z_BASE,
                                                     stiffness=car.k_t, damping=car.c_t))
    spring = mbs.AddObject(ObjectConnectorSpringDamper(markerNumbers=[mk_wheel, mk_body],
                                                       referenceLength=_Z_BODY - _Z_WHEEL, stiffness=car.k_s))

    current = exu.ConfigurationType.Current
    n_state = None
    if law.rate is not None:
        # the law's internal state z as an ODE1 coordinate, z' = rate(v, z) at the solver's current iterate
        n_state = mbs.AddNode(NodeGenericODE1(referenceCoordinates=[0.0], initialCoordinates=[float(y0[4])],
                                              numberOfODE1Coordinates=1))

        def damper_velocity() -> float:
            return (mbs.GetNodeOutput(n_body, ov.Velocity, configuration=current)[2]
                    - mbs.GetNodeOutput(n_wheel, ov.Velocity, configuration=current)[2])

        def state_rate(mbs, t, item, q):
            return [law.rate(damper_velocity(), float(q[0]))]

        mbs.AddObject(ObjectGenericODE1(nodeNumbers=[n_state], rhsUserFunction=state_rate))

    def internal_state() -> float:
        if n_state is None:
            return 0.0
        return float(np.ravel(mbs.GetNodeOutput(n_state, ov.Coordinates, configuration=current))[0])

    def shock_absorber(mbs, t, item, delta_l, delta_l_t, stiffness, damping, force):
        # elongation = x_s - x_u, its rate = v; tension > 0 in rebound (extension), the laws' convention (Eq. 1-2)
        return law.force(delta_l, delta_l_t, internal_state())

    shock = mbs.AddObject(ObjectConnectorSpringDamper(markerNumbers=[mk_wheel, mk_body],
                                                      referenceLength=_Z_BODY - _Z_WHEEL,
                                                      springForceUserFunction=shock_absorber))
    if gravity:
        for b in (b_wheel, b_body):
            mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=b)),
                                             loadVector=[0.0, 0.0, -gravity]))

    sensors = {}
    for key, node in (("base", n_base), ("wheel", n_wheel), ("body", n_body)):
        for var in ("Displacement", "Velocity", "Acceleration"):
            sensors[key, var] = mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=getattr(ov, var),
                                                         storeInternal=True, writeToFile=False))
    for key, obj in (("tyre", tyre), ("spring", spring), ("shock", shock)):
        sensors[key, "Force"] = mbs.AddSensor(SensorObject(objectNumber=obj, outputVariableType=ov.Force,
                                                           storeInternal=True, writeToFile=False))
    if n_state is not None:
        sensors["state"] = mbs.AddSensor(SensorNode(nodeNumber=n_state, outputVariableType=ov.Coordinates,
                                                    storeInternal=True, writeToFile=False))
    mbs.Assemble()

    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime = t_last
    ti.numberOfSteps = n_steps
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = 1.0  # no numerical damping (trapezoidal limit)
    ti.newton.relativeTolerance = 1e-10
    ti.newton.absoluteTolerance = 1e-12
    # the state couples to the car only through user functions: let Newton's Jacobian see that coupling
    ti.newton.numericalDifferentiation.doSystemWideDifferentiation = n_state is not None
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = dt_out
    ss.show.statistics = False
    ss.show.computationTime = False
    printing = exu.config.printToConsole
    # the state's user functions allocate the node outputs they read in every step, by design; Exudyn's
    # console warning about it would read as a fault (a failure still raises below)
    exu.config.printToConsole = printing and n_state is None
    try:
        solved = mbs.SolveDynamic(ss)
    finally:
        exu.config.printToConsole = printing
    if not solved:
        raise SimulationError("Exudyn's generalized-alpha solver did not converge; try a smaller --exudyn-step.")
    wall = time.perf_counter() - wall0

    def z(key, var):  # vertical component of a stored sensor: columns t, x, y, z
        return mbs.GetSensorStoredData(sensors[key, var])[:, 3]

    t = mbs.GetSensorStoredData(sensors["body", "Displacement"])[:, 0]
    grid = np.arange(n_out) * dt_out
    if t.shape != grid.shape or np.max(np.abs(t - grid)) > 1e-9:
        raise SimulationError(f"Exudyn's sensors did not sample the output grid ({t.size} samples, {n_out} expected).")
    x_s, x_u = z("body", "Displacement"), z("wheel", "Displacement")
    v_s, v_u = z("body", "Velocity"), z("wheel", "Velocity")
    # connector force vectors point from marker 0 to marker 1 (+z): z component = tension
    rows = {
        "t": grid,
        "road": z("base", "Displacement"),
        "body_disp": x_s,
        "body_vel": v_s,
        "body_acc": z("body", "Acceleration"),
        "wheel_disp": x_u,
        "wheel_vel": v_u,
        "wheel_acc": z("wheel", "Acceleration"),
        "susp_defl": x_s - x_u,
        "damper_vel": v_s - v_u,
        "damper_force": z("shock", "Force"),
        "tyre_force": -z("tyre", "Force"),  # tyre force is positive in compression
        "contact": np.ones_like(grid),  # the Exudyn model has a linear tyre and no stops
        "stop_force": np.zeros_like(grid),
    }
    data = np.vstack([rows[n] for n in RESULT_NAMES])
    stats = {"step": h, "steps": n_steps, "wall_time": wall, "spring_force": z("spring", "Force"),
             "road_off_grid_calls": road_x.misses,
             "state": mbs.GetSensorStoredData(sensors["state"])[:, 1] if n_state is not None else None}
    return run_result(data, stats, label, car, damper, gravity)


class _RoadTable:
    """``road.displacement`` / ``road.velocity`` at scalar times, tabulated on
    the solver's step times.

    Exudyn evaluates the prescribed offset several times per step, always at
    step times; one vectorised call of the road up front replaces tens of
    thousands of scalar calls. A time within 1e-9 s of a step time (Exudyn's
    accumulated round-off is ~1e-11 s) takes the tabulated value, any other
    time (a few calls per run) a direct call.
    """

    def __init__(self, road: Road, h: float, n_steps: int) -> None:
        self.road, self.h = road, h
        grid = np.arange(n_steps + 1) * h
        self.grid = grid
        self.x = road.displacement(grid)
        self.v = road.velocity(grid)
        self.misses = 0

    def _index(self, t: float) -> int:
        k = int(round(t / self.h))
        if 0 <= k < self.grid.size and abs(t - self.grid[k]) <= 1e-9:
            return k
        self.misses += 1
        return -1

    def displacement(self, t: float) -> float:
        k = self._index(t)
        return float(self.x[k]) if k >= 0 else float(self.road.displacement(t)[0])

    def velocity(self, t: float) -> float:
        k = self._index(t)
        return float(self.v[k]) if k >= 0 else float(self.road.velocity(t)[0])


@dataclass
class Comparison:
    """Both engines' runs of one damper law and their metrics."""

    name: str
    quartercar: SimulationResult
    exudyn: SimulationResult
    wall_quartercar: float
    wall_exudyn: float
    table: list = field(default_factory=list)  # rows (metric, model, quartercar, exudyn, rel_diff)
    #: how the law is built in Exudyn (:attr:`ExudynLaw.form`)
    form: str = ""

    @property
    def max_rel_diff(self) -> float:
        return max(abs(r[4]) for r in self.table)

    @property
    def worst_metric(self) -> str:
        """The metric with the largest ``|rel_diff|``."""
        return max(self.table, key=lambda r: abs(r[4]))[0]


def compare_metrics(name: str, ours: SimulationResult, theirs: SimulationResult) -> list:
    """Rows ``(metric, model, quartercar, exudyn, rel_diff)`` for :data:`METRICS`.

    ``rel_diff = (exudyn - quartercar) / |quartercar|``.
    """
    a, b = ours.metrics(), theirs.metrics()
    return [(m, name, a[m], b[m], (b[m] - a[m]) / abs(a[m]) if a[m] else math.inf * (b[m] != 0)) for m in METRICS]


def timed_simulate(car, damper, road, t_end, *, repeat: int = 3, **kwargs) -> tuple[SimulationResult, float]:
    """:func:`quartercar.simulate` and its best wall time (s) over ``repeat`` runs.

    Call once beforehand to warm up: the first call compiles the kernel.
    """
    best, res = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = simulate(car, damper, road, t_end, **kwargs)
        best = min(best, time.perf_counter() - t0)
    return res, best


def split_laws(dampers: dict) -> tuple[dict, dict]:
    """(laws Exudyn can run, laws skipped with the reason) from named damper laws."""
    run, skipped = {}, {}
    for name, law in dampers.items():
        try:
            exudyn_law(law)
        except InputError as e:
            skipped[name] = str(e)
        else:
            run[name] = law
    return run, skipped


def cross_check(sc: Scenario, *, step: float = DEFAULT_STEP, progress=None) -> list[Comparison]:
    """Run quartercar and Exudyn on each damper law of a scenario and compare the metrics.

    Parameters
    ----------
    sc : quartercar.scenario.Scenario
        The car, the named laws (use :func:`split_laws` and :func:`dataclasses.replace`
        to drop laws without an Exudyn form), the road and the run settings ``t_end``,
        ``dt_out``, ``initial``, ``gravity`` (both engines) and ``solver`` (quartercar).
    step : float
        Largest Exudyn step, s.
    progress : callable, optional
        ``progress(text, done)``: called before each engine run with what
        starts (``text``) and whether a run has just finished (``done``), and
        once more (``"", True``) at the end; e.g. to drive a tqdm bar.

    Returns
    -------
    list of Comparison
    """
    car, road, t_end, dt_out, solver = sc.car, sc.road, sc.t_end, sc.dt_out, sc.solver
    require_exudyn()
    if car.has_stops_or_lift_off:
        raise InputError("The cross-check with Exudyn does not apply to a car with lift-off or travel stops "
                         "(its model has a linear tyre and no stops).")
    kw = dict(dt_out=dt_out, initial=sc.initial, gravity=sc.gravity)
    # warm-up: the first call compiles the kernel (laws of one kind share it)
    for law in sc.dampers.values():
        simulate(car, law, road, min(t_end, 10 * dt_out), dt_out=dt_out, solver=solver)
    out = []
    for name, law in sc.dampers.items():
        if progress:
            progress(f"{name}: quartercar", False)
        ours, wall_q = timed_simulate(car, law, road, t_end, solver=solver, label=name, **kw)
        if progress:
            progress(f"{name}: Exudyn", True)
        theirs = simulate_exudyn(car, law, road, t_end, step=step, label=name, **kw)
        if progress:
            progress("", True)
        out.append(Comparison(name, ours, theirs, wall_q, theirs.stats["wall_time"],
                              compare_metrics(name, ours, theirs), exudyn_law(law).form))
    return out


#: columns of :func:`validation_frame`
VALIDATION_COLUMNS = ("metric", "model", "exudyn_form", "quartercar", "exudyn", "rel_diff")


def validation_frame(comparisons: list[Comparison]):
    """The validation table as a DataFrame with :data:`VALIDATION_COLUMNS`.

    One row per law and metric: the metric from quartercar's kernel and from
    the Exudyn model (built as ``exudyn_form`` says), ``rel_diff = (exudyn -
    quartercar) / |quartercar|``.
    """
    import pandas as pd

    rows = [(m, name, c.form, a, b, rel) for c in comparisons for (m, name, a, b, rel) in c.table]
    return pd.DataFrame(rows, columns=list(VALIDATION_COLUMNS))


def timing_frame(comparisons: list[Comparison]):
    """Wall times (s) per law and engine and their ratio Exudyn / quartercar."""
    import pandas as pd

    rows = [(c.name, c.wall_quartercar, c.wall_exudyn, c.wall_exudyn / c.wall_quartercar,
             c.exudyn.stats["step"], c.exudyn.stats["steps"]) for c in comparisons]
    q = sum(c.wall_quartercar for c in comparisons)
    e = sum(c.wall_exudyn for c in comparisons)
    rows.append(("total", q, e, e / q, math.nan, sum(c.exudyn.stats["steps"] for c in comparisons)))
    return pd.DataFrame(rows, columns=["model", "quartercar_s", "exudyn_s", "ratio", "exudyn_step_s", "exudyn_steps"])


def overlay_figure(c: Comparison):
    """The paper's Fig. 7 for one law with Exudyn in Adams' place.

    Left column: the four time histories (i) body acceleration, (ii) body
    displacement, (iii) suspension deflection, (iv) unsprung mass
    acceleration from both engines; right column: their difference
    (Exudyn - quartercar), in the same units.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from ..simulate import LABELS, UNITS

    from matplotlib.ticker import MaxNLocator

    short = {"body_acc": "Body acc.", "body_disp": "Body disp.", "susp_defl": "Susp. defl.", "wheel_acc": "Wheel acc."}
    fig, axes = plt.subplots(len(QUANTITIES), 2, sharex=True, figsize=(11, 9),
                             gridspec_kw={"width_ratios": (2.2, 1)})
    t = c.quartercar.t
    for i, q in enumerate(QUANTITIES):
        a, b = getattr(c.quartercar, q), getattr(c.exudyn, q)
        ax, ad = axes[i]
        ax.plot(t, a, color="C0", lw=1.4, label="quartercar (DOPRI5, event location)")
        ax.plot(t, b, color="C3", lw=1.0, ls="--",
                label=f"Exudyn (multibody, generalized-alpha; {c.form})" if c.form else "Exudyn (multibody)")
        ax.set_ylabel(f"{short[q]} [{UNITS[q]}]")
        ax.set_title(f"({('i', 'ii', 'iii', 'iv')[i]}) {LABELS[q]}", fontsize=9, loc="left")
        ax.grid(True, alpha=0.3)
        ad.plot(t, b - a, color="k", lw=0.8)
        ad.set_ylabel(f"Difference [{UNITS[q]}]")
        if i == 0:
            ad.set_title("Exudyn - quartercar", fontsize=9, loc="left", pad=14)
        ad.grid(True, alpha=0.3)
        ad.xaxis.set_major_locator(MaxNLocator(5))
    for ax in axes[-1]:
        ax.set_xlabel("Time [s]")
    fig.suptitle(f"{c.name} damper: quartercar vs Exudyn on the paper bump (Fig. 7 with Exudyn in place of Adams); "
                 f"max |rel. diff| of peak/RMS = {100 * c.max_rel_diff:.3f} %", fontsize=10)
    # under the title, so that no curve is hidden behind it
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="upper center", bbox_to_anchor=(0.5, 0.965), ncol=2,
               fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig
