"""Hover heading into the wind: turn a hover plan so the wind meets the wing edge-on.

Why (measured with the listing-A.2 loads, docs/delta-model.md "Wind"): nose up, a wind
normal to the wing sees alpha = +-90 deg and the linear pitching moment
``C_m_alpha alpha q S c`` (-0.89 q S c) grows with the square of the wind speed, while the
elevons' authority in hover comes from the slipstream alone (2.56): at the hover thrust both
elevons at their 30 deg limit balance a normal wind of about 3.5 m/s only. Edge-on (wind
along the span y_B) the loads are the small lateral derivatives of Table 2.1 and the hover
holds 6 m/s of constant wind with 2.5 deg of elevon.

In hover the vertical-Euler angle phi of (3.52) is the rotation about the (vertical) nose
axis, i.e. the heading of the wing. Rotating a hover plan's attitude about the world down
axis by ``d`` keeps the feedforward exact when the reference has no horizontal motion:
gravity and the thrust axis are invariant, the inputs and body rates do not change, and
the flat output becomes ``phi - d`` (``R_z(d) R_y(pi/2) = R_y(pi/2) R_x(-d)``). ``d`` is
chosen from the **mean** wind of the scenario (known before the flight, like a forecast):
the wing normal z_B = (cos phi, -sin phi, 0) in NED is put perpendicular to the wind at
the middle of the planned phi sweep, ``d = a_w + pi/2 + phi_mid + k pi`` with ``a_w`` the
wind's azimuth (from north toward east), the ``k`` giving the smallest ``abs(d)``.

This is the plan-time turn on the forecast mean; the hover-mode line's turn in flight, on
the air the vehicle meets, is :func:`sim.delta.closed_loop.weathervane`.
"""

from __future__ import annotations

import math

import numpy as np

from sim.delta import closed_loop as cl
from sim.delta.mrp import mrp_from_dcm
from sim.delta.plan import DeltaPlan
from sim.grid import wrap_from
from sim.wind.kernel import MEAN_DIR_X, MEAN_DIR_Y, MEAN_SPEED

HOVER_KINDS = ("hover", "hover_climb", "hover_roll")
"""Plan kinds built by :func:`sim.delta.plan.hover_plan` (pure vertical references)."""

STILL_REFERENCE_M = 1e-9
"""A reference with more horizontal displacement (m) or speed (m/s) is not rotated."""


def heading_offset_rad(wind_mean: np.ndarray, phi_mid_rad: float) -> float:
    """Rotation ``d`` (rad, about world down) putting the wing edge-on to the mean wind.

    Parameters
    ----------
    wind_mean : array
        Mean-wind parameters (layout ``MEAN_*`` of :mod:`sim.wind.kernel`, ENU direction).
    phi_mid_rad : float
        Middle of the planned vertical-Euler phi sweep, rad.

    Returns
    -------
    float
        ``d`` in [-pi/2, pi/2); 0 in still air. A wind that puts ``d`` on the fold at
        +-pi/2 (both turns equally near, e.g. a wind along north with ``phi_mid = 0``) gives
        -pi/2 whatever the last bit of ``atan2`` (:func:`sim.grid.wrap_from`).
    """
    if float(wind_mean[MEAN_SPEED]) <= 0.0:
        return 0.0
    a_w = math.atan2(float(wind_mean[MEAN_DIR_X]), float(wind_mean[MEAN_DIR_Y]))  # E, N
    d = a_w + math.pi / 2 + phi_mid_rad
    return wrap_from(d, -math.pi / 2, math.pi)


def weathervane_hover(plan: DeltaPlan, wind_mean: np.ndarray) -> float:
    """Rotate a hover plan (in place) edge-on to the mean wind; returns ``d`` (rad).

    Plans that are not hover plans, or whose reference moves horizontally, are left alone
    (returns 0). The rotation is recorded in ``plan.info["weathervane_deg"]``; the
    ``roll_ref_rad`` target (the scenario's metric) becomes ``phi - d``.
    """
    if plan.kind not in HOVER_KINDS:
        return 0.0
    P, V = plan.ref[:, cl.R_P : cl.R_P + 2], plan.ref[:, cl.R_V : cl.R_V + 2]
    if np.abs(P).max() > STILL_REFERENCE_M or np.abs(V).max() > STILL_REFERENCE_M:
        return 0.0
    roll = plan.targets.get("roll_ref_rad")
    phi_mid = 0.0 if roll is None else 0.5 * (float(roll.min()) + float(roll.max()))
    d = heading_offset_rad(wind_mean, phi_mid)
    plan.info["weathervane_deg"] = math.degrees(d)
    if d == 0.0:
        return 0.0
    c, s = math.cos(d), math.sin(d)
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    n = plan.ref.shape[0]
    R_bo = plan.ref[:, cl.R_RBO : cl.R_RBO + 9].reshape(n, 3, 3)
    plan.ref[:, cl.R_RBO : cl.R_RBO + 9] = np.einsum("ij,njk->nik", Rz, R_bo).reshape(n, 9)
    plan.x0[6:9] = mrp_from_dcm(plan.ref[0, cl.R_RBO : cl.R_RBO + 9].reshape(3, 3).T)
    if roll is not None:
        plan.targets["roll_ref_rad"] = roll - d
    return d
