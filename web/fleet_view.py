"""Every live flight in the scene and in a list: the console's fleet.

The followed flight is drawn in full by the console's vehicle model (trail, rotors,
plots); every *other* live flight is drawn here as its airframe's body mesh (one
``add_batched_meshes_simple`` node per model kind, :data:`web.vehicles.MODEL_SCALE` times
life size, no moving parts) posed from its latest snapshot. Every live flight, followed or
not, also gets a beacon above it: a point of its fleet colour (:data:`FLEET_COLOURS`,
unlit, so it reads at any distance and in any light) and a label ``V<n> <id's last 4> <state>``;
``n`` is its row in the fleet list (:func:`fleet_markdown`). Poses come from
:meth:`server.service.TwinService.fleet_members` (one pass over the live flights).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Final

import numpy as np
import viser

from sim import airframes
from web.vehicles import MODELS

FLEET_COLOURS: Final = (
    (230, 25, 75), (60, 180, 75), (0, 130, 200), (245, 130, 48), (145, 30, 180),
    (70, 240, 240), (240, 50, 230), (210, 245, 60), (0, 128, 128), (170, 110, 40),
)  # fmt: skip
"""Beacon colours by list row (cycled): distinct, saturated."""
BEACON_UP_M: Final = 3.0
"""Height of a beacon above its vehicle, m."""
MOVE_EPS_M: Final = 0.02
"""Beacons and labels that moved less than this are not sent again, m."""
BEACON_SIZE_M: Final = 1.2
"""Point size of a beacon, m."""


def colour_of(index: int) -> tuple[int, int, int]:
    """Fleet colour of list row ``index`` (1-based)."""
    return FLEET_COLOURS[(index - 1) % len(FLEET_COLOURS)]


def label_text(m: dict[str, Any]) -> str:
    """Scene label of a member: ``V<n> <last 4 characters of its id> <state>`` (short: the
    labels of vehicles close together must not run into each other; the list has the ids)."""
    return f"V{m['index']} {m['flight_id'][-4:]} {m['state']}"


def fleet_markdown(members: Sequence[dict[str, Any]], followed: str | None) -> str:
    """The fleet list: one table row per live flight (the followed one marked)."""
    if not members:
        return "**Fleet**: no live flight"
    n = len(members)
    lines = [
        f"**Fleet**: {n} live flight{'s' if n != 1 else ''}",
        "",
        "| | flight | airframe | state | t, s |",
        "|---|---|---|---|---|",
    ]
    for m in members:
        mark = " (followed)" if m["flight_id"] == followed else ""
        lines.append(
            f"| V{m['index']} | {m['flight_id']}{mark} | {m['airframe']} | {m['state']} | "
            f"{m['t_s']:.1f} / {m['duration_s']:.0f} |"
        )
    return "\n".join(lines)


def _posed(m: dict[str, Any]) -> bool:
    p, q = m.get("p_W_m"), m.get("q_WB_wxyz")
    return p is not None and q is not None and None not in p and None not in q


def _mesh(model: str, params: Any) -> tuple[np.ndarray, np.ndarray]:
    """The hull of scene model ``model`` (:data:`web.vehicles.MODELS`), as the followed
    vehicle draws it."""
    return MODELS[model].hull(params)


class FleetView:
    """The fleet's nodes under ``/fleet`` of ``server``'s scene."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self._batches: dict[str, tuple[int, Any]] = {}  # model -> (count, handle)
        self._beacons: tuple[int, Any] | None = None
        self._labels: dict[str, tuple[str, Any]] = {}  # flight id -> (text, handle)
        self.drawn: dict[str, int] = {}  # model -> bodies drawn (the followed one excluded)
        self.beacons = 0
        self.beacon_points = np.zeros((0, 3), dtype=np.float32)  # what the beacons show, m

    def update(self, members: Sequence[dict[str, Any]], followed: str | None) -> None:
        """Draw ``members`` (call inside ``server.atomic()``); ``followed`` is drawn by the
        console's full model, so only its beacon and label come from here."""
        posed = [m for m in members if _posed(m)]
        by_model: dict[str, list[dict[str, Any]]] = {}
        params: dict[str, Any] = {}
        for m in posed:
            if m["flight_id"] == followed:
                continue
            try:
                af = airframes.get_airframe(m["airframe"] or "white")
            except airframes.AirframeError:
                af = airframes.get_airframe("white")
            model = af.visual().model
            by_model.setdefault(model, []).append(m)
            params.setdefault(model, af.params)
        sc = self.server.scene
        for model in set(self._batches) - set(by_model):
            self._batches.pop(model)[1].remove()
        for model, ms in by_model.items():
            pos = np.array([m["p_W_m"] for m in ms], dtype=np.float32)
            wxyz = np.array([m["q_WB_wxyz"] for m in ms], dtype=np.float32)
            old = self._batches.get(model)
            if old is not None and old[0] == len(ms):
                old[1].batched_positions = pos
                old[1].batched_wxyzs = wxyz
            else:
                if old is not None:
                    old[1].remove()
                v, f = _mesh(model, params[model])
                h = sc.add_batched_meshes_simple(
                    f"/fleet/{model}", v, f, batched_wxyzs=wxyz, batched_positions=pos,
                    batched_colors=(200, 200, 200), side="double", lod="off",
                )  # fmt: skip
                self._batches[model] = (len(ms), h)
        self.drawn = {model: len(ms) for model, ms in by_model.items()}
        self._draw_beacons(posed)
        self._draw_labels(posed)

    def _draw_beacons(self, posed: list[dict[str, Any]]) -> None:
        if not posed:
            if self._beacons is not None:
                self._beacons[1].remove()
                self._beacons = None
            self.beacons = 0
            self.beacon_points = np.zeros((0, 3), dtype=np.float32)
            return
        pts = np.array([m["p_W_m"] for m in posed], dtype=np.float32)
        pts[:, 2] += BEACON_UP_M
        cols = np.array([colour_of(m["index"]) for m in posed], dtype=np.uint8)
        if self._beacons is not None and self._beacons[0] == len(posed):
            if pts.shape == self.beacon_points.shape and np.allclose(
                pts, self.beacon_points, atol=MOVE_EPS_M
            ):
                return  # nothing moved: send nothing
            self._beacons[1].points = pts
            self._beacons[1].colors = cols
        else:
            if self._beacons is not None:
                self._beacons[1].remove()
            h = self.server.scene.add_point_cloud(
                "/fleet/beacons", pts, cols, point_size=BEACON_SIZE_M, point_shape="circle",
                point_shading="flat", precision="float32",
            )  # fmt: skip
            self._beacons = (len(posed), h)
        self.beacons = len(posed)
        self.beacon_points = pts

    def _draw_labels(self, posed: list[dict[str, Any]]) -> None:
        live = {m["flight_id"] for m in posed}
        for fid in set(self._labels) - live:
            self._labels.pop(fid)[1].remove()
        for m in posed:
            fid, text = m["flight_id"], label_text(m)
            p = np.asarray(m["p_W_m"], dtype=float) + np.array([0.0, 0.0, BEACON_UP_M + 1.0])
            old = self._labels.get(fid)
            if old is not None and old[0] == text:
                if np.max(np.abs(np.subtract(old[1].position, p))) > MOVE_EPS_M:
                    old[1].position = tuple(p)
                continue
            if old is not None:
                old[1].remove()
            h = self.server.scene.add_label(f"/fleet/label_{fid}", text, position=tuple(p))
            self._labels[fid] = (text, h)
