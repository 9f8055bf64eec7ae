"""The function a worker process runs for one flight (local pool or Dask worker).

A worker imports the twin once (:func:`warm_up`, the process initializer of the local pool;
the numba kernels load from their on-disk cache on the first flight), limits its native
math libraries to one thread (:mod:`server.campaign.native_threads`: a pool already runs
one worker per core), and keeps, for the last task's mission, wind and airframe, the
parsed mission and scenario, the airframe's parameters and the compiled reference
(:func:`sim.flight.prepare`), so a worker's thousands of flights parse and compile them
once. None of this changes a row: a flight is a pure function of its task.
"""

from __future__ import annotations

import json
import os
import signal
import time
from typing import Any

_PARSED: dict[str, Any] = {}
_PREPARED: dict[str, Any] = {}


def _parsed(task: dict[str, Any]) -> tuple[Any, Any]:
    from missions.scenarios.schema import parse_scenario
    from missions.schema import parse_any_mission

    key = json.dumps([task["mission"], task["wind"]], sort_keys=True)
    if _PARSED.get("key") != key:
        _PARSED["key"] = key
        _PARSED["value"] = (
            parse_any_mission(task["mission"], "<campaign mission>"),
            parse_scenario(task["wind"], "<campaign wind>"),
        )
        _PREPARED.clear()
    return _PARSED["value"]


def _prepared(mission: Any, airframe: str, wind: Any = None, controller: str = "twin") -> Any:
    """:func:`sim.flight.prepare` of ``airframe`` and ``controller`` and the current parsed
    mission and wind, memoised (the delta wing's plan takes tens of seconds: one per
    campaign variant, not per run)."""
    from sim.flight import prepare

    key = f"{airframe}/{controller}"
    if key not in _PREPARED:
        _PREPARED[key] = prepare(mission, airframe, wind, controller)
    return _PREPARED[key]


def warm_up() -> None:
    """Initializer of a local pool's worker: import the twin, then keep its BLAS to one
    thread (Dask's nanny already starts its workers with one BLAS thread)."""
    import sim.flight  # noqa: F401  (numpy, scipy and numba: both OpenBLAS are loaded)
    from server.campaign.native_threads import limit_blas_threads

    limit_blas_threads(1)


def warm_up_ignoring_interrupt() -> None:
    """Initializer of a ``twin pool`` worker: :func:`warm_up`, and SIGINT ignored. A Ctrl-C
    at the pool's terminal reaches its whole process group; the pool stops its workers
    itself (they finish their flight and exit), so they must not die of it mid-task."""
    warm_up()
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def worker_pid(hold_s: float = 0.0) -> int:
    """This worker's process id, after holding the worker ``hold_s`` seconds (the task
    :meth:`LocalBackend.start <server.campaign.backends.LocalBackend.start>` submits to
    start every worker)."""
    time.sleep(hold_s)
    return os.getpid()


def load_kernels() -> None:
    """Load the compiled numba kernels of a campaign flight into this process: fly a 4 m
    line in turbulence once (the closed loop, the Dryden wind and the wind observer, the
    annular airframe; ~0.1 s of flying after the on-disk cache load). Run in the local
    backend's forkserver (:mod:`server.campaign.preload`), so that every worker forked from
    it flies its first task at once. Changes no later flight (each is a pure function of
    its task); the delta wing's kernels still load on its first flight."""
    from missions.scenarios import load_scenario
    from missions.schema import LineMission
    from sim.flight import fly

    line = LineMission(kind="line", name="kernel-load", length_m=4.0, altitude_m=2.0, hover_s=0.1)
    fly(line, "white", seed=0, wind=load_scenario("moderate"))


ROW_METRICS = (
    "rms_position_error_m",
    "max_position_error_m",
    "max_tilt_deg",
    "energy_Wh",
    "flight_time_s",
    "crash_reason",
    "ended_on_ground",
)

INSPECTION_ROW_METRICS = ("min_clearance_m", "clearance_required_m", "clearance_violation")
"""Row keys of a turbine inspection's flight
(:func:`missions.turbine_plan.inspection_flight_metrics`), kept when the flight has them:
the issue's "min clearance >= 3 m on every run"."""


def _fly(task: dict[str, Any]) -> Any:
    from sim.flight import fly

    mission, wind = _parsed(task)
    return fly(
        mission,
        task["airframe"],
        allocation=task["allocation"],
        seed=task["seed"],
        wind=wind,
        prepared=_prepared(mission, task["airframe"], wind, task.get("controller", "twin")),
        wind_observer=task.get("wind_observer", True),
        controller=task.get("controller", "twin"),
    )


def _row(task: dict[str, Any], metrics: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {
        "variant": task["variant"],
        "airframe": task["airframe"],
        "allocation": task["allocation"],
        "seed": task["seed"],
        "crashed": bool(metrics["crashed"]),
    }
    for k in ROW_METRICS:
        row[k] = metrics[k]
    for k in INSPECTION_ROW_METRICS:
        if k in metrics:
            row[k] = metrics[k]
    return row


def envelope_verdict(airframe: str, flight: Any) -> dict[str, Any]:
    """Row keys of :func:`sim.envelope.verdict.classify` for a crashed flight (the
    airframe's envelope is computed once per worker process); ``envelope_verdict`` None
    for a flight that did not crash."""
    if not flight.metrics["crashed"]:
        return {"envelope_verdict": None}
    from sim.envelope.compute import envelope_of
    from sim.envelope.verdict import classify

    return classify(flight.result.columns, envelope_of(airframe), True)


def run_flight(task: dict[str, Any]) -> dict[str, Any]:
    """Fly one (variant, seed) and return its row (units in the key names); a crashed
    run carries its verdict against the wind envelope (:func:`envelope_verdict`)."""
    t0 = time.perf_counter()
    f = _fly(task)
    row = _row(task, f.metrics)
    row.update(envelope_verdict(task["airframe"], f))
    row["wall_s"] = time.perf_counter() - t0
    return row


TRAJECTORY_COLUMNS = (
    "t_s",
    "p_W_m_x",
    "p_W_m_y",
    "p_W_m_z",
    "p_ref_W_m_x",
    "p_ref_W_m_y",
    "p_ref_W_m_z",
)
"""Recorded columns a replay returns (the report's worst-runs figure)."""


def replay_flight(task: dict[str, Any]) -> dict[str, Any]:
    """Fly ``task`` again: its row (to compare with the stored one) and its trajectory
    (``columns``: :data:`TRAJECTORY_COLUMNS` at the recording rate)."""
    f = _fly(task)
    out = _row(task, f.metrics)
    out["columns"] = {k: f.result.columns[k] for k in TRAJECTORY_COLUMNS}
    return out
