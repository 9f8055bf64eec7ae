"""The twin's default controller additions to seed 000's cascade (not in the paper).

Diagnosis (docs/annular-model.md, "Flying in turbulence"): in `light` turbulence the white
vehicle flipped at take-off. A crosswind on the ground tips the ring on its trailing edge;
the torque-priority desaturation of Algorithm 1 then raises the collective thrust, the
vehicle climbs away from its reference, the position PID (36) asks for the largest descent
it may (``a_z = -0.8 g``), and the direction of ``a + g e_z`` - whose vertical part is now
only 0.2 g - is dominated by centimetre-level horizontal corrections: the commanded tilt
went to 40-80 deg within 0.3 s and the saturated attitude loop tumbled the vehicle.

``hover_accel_limits`` gives the vertical channel priority at low reference speed, as a
multicopter's position controller does (PX4 ``MPC_TILTMAX_AIR``): ``a_z + g`` is at least
``hover_min_vertical_fraction_g`` g, and the horizontal acceleration is scaled so that the
commanded thrust direction (the no-wing solution (61) of Sec. 3.3 points the thrust along
``a + g e_z``) tilts at most ``hover_tilt_max_deg``:

    |a_h| <= (a_z + g) tan(theta_max).

Above ``hover_speed_mps`` of reference speed the wing carries the vehicle and the outer
allocation (42) sets the attitude; nothing is limited there.
"""

from __future__ import annotations

import math

import numba as nb


@nb.njit(cache=True)
def hover_accel_limits(
    G, ax: float, ay: float, az: float, speed_ref_mps: float, g_mps2: float
) -> tuple[float, float, float]:
    """Limit the commanded acceleration (m/s^2, W) in hover: vertical first, tilt bounded.

    Parameters
    ----------
    G : packed gains (``hov_v`` m/s, ``hov_az_min`` m/s^2, ``hov_tan_tilt``).
    ax, ay, az : commanded acceleration of (36) plus the reference's (m/s^2).
    speed_ref_mps : reference speed (m/s); at or above ``G.hov_v`` nothing is changed.
    g_mps2 : gravity (m/s^2).

    Returns
    -------
    The limited (ax, ay, az) (m/s^2).
    """
    if speed_ref_mps >= G.hov_v:
        return ax, ay, az
    if az < G.hov_az_min:
        az = G.hov_az_min
    ah = math.sqrt(ax * ax + ay * ay)
    ah_max = (az + g_mps2) * G.hov_tan_tilt
    if ah > ah_max:
        s = ah_max / ah
        ax *= s
        ay *= s
    return ax, ay, az
