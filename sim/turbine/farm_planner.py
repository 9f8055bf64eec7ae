"""Farm planner: turbines shared out over a fleet, sorties within the pack, transits
deconflicted and the separation proved on the plan (issue 22 item 4).

1. **Costs.** Each distinct turbine (geometry, yaw, rotor lock) is planned once alone
   (:func:`~sim.turbine.planner.plan_sortie`); the time and energy of each package (the
   tower, blade k) are read off its activities (:func:`package_costs`). Energy is
   ``sum P(|v_ref|) dt`` over the reference with the airframe's steady power curve
   (:class:`PowerCurve`, the trim of seed 000 §4 per speed).
2. **Allocation.** Whole turbines per vehicle (zones never overlap), every assignment tried
   when ``N^M <= 1e5``, else longest-processing-time first. It minimises the estimated
   makespan (:func:`allocate`); ties go to the lower largest sortie energy.
3. **Sorties.** A vehicle's packages in farm order are packed greedily while the estimated
   sortie energy stays within ``pack_Wh (1 - reserve)``; each sortie is then planned for
   real and its reference energy re-checked; if over, its last package moves to the next
   sortie. Between sorties the vehicle stands on its pad for ``battery_swap_s``.
4. **Layers and time shifts.** Vehicle i transits at ``altitude_m + i * layer_step``. The
   timelines on the fleet clock (pads padded) are checked by
   :func:`~sim.turbine.separation.prove_separation`; below ``min + margin`` the later
   vehicle of the closest pair is delayed by ``delay_step_s`` and the proof repeated
   (:func:`deconflict`), up to ``max_delay_s``; else :class:`PlanError` names the pair,
   time and place.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from sim.airframe import FlightEnvelope
from sim.trajectory.reference import ReferenceTrajectory
from sim.turbine.geometry import Farm, FloatArray, PlacedTurbine
from sim.turbine.planner import (
    PACKAGE_TOWER,
    InspectionPlan,
    InspectionSettings,
    Package,
    PlanError,
    approach_station_W_m,
    plan_sortie,
    turbine_packages,
)
from sim.turbine.separation import SeparationProof, prove_separation

EXHAUSTIVE_LIMIT = 100_000
"""Largest number of assignments N^M tried one by one."""
TIMELINE_DT_S = 0.1
"""Sample interval of the fleet timelines the separation is proved on, s."""


@dataclass(frozen=True)
class PowerCurve:
    """Steady electrical power against speed (linear between the points).

    Attributes
    ----------
    speed_mps : tuple of float
        Increasing speeds, m/s (the first 0: hover).
    power_W : tuple of float
        Power at each speed, W.
    """

    speed_mps: tuple[float, ...]
    power_W: tuple[float, ...]

    def __call__(self, speed_mps: FloatArray) -> FloatArray:
        """Power at each speed, W (held constant beyond the last point)."""
        return np.interp(speed_mps, self.speed_mps, self.power_W)


def reference_energy_Wh(ref: ReferenceTrajectory, power: PowerCurve) -> float:
    """Estimated energy of a reference, ``sum P(|v_ref|) dt``, Wh."""
    speed = np.linalg.norm(np.asarray(ref.v_W_mps), axis=1)
    return float(np.sum(power(speed)) / ref.rate_hz / 3600.0)


@dataclass(frozen=True)
class FleetSettings:
    """Fleet inputs of the farm planner (SI units).

    Attributes mirror the ``farm_inspection`` mission fields.
    """

    n_vehicles: int = 3
    min_separation_m: float = 10.0
    separation_margin_m: float = 10.0
    transit_layer_step_m: float = 25.0
    pack_Wh: float = 27.75
    energy_reserve_fraction: float = 0.2
    battery_swap_s: float = 120.0
    pad_offset_m: float = 60.0
    delay_step_s: float = 10.0
    max_delay_s: float = 900.0

    @property
    def usable_Wh(self) -> float:
        """Energy a sortie may plan to use, ``pack_Wh (1 - reserve)``, Wh."""
        return self.pack_Wh * (1.0 - self.energy_reserve_fraction)

    @property
    def required_separation_m(self) -> float:
        """What the plan must prove, ``min_separation_m + separation_margin_m``, m."""
        return self.min_separation_m + self.separation_margin_m


@dataclass(frozen=True)
class PackageCost:
    """Estimated time (s) and energy (Wh) of one package, and of a turbine visit's overhead."""

    time_s: float
    energy_Wh: float


