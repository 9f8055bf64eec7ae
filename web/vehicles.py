"""Vehicle models in the scene, posed from telemetry.

- :class:`AnnularModel`: the ring wing (seed 000, D = 0.70 m) with its rotors at the arm
  positions of eq. (53); each rotor disc spins about k at the commanded speed slowed by
  :data:`SPIN_VISUAL_RATIO` (at 60 frames per second a 270 rad/s disc would alias), in its
  own direction (``rotor_spin``).
- :class:`DeltaModel`: the flying wing of seed 001 (body x forward, z down) with two
  propellers and two elevons deflecting by their commanded angle.

:func:`make_vehicle` picks the model an airframe asks for
(:meth:`sim.airframes.base.Airframe.visual`). Both are drawn :data:`MODEL_SCALE` times
life size under one frame node so that they read at mission scale; the body axes are
drawn with the thrust axis (k of the annular wing, the propeller axis of the delta wing)
highlighted.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import viser

from sim import airframes
from web import derived, geometry

MODEL_SCALE = 4.0
DELTA_SCALE = MODEL_SCALE / 2.0
"""The delta wing spans 1.42 m: drawn half as enlarged as the 0.70 m ring."""
SPIN_VISUAL_RATIO = 0.05
K_AXIS_COLOR = (255, 200, 0)


class AnnularModel:
    """The annular-wing quadrotor under ``root`` (default ``/vehicle``)."""

    @staticmethod
    def hull(params: Any) -> tuple[np.ndarray, np.ndarray]:
        """Vertices (scaled, m) and faces of the ring wing: what the fleet view draws."""
        v, f = geometry.ring(0.5 * params.wing_diameter_m, params.wing_chord_m, 0.012)
        return v * MODEL_SCALE, f

    def __init__(
        self,
        server: viser.ViserServer,
        params: Any,
        root: str = "/vehicle",
        color: tuple[int, int, int] = (200, 200, 200),
    ) -> None:
        self.params = params
        self.root = root
        sc = server.scene
        self.frame = sc.add_frame(root, show_axes=False)
        S = MODEL_SCALE  # a frame's scale does not carry to its children: scale each part
        v, f = self.hull(params)
        sc.add_mesh_simple(f"{root}/ring", v, f, color=color, side="double")
        sc.add_frame(f"{root}/axes", axes_length=0.3 * S, axes_radius=0.006 * S)
        sc.add_line_segments(
            f"{root}/k_axis", np.array([[[0, 0, 0], [0, 0, 0.55 * S]]], dtype=np.float32),
            K_AXIS_COLOR, thickness=0.02 * S,
        )  # fmt: skip
        dv, df = geometry.disc(params.rotor_radius_m)
        bv, bf = geometry.blade(params.rotor_radius_m, 0.018)
        dv, bv = dv * S, bv * S
        self.rotors: list[viser.FrameHandle] = []
        self._angle = np.zeros(params.n_rotors)
        for i, p in enumerate(params.rotor_positions_B_m):
            node = sc.add_frame(f"{root}/rotor{i}", show_axes=False, position=tuple(p * S))
            sc.add_mesh_simple(f"{root}/rotor{i}/disc", dv, df, color=(120, 120, 130),
                               opacity=0.35, side="double")  # fmt: skip
            sc.add_mesh_simple(f"{root}/rotor{i}/blade", bv, bf, color=(30, 30, 30),
                               side="double")  # fmt: skip
            self.rotors.append(node)
        self._last_t: float | None = None

    @property
    def n_rotors(self) -> int:
        return self.params.n_rotors

    def update(self, snap: Mapping[str, Any]) -> None:
        """Pose the model from a snapshot; call inside ``server.atomic()``."""
        spins = tuple(-s for s in self.params.rotor_spin)
        self._last_t = pose_and_spin(
            self.frame, snap, self._last_t, self._angle, self.rotors, spins, (0.0, 0.0, 1.0)
        )


def pose_and_spin(
    frame: Any,
    snap: Mapping[str, Any],
    last_t: float | None,
    angles: np.ndarray,
    rotors: list[Any],
    spins: tuple[float, ...],
    axis: tuple[float, float, float],
) -> float | None:
    """Pose ``frame`` from a snapshot and turn each rotor node about ``axis`` by its
    measured speed (slowed by SPIN_VISUAL_RATIO) times its spin sign; returns the new
    last time (unchanged when the snapshot has no pose)."""
    p, q = snap.get("p_W_m"), snap.get("q_WB_wxyz")
    if p is None or q is None or None in p or None in q:
        return last_t
    frame.position = tuple(p)
    frame.wxyz = tuple(q)
    t = snap.get("t_s")
    dt = 0.0 if last_t is None or t is None else max(0.0, min(0.1, t - last_t))
    w = derived.rotor_speeds(snap)
    for i, node in enumerate(rotors):
        wi = w[i] if i < len(w) and math.isfinite(w[i]) else 0.0
        angles[i] += spins[i] * wi * dt * SPIN_VISUAL_RATIO
        node.wxyz = derived.axis_angle_wxyz(axis, float(angles[i]))
    return t


class DeltaModel:
    """The twin-rotor delta wing under ``root``; body frame x forward, z down (seed 001)."""

    @staticmethod
    def hull(params: Any) -> tuple[np.ndarray, np.ndarray]:
        """Vertices (scaled, m) and faces of the flying wing: what the fleet view draws."""
        return geometry.delta_wing(params.span_m * DELTA_SCALE, params.chord_m * DELTA_SCALE)

    def __init__(
        self,
        server: viser.ViserServer,
        params: Any,
        root: str = "/vehicle",
        color: tuple[int, int, int] = (90, 90, 100),
    ) -> None:
        self.params = params
        self.root = root
        sc = server.scene
        self.frame = sc.add_frame(root, show_axes=False)
        S = DELTA_SCALE
        b, c = params.span_m * S, params.chord_m * S
        v, f = self.hull(params)
        sc.add_mesh_simple(f"{root}/wing", v, f, color=color, side="double")
        sc.add_frame(f"{root}/axes", axes_length=0.4 * S, axes_radius=0.008 * S)
        sc.add_line_segments(
            f"{root}/thrust_axis", np.array([[[0, 0, 0], [0.8 * S, 0, 0]]], dtype=np.float32),
            K_AXIS_COLOR, thickness=0.02 * S,
        )  # fmt: skip
        self.elevons: list[viser.FrameHandle] = []
        ev, ef = geometry.elevon(0.35 * b, 0.2 * c)
        for i, side in enumerate((1.0, -1.0)):
            node = sc.add_frame(f"{root}/elevon{i}", show_axes=False,
                                position=(-0.5 * c, side * 0.12 * b, 0.0))  # fmt: skip
            sc.add_mesh_simple(f"{root}/elevon{i}/plate", ev, ef * 1, color=(200, 80, 60),
                               side="double", scale=(1.0, side, 1.0))  # fmt: skip
            self.elevons.append(node)
        bv, bf = geometry.blade(0.127 * S, 0.02 * S)
        self.props: list[viser.FrameHandle] = []
        for i, side in enumerate((1.0, -1.0)):
            node = sc.add_frame(f"{root}/prop{i}", show_axes=False,
                                position=(0.1 * c, side * 0.25 * b, 0.0))  # fmt: skip
            q = derived.axis_angle_wxyz((0, 1, 0), math.pi / 2)  # disc normal along x_B
            sc.add_mesh_simple(
                f"{root}/prop{i}/blade", bv, bf, color=(30, 30, 30), side="double", wxyz=q
            )
            self.props.append(node)
        self._angle = np.zeros(2)
        self._last_t: float | None = None

    @property
    def n_rotors(self) -> int:
        return 2

    def update(self, snap: Mapping[str, Any]) -> None:
        p, q = snap.get("p_W_m"), snap.get("q_WB_wxyz")
        if p is None or q is None or None in p or None in q:
            return
        self._last_t = pose_and_spin(
            self.frame, snap, self._last_t, self._angle, self.props, (1.0, -1.0), (1.0, 0.0, 0.0)
        )
        defl = snap.get("elevon_rad") or [0.0, 0.0]
        for i, node in enumerate(self.elevons):
            d = defl[i] if i < len(defl) and defl[i] is not None else 0.0
            node.wxyz = derived.axis_angle_wxyz((0, 1, 0), float(d))


MODELS: dict[str, type[AnnularModel] | type[DeltaModel]] = {
    "annular": AnnularModel,
    "delta": DeltaModel,
}
"""Scene model classes by :attr:`sim.airframes.base.VisualModel.model`."""


def make_vehicle(server: viser.ViserServer, airframe: str) -> AnnularModel | DeltaModel:
    """The model of a named airframe (``white``, ``blue``, ``delta``; unknown: white)."""
    try:
        af = airframes.get_airframe(airframe)
    except airframes.AirframeError:
        af = airframes.get_airframe("white")
    vis = af.visual()
    return MODELS[vis.model](server, af.params, color=vis.color_rgb)
