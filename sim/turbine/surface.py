"""Surface samples of the turbine structure: points, outward normals, areas and labels.

These patches serve two purposes: the camera-coverage measure (which fraction of the
blade and tower area was imaged) and the distance query to the blades
(:mod:`sim.turbine.clearance`). Blades are sampled on their elliptic sections
(:func:`sim.turbine.geometry.blade_sections`) every ``span_step_m`` along the span and
at ``n_around`` points around each section; the tower (a frustum, Jonkman 2009 Sec. 6)
every ``tower_step_m`` in height at ``n_around`` azimuths.

Every patch is tagged with its turbine index, part (``PART_TOWER`` or ``PART_BLADE``),
blade index (-1 for the tower) and surface (``SURF_LE``, ``SURF_TE``, ``SURF_PS``,
``SURF_SS`` by the quadrant its section normal points into; ``SURF_TOWER``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from sim.turbine.geometry import FloatArray, PlacedTurbine, blade_sections

PART_TOWER: Final = 0
PART_BLADE: Final = 1
SURF_LE: Final = 0
SURF_TE: Final = 1
SURF_PS: Final = 2
SURF_SS: Final = 3
SURF_TOWER: Final = 4
SURFACE_NAMES: Final = {
    SURF_LE: "leading_edge",
    SURF_TE: "trailing_edge",
    SURF_PS: "pressure_side",
    SURF_SS: "suction_side",
    SURF_TOWER: "tower",
}
"""Surface code -> name (also the mission file's ``surfaces`` vocabulary)."""


@dataclass(frozen=True, eq=False)
class SurfacePatches:
    """Surface samples (world frame W, SI units), ``n`` patches.

    Attributes
    ----------
    p_W_m : FloatArray
        Patch centres on the surface, m, shape (n, 3).
    n_W : FloatArray
        Outward unit normals, shape (n, 3).
    area_m2 : FloatArray
        Patch areas, m^2, shape (n,).
    turbine, part, blade, surface : NDArray[np.int16]
        Labels, shape (n,) (module docstring).
    spacing_m : float
        Covering radius: every surface point lies within this distance of a sample, m.
    """

    p_W_m: FloatArray
    n_W: FloatArray
    area_m2: FloatArray
    turbine: NDArray[np.int16]
    part: NDArray[np.int16]
    blade: NDArray[np.int16]
    surface: NDArray[np.int16]
    spacing_m: float

    def __len__(self) -> int:
        return int(self.area_m2.shape[0])

    @staticmethod
    def concatenate(items: list[SurfacePatches]) -> SurfacePatches:
        """All patches of ``items`` in one set (covering radius: the largest)."""

        def cat(name: str) -> Any:
            return np.concatenate([getattr(i, name) for i in items])

        return SurfacePatches(
            cat("p_W_m"),
            cat("n_W"),
            cat("area_m2"),
            cat("turbine"),
            cat("part"),
            cat("blade"),
            cat("surface"),
            max(i.spacing_m for i in items),
        )


def _labels(n: int, turbine: int, part: int, blade: int) -> tuple[NDArray[np.int16], ...]:
    return (
        np.full(n, turbine, dtype=np.int16),
        np.full(n, part, dtype=np.int16),
        np.full(n, blade, dtype=np.int16),
    )


def blade_patches(
    turbine: PlacedTurbine,
    blade: int,
    turbine_index: int = 0,
    span_step_m: float = 0.5,
    n_around: int = 36,
) -> SurfacePatches:
    """Surface samples of one blade from the hub surface to the tip.

    The section point at parameter theta is ``o + a cos(theta) c + b sin(theta) p`` with
    outward normal along ``cos(theta)/a c + sin(theta)/b p``; its surface is the quadrant
    of the normal measured from the chord (|angle| < 45 deg: LE, > 135 deg: TE, else PS
    for the pressure side ``p``, SS opposite).

    The split is by construction: the normal's angle is monotonic in theta and reaches
    45 deg at ``theta_1 = atan2(b, a)``, so each section's four surfaces are the theta arcs
    ``(-theta_1, theta_1)`` (LE), ``(theta_1, pi - theta_1)`` (PS),
    ``(pi - theta_1, pi + theta_1)`` (TE) and ``(pi + theta_1, 2 pi - theta_1)`` (SS), and
    each arc gets ``n_around / 4`` samples at the midpoints of equal sub-arcs. No sample lies
    on a boundary, whatever the CPU's last bit of ``arctan2``.
    """
    if n_around % 4 != 0 or n_around <= 0:
        raise ValueError(f"n_around: {n_around} must be a positive multiple of 4 (one arc each)")
    par = turbine.params
    n_st = max(2, math.ceil((par.rotor_radius_m - par.hub_radius_m) / span_step_m) + 1)
    r = np.linspace(par.hub_radius_m, par.rotor_radius_m, n_st)
    sec = blade_sections(turbine, blade, r)
    a = sec.semi_chord_m[:, None, None]
    b = sec.semi_thickness_m[:, None, None]
    th1 = np.arctan2(sec.semi_thickness_m, sec.semi_chord_m)  # (n_st,)
    lo = np.stack([-th1, th1, math.pi - th1, math.pi + th1], axis=1)  # (n_st, 4)
    hi = np.stack([th1, math.pi - th1, math.pi + th1, 2.0 * math.pi - th1], axis=1)
    n_q = n_around // 4
    frac = (np.arange(n_q) + 0.5) / n_q
    th = (lo[:, :, None] + (hi - lo)[:, :, None] * frac[None, None, :]).reshape(n_st, n_around)
    dth = np.repeat((hi - lo) / n_q, n_q, axis=1)  # (n_st, n_around) arc step, rad
    ct, st = np.cos(th)[..., None], np.sin(th)[..., None]
    c = sec.chord_W[:, None, :]
    pn = sec.normal_W[:, None, :]
    pts = sec.centre_W_m[:, None, :] + a * ct * c + b * st * pn
    nrm = ct / a * c + st / b * pn
    nrm /= np.linalg.norm(nrm, axis=2, keepdims=True)
    # patch area: local perimeter element x span step
    dl = np.sqrt((a * st) ** 2 + (b * ct) ** 2)[..., 0]
    dr = np.full(n_st, r[1] - r[0])
    dr[[0, -1]] *= 0.5
    area = (dl * dth) * dr[:, None]
    surf = np.broadcast_to(
        np.repeat(np.array([SURF_LE, SURF_PS, SURF_TE, SURF_SS], dtype=np.int16), n_q),
        area.shape,
    ).copy()
    n = area.size
    tb, pt, bl = _labels(n, turbine_index, PART_BLADE, blade)
    max_perim_step = float(np.max(dl * dth))
    spacing = 0.5 * math.hypot(max_perim_step, float(r[1] - r[0]))
    return SurfacePatches(
        pts.reshape(n, 3),
        nrm.reshape(n, 3),
        area.reshape(n),
        tb,
        pt,
        bl,
        surf.reshape(n),
        spacing,
    )


def tower_patches(
    turbine: PlacedTurbine, turbine_index: int = 0, step_m: float = 1.0, n_around: int = 48
) -> SurfacePatches:
    """Surface samples of the tower side (a frustum from the ground to the tower top)."""
    par = turbine.params
    h = par.tower_height_m
    n_z = max(2, math.ceil(h / step_m))
    z = (np.arange(n_z) + 0.5) * h / n_z
    r0, r1 = 0.5 * par.tower_base_diameter_m, 0.5 * par.tower_top_diameter_m
    rad = r0 + (r1 - r0) * z / h
    th = (np.arange(n_around) + 0.5) * 2.0 * math.pi / n_around
    slope = (r0 - r1) / h
    ct, st = np.cos(th), np.sin(th)
    base = np.asarray(turbine.base_W_m)
    pts = np.stack(
        [
            base[0] + rad[:, None] * ct[None, :],
            base[1] + rad[:, None] * st[None, :],
            np.broadcast_to(base[2] + z[:, None], (n_z, n_around)),
        ],
        axis=2,
    )
    nrm = np.stack(
        [np.broadcast_to(ct, (n_z, n_around)), np.broadcast_to(st, (n_z, n_around)),
         np.full((n_z, n_around), slope)],
        axis=2,
    )  # fmt: skip
    nrm /= np.linalg.norm(nrm, axis=2, keepdims=True)
    area = (rad[:, None] * 2.0 * math.pi / n_around) * (h / n_z) * np.ones((1, n_around))
    n = area.size
    tb, pt, bl = _labels(n, turbine_index, PART_TOWER, -1)
    spacing = 0.5 * math.hypot(2.0 * math.pi * r0 / n_around, h / n_z)
    return SurfacePatches(
        pts.reshape(n, 3),
        nrm.reshape(n, 3),
        area.reshape(n),
        tb,
        pt,
        bl,
        np.full(n, SURF_TOWER, dtype=np.int16),
        spacing,
    )


def turbine_patches(turbine: PlacedTurbine, turbine_index: int = 0) -> SurfacePatches:
    """Tower and every blade of one turbine."""
    items = [tower_patches(turbine, turbine_index)]
    items += [blade_patches(turbine, k, turbine_index) for k in range(turbine.params.n_blades)]
    return SurfacePatches.concatenate(items)