@dataclass(frozen=True, eq=False)
class SortiePlan:
    """One flight of one vehicle: planned, with its place on the fleet clock.

    Attributes
    ----------
    index : int
        Sortie number of the vehicle, from 0.
    start_s : float
        Fleet time of its ground idle, s.
    packages : tuple of (int, str)
        Work done.
    plan : InspectionPlan
        The reference on the sortie's own clock.
    energy_Wh : float
        Estimated energy of the reference, Wh.
    """

    index: int
    start_s: float
    packages: tuple[Package, ...]
    plan: InspectionPlan
    energy_Wh: float

    @property
    def duration_s(self) -> float:
        """Length of the reference, s."""
        return float(self.plan.reference.t_s[-1])

    @property
    def pad_W_m(self) -> tuple[float, float]:
        """Where it takes off and lands, [x, y] m."""
        return self.plan.settings.home_W_m

    @property
    def end_s(self) -> float:
        """Fleet time at which the sortie ends, s."""
        return self.start_s + self.duration_s


@dataclass(frozen=True, eq=False)
class VehiclePlan:
    """A vehicle's share: transit layer, turbines and sorties."""

    name: str
    layer_altitude_m: float
    turbines: tuple[int, ...]
    sorties: tuple[SortiePlan, ...]

    @property
    def end_s(self) -> float:
        """Fleet time of its last landing, s (0 with no sortie)."""
        return self.sorties[-1].end_s if self.sorties else 0.0


@dataclass(frozen=True, eq=False)
class FarmPlan:
    """The fleet's plan and its proofs.

    Attributes
    ----------
    vehicles : tuple of VehiclePlan
    separation : SeparationProof
        On the fleet clock, after the time shifts.
    delays_s : tuple of float
        Start delay of each vehicle, s.
    makespan_s : float
        Fleet time at which the last vehicle lands, s.
    estimated_makespan_s : float
        The allocation's estimate of it, s.
    single_vehicle_time_s : float
        The same estimate for one vehicle doing every package, s.
    fleet : FleetSettings
    farm : Farm
    """

    vehicles: tuple[VehiclePlan, ...]
    separation: SeparationProof
    delays_s: tuple[float, ...]
    makespan_s: float
    estimated_makespan_s: float
    single_vehicle_time_s: float
    fleet: FleetSettings
    farm: Farm


# ----------------------------------------------------------------------- costs


def package_of_label(label: str, turbine_name: str) -> str | None:
    """Package part an activity label belongs to (``tower``, ``bladeK``), None for the visit.

    The planner labels every block of a package with ``"<turbine> tower ..."`` or
    ``"<turbine> blade <k> ..."`` (k one digit: at most 10 blades)."""
    if f"{turbine_name} tower" in label:
        return PACKAGE_TOWER
    key = f"{turbine_name} blade "
    at = label.find(key)
    if at >= 0:
        return f"blade{label[at + len(key)]}"
    return None


def package_costs(plan: InspectionPlan, power: PowerCurve) -> dict[Package, PackageCost]:
    """Time and energy of every package of a plan, from its activities' labels.

    The visit's own blocks (hover at the station, leaving it) are under ``(ti, "visit")``;
    blocks of no turbine (take-off, transit, landing) under ``(-1, "flight")``.
    """
    ref = plan.reference
    speed = np.linalg.norm(np.asarray(ref.v_W_mps), axis=1)
    p_W = power(speed)
    dt = 1.0 / ref.rate_hz
    out: dict[Package, list[float]] = {}
    for a in plan.activities:
        if a.turbine < 0:
            key: Package = (-1, "flight")
        else:
            part = package_of_label(a.label, plan.farm.turbines[a.turbine].name)
            key = (a.turbine, part if part is not None else "visit")
        i0, i1 = round(a.t0_s * ref.rate_hz), round(a.t1_s * ref.rate_hz)
        e = float(np.sum(p_W[i0:i1]) * dt / 3600.0)
        acc = out.setdefault(key, [0.0, 0.0])
        acc[0] += a.t1_s - a.t0_s
        acc[1] += e
    return {k: PackageCost(v[0], v[1]) for k, v in out.items()}


# ----------------------------------------------------------------------- allocation


