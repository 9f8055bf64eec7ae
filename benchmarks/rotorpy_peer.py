"""RotorPy flown beside the twin, in the same run, on an equivalent task (issue 22).

The peer is RotorPy's quadrotor (``rotorpy.vehicles.multirotor``, the ``hummingbird``
parameters, aerodynamics on) under its SE3 geometric controller (Lee et al. 2010,
``rotorpy.controllers.quadrotor_control``) at 500 Hz, flying the task of
``missions/line.json``: hover at the mission altitude, a 60 m straight line at 10 m/s
(trapezoidal speed, the mission's 3 m/s^2), hover again, through RotorPy's own entry
points (``rotorpy.simulate.simulate`` for one vehicle, ``simulate_batch`` with its
PyTorch ``BatchedMultirotor`` for a batch). Only the reference trajectory
(:class:`LineReference`, :class:`BatchedLineReference`) is written here: flat outputs of a
trapezoidal speed profile, in the interface RotorPy's trajectories have.

RotorPy is optional (``pip install -e ".[bench]"``); :func:`rotorpy_missing` says why it
cannot run, and the benchmarks then print no ratio.
"""

from __future__ import annotations

import importlib.util
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

CONTROL_RATE_HZ = 500.0
"""RotorPy's simulation step = its controller's period (one ``controller.update`` per step)."""

BATCH_DRONES = 100
"""Vehicles in the batched peer: the user's 100-seed campaign."""

BATCH_SIM_S = 2.0
"""Simulated seconds of the batched peer: RotorPy's batch on a CPU costs ~40-60 ms per
500 Hz step for 100 drones (PyTorch dispatch of small tensors), so the whole 15 s task
would take minutes; its rate per step does not depend on where on the task it is, so
the batch flies the first 2 s of :data:`BATCH_TASK` (0.5 s of hover, then the start of
the line)."""


def rotorpy_missing(batched: bool = False) -> str | None:
    """None when RotorPy (and, for ``batched``, torch, roma and torchdiffeq) can be
    imported; otherwise one line saying what is missing."""
    names = ["rotorpy"] + (["torch", "roma", "torchdiffeq"] if batched else [])
    missing = [n for n in names if importlib.util.find_spec(n) is None]
    if not missing:
        return None
    return (
        f"RotorPy not measured in this run ({', '.join(missing)} not installed: "
        'pip install -e ".[bench]"): no ratio'
    )


