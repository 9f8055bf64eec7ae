"""Camera modes of the console: chase, top, free and "follow the reference".

Each mode maps the displayed vehicle's position (and velocity or reference point) to a
camera position and a look-at point; ``free`` leaves the user's orbit camera alone.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

MODES = ("chase", "top", "free", "follow reference")
DEFAULT_MODE = "chase"
CHASE_BACK_M = 10.0
CHASE_UP_M = 4.0
TOP_HEIGHT_M = 45.0
TURBINE_ZOOM_OUT = 8.0


def camera_pose(
    mode: str, snap: Mapping[str, Any], zoom_out: float = 1.0
) -> tuple[np.ndarray, np.ndarray] | None:
    """``(position, look_at)`` of the camera in W for ``mode``, or ``None`` (free/unknown).

    ``zoom_out`` scales the chase and top distances (the console uses
    :data:`TURBINE_ZOOM_OUT` when a wind farm is drawn, so the turbine stays in view).
    """
    p = snap.get("p_W_m")
    if mode == "free" or p is None or None in p:
        return None
    p = np.asarray(p, dtype=float)
    if mode == "top":
        return p + np.array([0.0, -0.5, TOP_HEIGHT_M * zoom_out]), p
    target = p
    if mode == "follow reference":
        r = snap.get("p_ref_W_m")
        if r is not None and None not in r:
            target = np.asarray(r, dtype=float)
        v = snap.get("v_ref_W_mps") or snap.get("v_W_mps")
    else:
        v = snap.get("v_W_mps")
    d = np.zeros(2) if v is None or None in v else np.asarray(v[:2], dtype=float)
    n = float(np.linalg.norm(d))
    back = d / n if n > 0.5 else np.array([0.0, 1.0])
    d_back = CHASE_BACK_M * zoom_out
    cam = target + np.array([-d_back * back[0], -d_back * back[1], CHASE_UP_M * zoom_out])
    return cam, target