def allocate(
    n_turbines: int,
    n_vehicles: int,
    vehicle_cost: Callable[[tuple[int, ...]], tuple[float, float]],
) -> tuple[tuple[tuple[int, ...], ...], float]:
    """Share whole turbines out over vehicles, minimising the makespan.

    Parameters
    ----------
    n_turbines, n_vehicles : int
    vehicle_cost : callable
        ``turbines -> (time_s, largest sortie energy Wh)`` of one vehicle doing them.

    Returns
    -------
    shares : tuple of tuple of int
        Turbines of each vehicle (ascending).
    makespan_s : float
        The largest vehicle time.

    Every assignment is tried when ``n_vehicles ** n_turbines <= EXHAUSTIVE_LIMIT`` (ties:
    lower largest sortie energy, then the first found); else longest first onto the least
    loaded vehicle.
    """
    cache: dict[tuple[int, ...], tuple[float, float]] = {}

    def cost(ts: tuple[int, ...]) -> tuple[float, float]:
        if not ts:
            return (0.0, 0.0)
        if ts not in cache:
            cache[ts] = vehicle_cost(ts)
        return cache[ts]

    def shares_of(assign: Sequence[int]) -> tuple[tuple[int, ...], ...]:
        return tuple(
            tuple(t for t in range(n_turbines) if assign[t] == v) for v in range(n_vehicles)
        )

    if n_vehicles**n_turbines <= EXHAUSTIVE_LIMIT:
        best: tuple[float, float] | None = None
        best_shares: tuple[tuple[int, ...], ...] = ()
        for assign in itertools.product(range(n_vehicles), repeat=n_turbines):
            shares = shares_of(assign)
            costs = [cost(s) for s in shares]
            key = (max(c[0] for c in costs), max(c[1] for c in costs))
            if best is None or key < best:
                best, best_shares = key, shares
        assert best is not None
        return best_shares, best[0]
    alone = sorted(range(n_turbines), key=lambda t: -cost((t,))[0])
    buckets: list[list[int]] = [[] for _ in range(n_vehicles)]
    for t in alone:
        v = min(range(n_vehicles), key=lambda i: cost(tuple(sorted(buckets[i])))[0])
        buckets[v].append(t)
    shares = tuple(tuple(sorted(b)) for b in buckets)
    return shares, max(cost(s)[0] for s in shares)


# ----------------------------------------------------------------------- deconfliction


@dataclass(frozen=True, eq=False)
class VehicleSchedule:
    """What the deconfliction needs of one vehicle: its sorties' planned positions.

    Attributes
    ----------
    sorties : tuple of ndarray (T_k, 3)
        Planned positions of each sortie every :data:`TIMELINE_DT_S` from its ground idle to
        its landed rest, m (at least one sortie).
    v_max_mps : float
        Largest planned speed, m/s.
    """

    sorties: tuple[FloatArray, ...]
    v_max_mps: float


def sortie_starts_s(
    durations_s: Sequence[float], delay_s: float, swap_s: float, dt_s: float = TIMELINE_DT_S
) -> list[float]:
    """Fleet start time of each sortie: the delay, then one after another with a swap between
    (rounded to the timeline grid), s."""
    starts = []
    t = delay_s
    for d in durations_s:
        starts.append(round(t / dt_s) * dt_s)
        t = starts[-1] + d + swap_s
    return starts


def fleet_timelines(
    schedules: Sequence[VehicleSchedule],
    delays_s: Sequence[float],
    swap_s: float,
    dt_s: float = TIMELINE_DT_S,
) -> list[FloatArray]:
    """Every vehicle's position on the fleet clock every ``dt_s``: on the ground where its next
    sortie starts before the first, where the last one landed after it and between sorties
    (the pad moves during the swap, on the ground)."""
    starts_all = []
    ends = []
    for s, d in zip(schedules, delays_s, strict=True):
        durs = [(len(x) - 1) * dt_s for x in s.sorties]
        starts = sortie_starts_s(durs, d, swap_s, dt_s)
        starts_all.append(starts)
        ends.append(starts[-1] + durs[-1])
    n = round(max(ends, default=0.0) / dt_s) + 1
    out = []
    for s, starts in zip(schedules, starts_all, strict=True):
        tl = np.tile(np.asarray(s.sorties[0][0], dtype=float), (n, 1))
        for x, t0 in zip(s.sorties, starts, strict=True):
            k0 = round(t0 / dt_s)
            tl[k0 : k0 + len(x)] = x
            tl[k0 + len(x) :] = x[-1]
        out.append(tl)
    return out