@dataclass(frozen=True)
class LineTask:
    """Hover, a straight line along +x at constant altitude, hover (SI units).

    The speed profile is trapezoidal: ``accel_mps2`` up to ``speed_mps``, cruise, the
    same deceleration; a line too short for the cruise speed peaks lower (triangle).
    """

    altitude_m: float = 10.0
    length_m: float = 60.0
    speed_mps: float = 10.0
    accel_mps2: float = 3.0
    hover_s: float = 3.0

    @property
    def ramp_s(self) -> float:
        """Duration of one speed ramp, s (triangle profile when the line is short)."""
        return min(self.speed_mps, float(np.sqrt(self.length_m * self.accel_mps2))) / (
            self.accel_mps2
        )

    @property
    def line_s(self) -> float:
        """Duration of the line, s: two ramps plus the cruise."""
        v_top = self.accel_mps2 * self.ramp_s
        cruise_m = self.length_m - v_top * self.ramp_s
        return 2.0 * self.ramp_s + cruise_m / v_top

    @property
    def duration_s(self) -> float:
        return 2.0 * self.hover_s + self.line_s

    def along(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Distance (m), speed (m/s) and acceleration (m/s^2) along the line at ``t_s``."""
        a, tr = self.accel_mps2, self.ramp_s
        v_top = a * tr
        tl = self.line_s
        tau = np.clip(np.asarray(t_s, dtype=float) - self.hover_s, 0.0, tl)
        up = tau < tr
        down = tau > tl - tr
        td = tl - tau  # time left on the line
        s = np.where(up, 0.5 * a * tau**2, np.where(down, self.length_m - 0.5 * a * td**2, 0.0))
        s = np.where(~up & ~down, 0.5 * a * tr**2 + v_top * (tau - tr), s)
        v = np.where(up, a * tau, np.where(down, a * td, v_top))
        on = (np.asarray(t_s) > self.hover_s) & (np.asarray(t_s) < self.hover_s + tl)
        acc = np.where(on & up, a, np.where(on & down, -a, 0.0))
        return s, v, acc


BATCH_TASK = LineTask(hover_s=0.5)


class LineReference:
    """Flat outputs of :class:`LineTask` for RotorPy's ``simulate`` (one vehicle)."""

    def __init__(self, task: LineTask) -> None:
        self.task = task

    def update(self, t: float) -> dict[str, Any]:
        s, v, a = self.task.along(np.asarray(t))
        z = np.zeros(3)
        return {
            "x": np.array([float(s), 0.0, self.task.altitude_m]),
            "x_dot": np.array([float(v), 0.0, 0.0]),
            "x_ddot": np.array([float(a), 0.0, 0.0]),
            "x_dddot": z,
            "x_ddddot": z,
            "yaw": 0.0,
            "yaw_dot": 0.0,
            "yaw_ddot": 0.0,
        }


class BatchedLineReference:
    """Flat outputs of :class:`LineTask` for ``simulate_batch``: every drone flies the same
    line, evaluated at its own time (array of shape ``(n,)``) in one vectorised call."""

    def __init__(self, task: LineTask, n: int) -> None:
        import torch

        self.task = task
        self.n = n
        self._zeros3 = torch.zeros(n, 3, dtype=torch.double)
        self._zeros1 = torch.zeros(n, dtype=torch.double)

    def update(self, t: np.ndarray) -> dict[str, Any]:
        import torch

        s, v, a = self.task.along(np.broadcast_to(np.asarray(t, dtype=float), (self.n,)))
        x = torch.zeros(self.n, 3, dtype=torch.double)
        x[:, 0] = torch.from_numpy(np.ascontiguousarray(s))
        x[:, 2] = self.task.altitude_m
        xd = torch.zeros(self.n, 3, dtype=torch.double)
        xd[:, 0] = torch.from_numpy(np.ascontiguousarray(v))
        xdd = torch.zeros(self.n, 3, dtype=torch.double)
        xdd[:, 0] = torch.from_numpy(np.ascontiguousarray(a))
        return {
            "x": x,
            "x_dot": xd,
            "x_ddot": xdd,
            "x_dddot": self._zeros3,
            "x_ddddot": self._zeros3,
            "yaw": self._zeros1,
            "yaw_dot": self._zeros1,
            "yaw_ddot": self._zeros1,
        }


def _hover_speed_rad_s(qp: dict[str, Any]) -> float:
    """Rotor speed that carries the weight, rad/s: 4 k_eta w^2 = m g."""
    return float(np.sqrt(qp["mass"] * 9.81 / (qp["num_rotors"] * qp["k_eta"])))


def _world(task: LineTask) -> Any:
    from rotorpy.world import World

    return World(
        {
            "bounds": {
                "extents": [-20.0, task.length_m + 20.0, -20.0, 20.0, -1.0, task.altitude_m + 20]
            },
            "blocks": [],
        }
    )


@dataclass(frozen=True)
class PeerResult:
    """One RotorPy measurement: simulated vehicle-seconds, wall seconds, tracking."""

    vehicles: int
    sim_s: float
    wall_s: float
    max_position_error_m: float
    exit_status: str

    @property
    def vehicle_seconds_per_wall_second(self) -> float:
        return self.vehicles * self.sim_s / self.wall_s


def fly_single(task: LineTask, seed: int = 0) -> PeerResult:
    """Fly ``task`` once with ``rotorpy.simulate.simulate`` (SE3 control at 500 Hz, mocap
    and IMU models on, no wind); time the call."""
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.estimators.nullestimator import NullEstimator
    from rotorpy.sensors.external_mocap import MotionCapture
    from rotorpy.sensors.imu import Imu
    from rotorpy.simulate import simulate
    from rotorpy.vehicles.hummingbird_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.wind.default_winds import NoWind

    # RotorPy's sensor models draw from numpy's global generator (its API, not ours)
    np.random.seed(seed)  # noqa: NPY002
    w0 = _hover_speed_rad_s(quad_params)
    x0 = {
        "x": np.array([0.0, 0.0, task.altitude_m]),
        "v": np.zeros(3),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, w0),
    }
    rate = int(CONTROL_RATE_HZ)
    ref = LineReference(task)
    t0 = time.perf_counter()
    out = simulate(
        _world(task),
        x0,
        Multirotor(quad_params, initial_state=x0),
        SE3Control(quad_params),
        ref,
        NoWind(),
        Imu(sampling_rate=rate),
        MotionCapture(sampling_rate=rate),
        NullEstimator(),
        task.duration_s,
        1.0 / CONTROL_RATE_HZ,
        0.25,
        use_mocap=False,
        terminate=False,
    )
    wall = time.perf_counter() - t0
    t_s, state, flat = out[0], out[1], out[3]
    err = np.linalg.norm(state["x"] - flat["x"], axis=1)
    return PeerResult(1, float(t_s[-1]), wall, float(err.max()), str(out[8].name))


