"""The static world and the per-run overlays: ground with scale, sky, reference path, the
flown trail (coloured by tracking error or speed), wind arrows and turbines.

World frame W is ENU, z up (DESIGN.md section 3), which is viser's default up axis.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
import viser

from web import turbines

GROUND_SIZE_M = 400.0
TRAIL_MAX_SEGMENTS = 1500
ERROR_FULL_SCALE_M = 0.5
SPEED_FULL_SCALE_MPS = 12.0
WIND_ARROW_SCALE_S = 1.0
"""Wind arrows are drawn as the displacement of the air in this many seconds, m."""
INITIAL_CAMERA_M = (-12.0, -38.0, 22.0)
INITIAL_LOOK_AT_M = (28.0, 0.0, 6.0)
"""Opening view: the paper's 60 m line and 10 m-radius circle from the south-west."""


def sky_image(h: int = 64) -> np.ndarray:
    """A vertical sky gradient (horizon pale, zenith blue) as an (h, 2, 3) uint8 image."""
    top, bottom = np.array([110, 160, 225]), np.array([225, 235, 245])
    s = np.linspace(0.0, 1.0, h)[:, None]
    col = (top * (1 - s) + bottom * s).astype(np.uint8)
    return np.repeat(col[:, None, :], 2, axis=1)


def colormap(x: np.ndarray) -> np.ndarray:
    """Green (0) -> yellow (0.5) -> red (1) for ``x`` in [0, 1]; uint8 (n, 3)."""
    x = np.clip(np.nan_to_num(np.asarray(x, dtype=float)), 0.0, 1.0)
    r = np.clip(2.0 * x, 0.0, 1.0)
    g = np.clip(2.0 * (1.0 - x), 0.0, 1.0)
    return (np.stack([r, g, 0.15 * np.ones_like(x)], 1) * 255).astype(np.uint8)


class World:
    """Ground, sky, scale marks and the overlays of the displayed run."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        sc = server.scene
        sc.set_up_direction("+z")
        sc.set_background_image(sky_image())
        sc.add_grid(
            "/ground", GROUND_SIZE_M, GROUND_SIZE_M, cell_size=1.0, section_size=10.0,
            plane_color=(120, 160, 100), plane_opacity=0.35, cell_color=(150, 180, 140),
            section_color=(90, 120, 80), fade_distance=600.0,
        )  # fmt: skip
        sc.add_frame("/world_axes", axes_length=2.0, axes_radius=0.05)
        server.initial_camera.position = INITIAL_CAMERA_M
        server.initial_camera.look_at = INITIAL_LOOK_AT_M
        for d in (10, 50, 100):
            sc.add_label(f"/scale/{d}m", f"{d} m", position=(float(d), -1.5, 0.05))
            sc.add_line_segments(
                f"/scale/{d}m_tick", np.array([[[d, -1, 0.02], [d, 1, 0.02]]], dtype=np.float32),
                (40, 40, 40), thickness=0.15,
            )  # fmt: skip
        self.reference: Any = None
        self.trail: Any = None
        self.wind: Any = None
        self.footprint: Any = None
        self.n_turbines = 0

    # ------------------------------------------------------------------ overlays
    def set_reference(self, p_W_m: np.ndarray | None) -> None:
        """Draw the reference path (decimated polyline), or remove it."""
        if self.reference is not None:
            self.reference.remove()
            self.reference = None
        if p_W_m is None or len(p_W_m) < 2:
            return
        p = np.asarray(p_W_m, dtype=np.float32)
        idx = np.unique(np.linspace(0, len(p) - 1, min(len(p), 800)).round().astype(int))
        p = p[idx]
        seg = np.stack([p[:-1], p[1:]], axis=1)
        self.reference = self.server.scene.add_line_segments(
            "/reference", seg, (40, 90, 255), thickness=0.08
        )

    def set_trail(
        self, hist: np.ndarray, color_by: Literal["tracking error", "speed"] = "tracking error"
    ) -> None:
        """Draw the flown trail from a :class:`~web.history.RunHistory` array."""
        if len(hist) < 2:
            if self.trail is not None:
                self.trail.remove()
                self.trail = None
            return
        if len(hist) > TRAIL_MAX_SEGMENTS + 1:
            idx = np.linspace(0, len(hist) - 1, TRAIL_MAX_SEGMENTS + 1).round().astype(int)
            hist = hist[idx]
        p = hist[:, 1:4].astype(np.float32)
        if color_by == "speed":
            c = colormap(hist[:-1, 4] / SPEED_FULL_SCALE_MPS)
        else:
            c = colormap(hist[:-1, 6] / ERROR_FULL_SCALE_M)
        seg = np.stack([p[:-1], p[1:]], axis=1)
        cols = np.stack([c, c], axis=1)
        if self.trail is not None and len(self.trail.points) == len(seg):
            self.trail.points = seg
            self.trail.colors = cols
        else:
            if self.trail is not None:
                self.trail.remove()
            self.trail = self.server.scene.add_line_segments(
                "/trail", seg, cols, thickness=0.12
            )

    def set_wind(
        self, p_W_m: Any, current_W_mps: np.ndarray | None, mean_W_mps: np.ndarray | None
    ) -> None:
        """Arrows at the vehicle: mean wind (blue) and the current wind with gust (red)."""
        pts, cols = [], []
        base = np.asarray(p_W_m, dtype=float) + np.array([0.0, 0.0, 3.0])
        for v, c in ((mean_W_mps, (50, 90, 230)), (current_W_mps, (230, 60, 40))):
            if v is not None and np.all(np.isfinite(v)) and np.linalg.norm(v) > 1e-3:
                pts.append([base, base + WIND_ARROW_SCALE_S * np.asarray(v, dtype=float)])
                cols.append(c)
        if not pts:
            if self.wind is not None:
                self.wind.visible = False
            return
        arr = np.asarray(pts, dtype=np.float32)
        col = np.asarray(cols, dtype=np.uint8)
        if self.wind is not None and len(self.wind.points) == len(arr):
            self.wind.points = arr
            self.wind.colors = col
            self.wind.visible = True
            return
        if self.wind is not None:
            self.wind.remove()
        self.wind = self.server.scene.add_arrows(
            "/wind", arr, col, shaft_radius=0.08, head_radius=0.25, head_length=0.5
        )

    def set_mission(self, mission: Mapping[str, Any] | None) -> None:
        """Turbines and the farm of a turbine-inspection mission (from sim.turbine)."""
        self.n_turbines = turbines.draw(self.server, mission)