def deconflict(
    schedules: Sequence[VehicleSchedule],
    required_m: float,
    swap_s: float,
    delay_step_s: float,
    max_delay_s: float,
    dt_s: float = TIMELINE_DT_S,
) -> tuple[tuple[float, ...], SeparationProof]:
    """Start delays that make the proved separation at least ``required_m``.

    While the proof is short, the vehicle of the closest pair that starts later (the
    higher index on a tie) is delayed by ``delay_step_s``.

    Returns
    -------
    delays_s : tuple of float
    proof : SeparationProof

    Raises
    ------
    PlanError
        ``field="vehicles"``: no delay up to ``max_delay_s`` separates them; the message
        names the pair, time and place of the last proof.
    """
    delays = [0.0] * len(schedules)
    v = [s.v_max_mps for s in schedules]
    while True:
        proof = prove_separation(fleet_timelines(schedules, delays, swap_s, dt_s), v, dt_s)
        if proof.min_m >= required_m:
            return tuple(delays), proof
        i, j = proof.pair
        later = j if delays[j] >= delays[i] else i
        if delays[later] + delay_step_s > max_delay_s:
            names = [f"V{k + 1}" for k in range(len(schedules))]
            raise PlanError(
                f"no start delay up to {max_delay_s:g} s keeps the fleet "
                f"{required_m:g} m apart (min_separation_m + separation_margin_m): "
                f"{proof.describe(names)}",
                field="vehicles",
            )
        delays[later] += delay_step_s


# ----------------------------------------------------------------------- the farm


def _visit_key(t: PlacedTurbine) -> tuple[object, ...]:
    return (t.params, round(t.yaw_rad, 9), round(t.rotor_azimuth_rad, 9))


def pad_W_m(t: PlacedTurbine, st: InspectionSettings, offset_m: float) -> FloatArray:
    """The pad a sortie to turbine ``t`` starts from: on the ground ``offset_m`` upwind of its
    approach station, [x, y] m. The crew moves the pad between sorties (during the swap)."""
    return np.asarray(approach_station_W_m(t, st)[:2] + offset_m * np.asarray(t.u_W)[:2])


@dataclass
class _Estimator:
    farm: Farm
    st: InspectionSettings
    env: FlightEnvelope
    fleet: FleetSettings
    power: PowerCurve
    costs: dict[tuple[object, ...], dict[Package, PackageCost]]

    def transit(self, a: FloatArray, b: FloatArray) -> PackageCost:
        d = float(np.linalg.norm(np.asarray(b) - np.asarray(a)))
        v = min(self.st.transit_speed_mps, self.env.max_speed_mps)
        t = d / v + v / min(self.st.max_accel_mps2, self.env.max_accel_mps2)
        return PackageCost(t, t * float(self.power(np.array([v]))[0]) / 3600.0)

    def package(self, p: Package) -> PackageCost:
        return self.costs[_visit_key(self.farm.turbines[p[0]])][(0, p[1])]

    def visit(self, ti: int) -> PackageCost:
        return self.costs[_visit_key(self.farm.turbines[ti])].get((0, "visit"), PackageCost(0, 0))

    def flight_overhead(self) -> PackageCost:
        """Take-off, landing and the hovers around them (no transit)."""
        c = next(iter(self.costs.values()))[(-1, "flight")]
        return c

    def pad(self, pkgs: Sequence[Package]) -> FloatArray:
        return pad_W_m(self.farm.turbines[pkgs[0][0]], self.st, self.fleet.pad_offset_m)

    def sorties(self, turbines: tuple[int, ...]) -> list[tuple[list[Package], float, float]]:
        """Greedy packing of the packages into sorties: (packages, time s, energy Wh)."""
        pkgs = [p for p in turbine_packages(self.farm, self.st) if p[0] in turbines]
        out: list[tuple[list[Package], float, float]] = []
        cur: list[Package] = []
        for p in pkgs:
            trial = [*cur, p]
            e = self.sortie_cost(trial)[1]
            if e <= self.fleet.usable_Wh or not cur:
                if e > self.fleet.usable_Wh:
                    raise PlanError(
                        f"package {p[1]} of turbine '{self.farm.turbines[p[0]].name}' needs "
                        f"about {e:.1f} Wh in one sortie, more than pack_Wh x (1 - "
                        f"energy_reserve_fraction) = {self.fleet.usable_Wh:.1f} Wh",
                        field="pack_Wh",
                    )
                cur = trial
            else:
                out.append((cur, *self.sortie_cost(cur)))
                cur = [p]
        if cur:
            out.append((cur, *self.sortie_cost(cur)))
        return out

    def sortie_cost(self, pkgs: Sequence[Package]) -> tuple[float, float]:
        pad = self.pad(pkgs)
        c = [self.flight_overhead()]
        pos = np.array([pad[0], pad[1], self.st.altitude_m])
        last = -1
        for p in pkgs:
            if p[0] != last:
                s = approach_station_W_m(self.farm.turbines[p[0]], self.st)
                c += [self.transit(pos, s), self.visit(p[0])]
                pos, last = s, p[0]
            c.append(self.package(p))
        c.append(self.transit(pos, np.array([pad[0], pad[1], self.st.altitude_m])))
        return sum(x.time_s for x in c), sum(x.energy_Wh for x in c)

    def vehicle(self, turbines: tuple[int, ...]) -> tuple[float, float]:
        s = self.sorties(turbines)
        t = sum(x[1] for x in s) + self.fleet.battery_swap_s * (len(s) - 1)
        return t, max(x[2] for x in s)