def fly_batch(
    task: LineTask, n: int = BATCH_DRONES, threads: int = 1, sim_s: float | None = None
) -> PeerResult:
    """Fly ``n`` copies of ``task`` (its first ``sim_s`` seconds; None: all of it) in one
    ``rotorpy.simulate.simulate_batch`` call (PyTorch on the CPU with ``threads`` intra-op
    threads, fixed-step ``rk4``, collision checks off: the world is empty); time it."""
    import torch
    from rotorpy.controllers.quadrotor_control import BatchedSE3Control
    from rotorpy.sensors.imu import BatchedImu
    from rotorpy.simulate import simulate_batch
    from rotorpy.vehicles.hummingbird_params import quad_params
    from rotorpy.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams
    from rotorpy.wind.default_winds import BatchedNoWind

    torch.set_num_threads(threads)
    torch.manual_seed(0)
    dev = torch.device("cpu")
    w0 = _hover_speed_rad_s(quad_params)
    x0 = {
        "x": torch.tensor([0.0, 0.0, task.altitude_m], dtype=torch.double).repeat(n, 1),
        "v": torch.zeros(n, 3, dtype=torch.double),
        "q": torch.tensor([0.0, 0.0, 0.0, 1.0], dtype=torch.double).repeat(n, 1),
        "w": torch.zeros(n, 3, dtype=torch.double),
        "wind": torch.zeros(n, 3, dtype=torch.double),
        "rotor_speeds": torch.full((n, 4), w0, dtype=torch.double),
    }
    params = BatchedMultirotorParams([dict(quad_params) for _ in range(n)], n, dev)
    t0 = time.perf_counter()
    out = simulate_batch(
        _world(task),
        x0,
        BatchedMultirotor(params, n, x0, dev, integrator="rk4"),
        BatchedSE3Control(params, n, dev),
        BatchedLineReference(task, n),
        BatchedNoWind(n),
        BatchedImu(n, sampling_rate=int(CONTROL_RATE_HZ)),
        np.full(n, task.duration_s if sim_s is None else min(sim_s, task.duration_s)),
        1.0 / CONTROL_RATE_HZ,
        0.25,
        terminate=False,
        check_collisions=False,
    )
    wall = time.perf_counter() - t0
    t_s, state, flat = out[0], out[1], out[3]
    err = np.linalg.norm(np.asarray(state["x"]) - np.asarray(flat["x"]), axis=-1)
    status = {str(s.name) for s in out[6]}
    return PeerResult(
        n, float(np.asarray(t_s)[-1].max()), wall, float(np.nanmax(err)), "/".join(sorted(status))
    )
