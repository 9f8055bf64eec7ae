"""Camera model and surface coverage along a flown trajectory.

The inspection camera sits on a stabilised gimbal on the body i axis of the annular wing:
in hover k_B is up, so the free twist psi aims it in azimuth and the gimbal in
elevation. Two gimbal models (:func:`optical_axis_W`):

- ``"pitch-roll"`` (default, the usual two/three-axis inspection gimbal): pitch and roll
  stabilised, the axis has the commanded elevation above the horizon and the azimuth of
  the body i axis' heading, ``a = (cos el cos psi_i, cos el sin psi_i, sin el)``;
- ``"pitch"``: one stabilised axis about j_B only (a body roll about i_B then swings
  an upward- or downward-looking camera sideways by about ``sin(el) x roll``).

A ``"pitch-roll"`` gimbal may also **pan** about the up axis by up to
:attr:`CameraModel.pan_max_rad` from the look axis' heading: then the azimuth is the
plan's commanded one (:attr:`sim.turbine.planner.Activity.azimuth_rad`) clipped to that
range, and the body's heading is free for the airframe (the delta wing keeps its span
along the wind while it images). ``pan_max_rad = 0`` (the annular wing's camera) is the
fixed-azimuth case above; the ``"pitch"`` gimbal has no pan axis.

The elevation is commanded by the plan and the gimbal is assumed ideal; ``i_B, k_B``
come from the flown attitude. In gusty hover the annular wing tilts by 20-30 deg (the
ring wing catches the wind), so the pitch-only gimbal loses coverage on the steep looks.

A surface patch at ``p`` with outward normal ``n`` is *imaged* by a frame taken at ``c``
when all three hold:

- range: ``|p - c| <= range_m``;
- field of view: the angle between ``a`` and ``p - c`` is at most ``half_fov_rad`` (a
  circular cone; the default 22 deg is the cone inscribed in the 63.5 x 44 deg field of a
  35 mm lens on a full-frame inspection camera);
- incidence: the angle between ``n`` and ``c - p`` is at most ``incidence_max_rad``
  (60 deg: beyond it the image of the surface is too oblique to judge damage).

Occlusion by other parts is not modelled (documented limitation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from sim.turbine.geometry import FloatArray
from sim.turbine.surface import SurfacePatches


@dataclass(frozen=True)
class CameraModel:
    """Inspection camera (SI units)."""

    half_fov_rad: float = math.radians(22.0)
    """Half-angle of the circular field of view, rad."""
    range_m: float = 20.0
    """Largest distance at which a patch is resolved well enough, m (assumption)."""
    incidence_max_rad: float = math.radians(60.0)
    """Largest angle between the surface normal and the line of sight, rad."""
    gimbal: str = "pitch-roll"
    """Gimbal model, ``"pitch-roll"`` or ``"pitch"`` (:func:`optical_axis_W`)."""
    look_B: tuple[float, float, float] = (1.0, 0.0, 0.0)
    """Body axis whose heading aims the camera (the annular wing's i_B; the delta wing's
    belly, -z of its recorded FLU frame)."""
    up_B: tuple[float, float, float] = (0.0, 0.0, 1.0)
    """Body axis that points up in hover (the pitch-only gimbal turns about their cross
    product): the annular wing's k_B, the delta wing's nose x_B."""
    pan_max_rad: float = 0.0
    """Largest pan of a ``"pitch-roll"`` gimbal about the up axis away from the look axis'
    heading, rad (0: no pan axis; pi: pans all round)."""


def optical_axis_W(
    R_WB: FloatArray,
    elevation_rad: FloatArray,
    gimbal: str = "pitch-roll",
    look_B: tuple[float, float, float] = (1.0, 0.0, 0.0),
    up_B: tuple[float, float, float] = (0.0, 0.0, 1.0),
    azimuth_rad: FloatArray | None = None,
    pan_max_rad: float = 0.0,
) -> FloatArray:
    """Axis of the camera on a stabilised gimbal (module docstring), in W, shape (n, 3).

    ``"pitch-roll"``: ``(cos el cos psi_i, cos el sin psi_i, sin el)`` with ``psi_i`` the
    heading of the body i axis. ``"pitch"``:

    The gimbal turns the camera about the body j axis, so its axis is
    ``a = cos(g) i_B + sin(g) k_B``; it is stabilised: the gimbal angle g is chosen so
    that ``a`` has the commanded elevation above the horizon,
    ``i_z cos g + k_z sin g = sin(el)``, i.e. ``g = asin(sin(el) / A) - phi`` with
    ``A = hypot(i_z, k_z)``, ``phi = atan2(i_z, k_z)`` (clipped when unreachable). A body
    pitch in gusts is thus compensated; a roll about i_B only rotates the image about its
    axis; the azimuth follows the heading of the body i axis (the twist psi in hover).

    Parameters
    ----------
    R_WB : FloatArray
        Body-to-world rotations, shape (n, 3, 3).
    elevation_rad : FloatArray
        Commanded camera elevation above the horizon, rad, shape (n,).
    look_B, up_B : tuple of float
        :attr:`CameraModel.look_B` and :attr:`CameraModel.up_B` (defaults: the annular
        wing's i_B and k_B).
    azimuth_rad : FloatArray, optional
        Commanded azimuth (ENU heading), rad, shape (n,); NaN where none is commanded. Used
        by a ``"pitch-roll"`` gimbal with ``pan_max_rad > 0``: ``psi = psi_i +
        clip(wrap(azimuth - psi_i), -pan_max, pan_max)``.
    pan_max_rad : float
        :attr:`CameraModel.pan_max_rad`, rad.
    """
    el = np.asarray(elevation_rad, dtype=float)
    i_B = R_WB @ np.asarray(look_B, dtype=float)  # the look axis (i_B of the annular wing)
    k_B = R_WB @ np.asarray(up_B, dtype=float)
    if gimbal == "pitch-roll":
        head = np.arctan2(i_B[:, 1], i_B[:, 0])
        if azimuth_rad is not None and pan_max_rad > 0.0:
            az = np.asarray(azimuth_rad, dtype=float)
            pan = np.clip((az - head + math.pi) % (2 * math.pi) - math.pi, -pan_max_rad,
                          pan_max_rad)  # fmt: skip
            head = np.where(np.isfinite(az), head + pan, head)
        ce = np.cos(el)
        return np.stack([ce * np.cos(head), ce * np.sin(head), np.sin(el)], axis=1)
    if gimbal != "pitch":
        raise ValueError(f"unknown gimbal {gimbal!r} (expected 'pitch-roll' or 'pitch')")
    amp = np.hypot(i_B[:, 2], k_B[:, 2])
    phi = np.arctan2(i_B[:, 2], k_B[:, 2])
    g = np.arcsin(np.clip(np.sin(el) / np.maximum(amp, 1e-9), -1.0, 1.0)) - phi
    return np.asarray(np.cos(g)[:, None] * i_B + np.sin(g)[:, None] * k_B)


def imaged_mask(
    patches: SurfacePatches, c_W_m: FloatArray, a_W: FloatArray, camera: CameraModel
) -> NDArray[np.bool_]:
    """Which patches are imaged by at least one of the frames ``(c_W_m[f], a_W[f])``.

    Parameters
    ----------
    patches : SurfacePatches
        Surface samples.
    c_W_m : FloatArray
        Camera positions, m, shape (F, 3).
    a_W : FloatArray
        Unit optical axes, shape (F, 3).
    camera : CameraModel
        Limits.

    Returns
    -------
    NDArray[np.bool_]
        Mask of shape (len(patches),).
    """
    seen = np.zeros(len(patches), dtype=bool)
    if len(patches) == 0 or len(c_W_m) == 0:
        return seen
    tree = cKDTree(patches.p_W_m)
    cos_fov = math.cos(camera.half_fov_rad)
    cos_inc = math.cos(camera.incidence_max_rad)
    near = tree.query_ball_point(np.asarray(c_W_m), camera.range_m, workers=1)
    for f, idx in enumerate(near):
        if not idx:
            continue
        ii = np.asarray(idx)
        ray = patches.p_W_m[ii] - c_W_m[f]
        dist = np.linalg.norm(ray, axis=1)
        ok = dist > 1e-9
        u = ray / np.maximum(dist, 1e-9)[:, None]
        ok &= u @ a_W[f] >= cos_fov
        ok &= -np.sum(u * patches.n_W[ii], axis=1) >= cos_inc
        seen[ii[ok]] = True
    return seen


def area_fraction(
    patches: SurfacePatches, mask: NDArray[np.bool_], select: NDArray[np.bool_]
) -> float:
    """Area fraction of the ``select``-ed patches that ``mask`` marks, in [0, 1] (nan if none)."""
    total = float(patches.area_m2[select].sum())
    if total <= 0.0:
        return math.nan
    return float(patches.area_m2[select & mask].sum() / total)