def _costs(
    farm: Farm,
    st: InspectionSettings,
    env: FlightEnvelope,
    power: PowerCurve,
    rate_hz: float,
    pad_offset_m: float,
) -> dict[tuple[object, ...], dict[Package, PackageCost]]:
    """Package costs of each distinct turbine, planned once alone from its pad."""
    out: dict[tuple[object, ...], dict[Package, PackageCost]] = {}
    for t in farm.turbines:
        key = _visit_key(t)
        if key in out:
            continue
        alone = Farm((t,))
        xy = pad_W_m(t, st, pad_offset_m)
        s1 = replace(st, home_W_m=(float(xy[0]), float(xy[1])))
        plan = plan_sortie(alone, turbine_packages(alone, s1), s1, env, rate_hz)
        out[key] = package_costs(plan, power)
    return out


_Sortie = tuple[list[Package], InspectionPlan, float]


def _v_max(plan: InspectionPlan) -> float:
    return float(np.linalg.norm(plan.reference.v_W_mps, axis=1).max())


def _timeline(plan: InspectionPlan, dt_s: float) -> FloatArray:
    ref = plan.reference
    step = max(1, round(dt_s * ref.rate_hz))
    p = np.asarray(ref.p_W_m)[::step]
    return np.asarray(p)


def check_fleet(altitude_m: float, envelope: FlightEnvelope, fleet: FleetSettings) -> None:
    """The fleet checks :func:`plan_farm` makes before planning: at least one vehicle, and
    every vehicle's transit layer (``altitude_m`` + i x ``transit_layer_step_m``, m) under
    the envelope's ceiling.

    Raises
    ------
    PlanError
        ``vehicles`` or ``transit_layer_step_m``.
    """
    if fleet.n_vehicles < 1:
        raise PlanError("a fleet needs at least one vehicle", field="vehicles")
    top = altitude_m + (fleet.n_vehicles - 1) * fleet.transit_layer_step_m
    if top > envelope.max_altitude_m:
        raise PlanError(
            f"the highest transit layer {top:g} m is above the ceiling "
            f"{envelope.max_altitude_m:g} m of airframe '{envelope.airframe_id}'",
            field="transit_layer_step_m",
        )


def plan_farm(
    farm: Farm,
    settings: InspectionSettings,
    envelope: FlightEnvelope,
    fleet: FleetSettings,
    power: PowerCurve,
    rate_hz: float = 500.0,
    shares: tuple[tuple[int, ...], ...] | None = None,
) -> FarmPlan:
    """Plan the farm for the fleet (module docstring) and prove clearance and separation.

    Parameters
    ----------
    farm : Farm
        Every turbine.
    settings : InspectionSettings
        Inspection settings; ``home_W_m`` is ignored (each vehicle's pad is chosen),
        ``altitude_m`` is the lowest transit layer.
    envelope : FlightEnvelope
    fleet : FleetSettings
    power : PowerCurve
        Steady power of the airframe against speed.
    rate_hz : float, optional
        Reference sample rate, Hz.
    shares : tuple of tuple of int, optional
        Turbines of each vehicle (None: :func:`allocate`).

    Raises
    ------
    PlanError
        ``vehicles`` (pads too close, no separation), ``pack_Wh`` (a package over the
        pack), ``transit_layer_step_m`` (a layer above the ceiling), or the clearance
        errors of :func:`~sim.turbine.planner.plan_sortie`.
    """
    check_fleet(settings.altitude_m, envelope, fleet)
    costs = _costs(farm, settings, envelope, power, rate_hz, fleet.pad_offset_m)
    est = _Estimator(farm, settings, envelope, fleet, power, costs)
    m = len(farm.turbines)
    single = est.vehicle(tuple(range(m)))[0]
    if shares is None:
        shares, est_makespan = allocate(m, fleet.n_vehicles, est.vehicle)
    else:
        est_makespan = max(est.vehicle(s)[0] for s in shares if s)
    vehicles: list[
        tuple[str, float, tuple[int, ...], list[tuple[list[Package], InspectionPlan, float]]]
    ] = []
    for i, share in enumerate(shares):
        alt = settings.altitude_m + i * fleet.transit_layer_step_m
        sorties: list[_Sortie] = []
        queue = [list(x[0]) for x in (est.sorties(share) if share else [])]
        while queue:
            pk = queue.pop(0)
            xy = est.pad(pk)
            st = replace(settings, altitude_m=alt, home_W_m=(float(xy[0]), float(xy[1])))
            plan = plan_sortie(farm, tuple(pk), st, envelope, rate_hz)
            e = reference_energy_Wh(plan.reference, power)
            if e > fleet.usable_Wh and len(pk) > 1:
                moved = pk.pop()
                if queue:
                    queue[0].insert(0, moved)
                else:
                    queue.append([moved])
                queue.insert(0, pk)
                continue
            if e > fleet.usable_Wh:
                raise PlanError(
                    f"sortie {pk} needs {e:.1f} Wh, more than pack_Wh x (1 - "
                    f"energy_reserve_fraction) = {fleet.usable_Wh:.1f} Wh",
                    field="pack_Wh",
                )
            sorties.append((pk, plan, e))
        vehicles.append((f"V{i + 1}", alt, share, sorties))
    active = [i for i, v in enumerate(vehicles) if v[3]]
    pads = {i: [pl.settings.home_W_m for _, pl, _ in vehicles[i][3]] for i in active}
    for i, j in itertools.combinations(active, 2):
        d = min(math.dist(a, b) for a in pads[i] for b in pads[j])
        if d < fleet.required_separation_m:
            raise PlanError(
                f"pads of V{i + 1} and V{j + 1} are {d:.1f} m apart, less than "
                f"min_separation_m + separation_margin_m = {fleet.required_separation_m:g} m",
                field="vehicles",
            )
    schedules = [
        VehicleSchedule(
            tuple(_timeline(pl, TIMELINE_DT_S) for _, pl, _ in vehicles[i][3]),
            max(
                float(np.linalg.norm(pl.reference.v_W_mps, axis=1).max())
                for _, pl, _ in vehicles[i][3]
            ),
        )
        for i in active
    ]
    act_delays, proof = deconflict(
        schedules,
        fleet.required_separation_m,
        fleet.battery_swap_s,
        fleet.delay_step_s,
        fleet.max_delay_s,
    )
    if len(active) >= 2:
        proof = replace(proof, pair=(active[proof.pair[0]], active[proof.pair[1]]))
    delays = [0.0] * len(vehicles)
    for k, i in enumerate(active):
        delays[i] = act_delays[k]
    out = []
    for (name, alt, share, sorties), d in zip(vehicles, delays, strict=True):
        # the flown sortie is its reference; starts on the timeline grid as in the proof
        grid = [(len(_timeline(pl, TIMELINE_DT_S)) - 1) * TIMELINE_DT_S for _, pl, _ in sorties]
        starts = sortie_starts_s(grid, d, fleet.battery_swap_s)
        out.append(
            VehiclePlan(
                name,
                alt,
                share,
                tuple(
                    SortiePlan(k, t0, tuple(pk), pl, e)
                    for k, ((pk, pl, e), t0) in enumerate(zip(sorties, starts, strict=True))
                ),
            )
        )
    makespan = max(v.end_s for v in out)
    return FarmPlan(tuple(out), proof, tuple(delays), makespan, est_makespan, single, fleet, farm)
