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
``a + g e_z``) tilts at most ``theta_max``:

    |a_h| <= (a_z + g) tan(theta_max),
    theta_max = max(hover_tilt_max_deg, theta_trim(|w_hat_h|) + hover_tilt_margin_deg),

with ``theta_trim`` the steady-hover tilt in the estimated wind (outer allocation (42) of
the model, tabulated by ``hover_trim_tilt_table``): a fixed 35 deg held the take-offs of
`light` but blew the vehicle 17 m off its landing point in 9 m/s of `moderate` wind, where
holding station needs 74 deg (the ring flies in the wind as a wing).

Above ``hover_speed_mps`` of reference speed the wing carries the vehicle and the outer
allocation (42) sets the attitude; nothing is limited there.

``bounded_tilt_error``: the same take-off flips showed the tilt law (48) commanding 3-15 N m
(the rotors give about 2 N m): a bang-bang torque with the motor lag overshoots. The tilt
error's vector part is bounded to ``sin(attitude_error_max_deg / 2)``, so a large command
is approached at ``k_tilt sin(.)/K_D`` rad/s, the P-limited cascade of PX4's attitude
controller.
"""

from __future__ import annotations

import math

import numpy as np

from sim.annular.allocation_outer import outer_allocation
from sim.jit import kernel

HOVER_TILT_STEP_MPS = 0.5
"""Wind step of the steady-hover tilt table (m/s)."""
HOVER_TILT_MAX_WIND_MPS = 30.0
"""Last wind of the table (m/s); stronger winds read its last entry."""


def hover_tilt_table_size() -> int:
    """Entries of :func:`hover_trim_tilt_table` (winds 0 .. ``HOVER_TILT_MAX_WIND_MPS``)."""
    return round(HOVER_TILT_MAX_WIND_MPS / HOVER_TILT_STEP_MPS) + 1


def hover_trim_tilt_table(M) -> np.ndarray:
    """Tilt (rad) of the steady hover in a horizontal wind ``w`` = 0, 0.5, ... 30 m/s.

    The outer allocation (42) of the model ``M`` with ``a = 0`` and the air velocity
    ``v_A = -w``: the thrust and wing force that hold the vehicle still. The ring flies in
    the wind as a wing: white, 4 m/s: 17 deg; 6 m/s: 44 deg; 8 m/s: 64 deg; 10 m/s: 83 deg.
    """
    n = hover_tilt_table_size()
    out = np.zeros(n)
    T0, a0 = -1.0, 0.0
    for i in range(n):
        w = i * HOVER_TILT_STEP_MPS
        T, k, a0, _res = outer_allocation(M, (0.0, 0.0, 0.0), (-w, 0.0, 0.0), T0, a0, 50, 1e-9)
        T0 = T
        out[i] = math.acos(max(-1.0, min(1.0, k[2])))
    return out


@kernel
def hover_trim_tilt_rad(M, wind_h_mps: float) -> float:
    """Steady-hover tilt (rad) in a horizontal wind (m/s), from ``M.hov_tilt_tab``."""
    tab = M.hov_tilt_tab
    x = wind_h_mps / HOVER_TILT_STEP_MPS
    i = int(x)
    if i >= tab.shape[0] - 1:
        return tab[tab.shape[0] - 1]
    f = x - i
    return (1.0 - f) * tab[i] + f * tab[i + 1]


@kernel
def bounded_tilt_error(p, p_max: float):
    """The tilt error quaternion ``p`` of (A12) with its vector part at most ``p_max`` long.

    ``k_tilt |p|`` is the tilt torque of (48); bounded, a large tilt command is approached
    at the rate ``k_tilt p_max / K_D`` (rad/s) instead of a bang-bang torque far beyond the
    rotors' authority (the saturated loop overshoots and tumbles). Small errors are
    unchanged. Returns the (w, x, y, z) quaternion with the scaled vector part (not unit).
    """
    n = math.sqrt(p[1] * p[1] + p[2] * p[2] + p[3] * p[3])
    if n <= p_max:
        return p
    s = p_max / n
    return (p[0], p[1] * s, p[2] * s, p[3] * s)


@kernel
def landing_vertical_reference(
    M, G, z_m: float, ref_z_m: float, ref_vz_mps: float, wind_h_mps: float
) -> tuple[float, float]:
    """Gust-aware landing: the vertical reference (m, m/s) the position PID (36) tracks.

    Below ``G.land_hold_h`` the descent waits while the estimated wind needs a steady-hover
    tilt above ``G.land_tilt`` (a touch-down tilted beyond 45 deg is a crash): the reference
    is held at that height. Then, and whenever the vehicle is above a reference that went
    on without it, the height error is bounded below by ``-G.land_ez_min`` so the vehicle
    catches up at about ``|v_ref| + k_p / k_d * land_ez_min`` (m/s), never in free fall.
    """
    rz, rvz = ref_z_m, ref_vz_mps
    if z_m < G.land_hold_h + 0.3 and hover_trim_tilt_rad(M, wind_h_mps) > G.land_tilt:
        if rz < G.land_hold_h:
            rz = G.land_hold_h
            rvz = 0.0
    if rz - z_m < -G.land_ez_min:
        rz = z_m - G.land_ez_min
    return rz, rvz


LANDING_MAX_HORIZONTAL_ERROR_M = 0.3
"""Landing, below ``landing_hold_height_m`` + 0.3 m: the horizontal position error the
PID (36) sees is at most this (m), so the vehicle closes a large error at about
``k_p / k_d`` times it (0.6 m/s) instead of chasing it at touch-down."""


@kernel
def landing_horizontal_reference(
    G, x_m: float, y_m: float, z_m: float, ref_x_m: float, ref_y_m: float
) -> tuple[float, float]:
    """Gust-aware landing: the horizontal reference (m, W) of the last metres of descent.

    Below ``G.land_hold_h + 0.3`` m the horizontal error is bounded to
    ``LANDING_MAX_HORIZONTAL_ERROR_M`` (the reference is moved toward the vehicle along the
    error): a vehicle a gust left metres from its pad lands where it is, slowly moving
    toward the pad, rather than sweeping in at the 35 deg hover tilt. `moderate` seed 91:
    2.8 m off the pad when the gust ended, it descended at 1.2 m/s while the PID pulled it
    across at 3 m/s; touch-down at 3.2 m/s (a hard impact: the ring hits the ground with
    the whole velocity, sqrt(1.2^2 + 3^2))."""
    ex = ref_x_m - x_m
    ey = ref_y_m - y_m
    e = math.hypot(ex, ey)
    if z_m < G.land_hold_h + 0.3 and e > LANDING_MAX_HORIZONTAL_ERROR_M:
        s = LANDING_MAX_HORIZONTAL_ERROR_M / e
        return x_m + ex * s, y_m + ey * s
    return ref_x_m, ref_y_m


@kernel
def landing_descent_floor(G, az: float, vz_mps: float) -> float:
    """Landing: the commanded vertical acceleration (m/s^2) raised so the descent stays
    below ``G.land_v_max`` (m/s); the position integral of a vehicle that lagged above its
    reference otherwise drives it down at 2.5 m/s (`moderate` seed 16: a hard impact)."""
    floor = G.k_pd * (-G.land_v_max - vz_mps)
    return max(az, floor) if vz_mps < -G.land_v_max else az


@kernel
def hover_accel_limits(
    M, G, ax: float, ay: float, az: float, speed_ref_mps: float, wind_h_mps: float
) -> tuple[float, float, float]:
    """Limit the commanded acceleration (m/s^2, W) in hover: vertical first, tilt bounded.

    Parameters
    ----------
    M : packed model (gravity, the steady-hover tilt table).
    G : packed gains (``hov_v`` m/s, ``hov_az_min`` m/s^2, ``hov_tilt_max`` rad).
    ax, ay, az : commanded acceleration of (36) plus the reference's (m/s^2).
    speed_ref_mps : reference speed (m/s); at or above ``G.hov_v`` nothing is changed.
    wind_h_mps : estimated horizontal wind (m/s, the wind observer's): the tilt bound is
        the larger of ``hov_tilt_max`` and the steady-hover tilt in that wind plus
        ``hov_tilt_margin`` (never above 85 deg).

    Returns
    -------
    The limited (ax, ay, az) (m/s^2).
    """
    if speed_ref_mps >= G.hov_v:
        return ax, ay, az
    if az < G.hov_az_min:
        az = G.hov_az_min
    tilt_max = max(G.hov_tilt_max, hover_trim_tilt_rad(M, wind_h_mps) + G.hov_tilt_margin)
    tilt_max = min(tilt_max, 1.48)
    ah = math.sqrt(ax * ax + ay * ay)
    ah_max = (az + M.g) * math.tan(tilt_max)
    if ah > ah_max:
        s = ah_max / ah
        ax *= s
        ay *= s
    return ax, ay, az


@kernel
def vertical_first_clamp(
    ax: float, ay: float, az: float, a_max: float
) -> tuple[float, float, float]:
    """Clamp the feedback acceleration (m/s^2) of (36) to the norm ``a_max``, the vertical
    component first: ``|a_z| <= a_max``, then the horizontal part scaled into what is left,
    ``|a_h| <= sqrt(a_max^2 - a_z^2)``. A clamp of the whole vector scales the vertical
    correction down with a large horizontal error: `moderate` seed 95 drifted 4 m in its
    take-off and the climb it needed in a 3 m/s downdraft was cut from 6 to 1.3 m/s^2."""
    if az > a_max:
        az = a_max
    elif az < -a_max:
        az = -a_max
    ah = math.sqrt(ax * ax + ay * ay)
    ah_max = math.sqrt(max(a_max * a_max - az * az, 0.0))
    if ah > ah_max:
        s = ah_max / ah
        ax *= s
        ay *= s
    return ax, ay, az


TAKEOFF_GROUND_MARGIN_M = 0.05
"""Take-off: the wing's lowest point stays at least this far above the ground (m)."""
TAKEOFF_CLIMB_ACCEL_G = 0.3
"""Take-off: while the ground-clearance tilt bound cuts the command, the commanded vertical
acceleration is at least this many g (climb out of the ground layer)."""
TAKEOFF_MIN_CLIMB_MPS = 1.0
"""Take-off: while the ground-clearance bound cuts the command, the vertical acceleration
is also at least ``k_d (TAKEOFF_MIN_CLIMB_MPS - v_z)``: feedback on the climb rate, so a
downdraft (less rotor thrust for the same speed, a 3 m/s one about a third less) is met by
more thrust instead of leaving the vehicle skimming the ground (`moderate` seed 95)."""
TAKEOFF_MIN_TILT_RAD = math.radians(3.0)
"""Take-off: the ground-clearance tilt bound never goes below this (rad), so the small
corrections of a calm take-off are not cut."""


GROUND_CLEARANCE_GRID_DEG = 86
"""Tilts of the ground-clearance search: 0, 1, ... 85 deg."""


def ground_clearance_low_table(contact_pts_B_m: np.ndarray) -> np.ndarray:
    """Lowest contact point relative to the c.o.m. (m) at each tilt of the 1 deg grid.

    Entry ``k`` is ``min_j (r_z,j cos(theta_k) - rho_j sin(theta_k))`` over the wing contact
    points ``r_B`` (radial distance ``rho``, axial offset ``r_z``), tilted by
    ``theta_k = k deg`` about the worst horizontal axis. Depends only on the geometry, so it
    is computed once when the model is packed (:func:`sim.annular.model.pack`) instead of
    at every take-off control period (16 points x 86 tilts was 40 % of the twin
    controller's cost per period).
    """
    out = np.empty(GROUND_CLEARANCE_GRID_DEG)
    for k in range(GROUND_CLEARANCE_GRID_DEG):
        th = math.radians(float(k))
        c = math.cos(th)
        s = math.sin(th)
        low = 1e9
        for j in range(contact_pts_B_m.shape[0]):
            rho = math.hypot(contact_pts_B_m[j, 0], contact_pts_B_m[j, 1])
            zj = contact_pts_B_m[j, 2] * c - rho * s
            if zj < low:
                low = zj
        out[k] = low
    return out


@kernel
def ground_clearance_tilt_rad(M, z_m: float) -> float:
    """Largest tilt (rad) at which every wing contact point of ``M.contact_pts`` stays
    ``TAKEOFF_GROUND_MARGIN_M`` above flat ground with the c.o.m. at height ``z_m`` (m).

    A point ``r_B`` at radial distance ``rho`` and axial offset ``r_z`` is, tilted by
    ``theta`` about the worst horizontal axis, at ``z + r_z cos(theta) - rho sin(theta)``;
    the bound is searched on a 1 deg grid from 0 to 85 deg (at least
    ``TAKEOFF_MIN_TILT_RAD``), the lowest point per tilt read from ``M.clear_low_tab``
    (:func:`ground_clearance_low_table`). Found on `moderate` seeds 34, 50, 99: a take-off
    in 7-9 m/s of wind tilted 35 deg at 0.3 m height and touched the ground with the ring
    (hard impact).
    """
    best = TAKEOFF_MIN_TILT_RAD
    tab = M.clear_low_tab
    for k in range(tab.shape[0]):
        if z_m + tab[k] < TAKEOFF_GROUND_MARGIN_M:
            break
        best = max(best, math.radians(float(k)))
    return best


GROUND_TILT_LEAD_S = 0.15
"""Near the ground the commanded tilt is bounded by the clearance at the height the
vehicle will have this long ahead (s) at its current descent rate: the attitude loop turns
at most ``k_tilt sin(10 deg) / K_D`` = 3.8 rad/s (``bounded_tilt_error``), so an 85 deg
command takes about 0.4 s to come back to level."""


@kernel
def tilt_bounded_axis(k_W, th_max_rad: float):
    """The thrust axis ``k_W`` (unit, W) tilted at most ``th_max_rad`` from vertical, its
    azimuth kept (unchanged when it is within the bound)."""
    kz = min(max(k_W[2], -1.0), 1.0)
    if math.acos(kz) <= th_max_rad:
        return k_W
    h = math.hypot(k_W[0], k_W[1])
    if h < 1e-12:
        return k_W
    s = math.sin(th_max_rad) / h
    return (k_W[0] * s, k_W[1] * s, math.cos(th_max_rad))


@kernel
def ground_clearance_attitude(M, z_m: float, vz_mps: float, k_W):
    """Take-off: the commanded thrust axis ``k_W`` (unit, W) tilted at most the
    ground-clearance bound (:func:`ground_clearance_tilt_rad`) at the height
    ``z_m + min(vz_mps, 0) * GROUND_TILT_LEAD_S`` (m). :func:`takeoff_tilt_limit` acts on
    the acceleration; with the wing in the estimated wind in the outer allocation (42) the
    attitude that delivers it can tilt more. (Tried in the landing too: in the last 0.5 m
    the level ring then drifted with the wind and 6 of 200 `moderate` seeds touched down
    faster than 2.5 m/s; the landing bounds the tilt by :func:`landing_tilt_bound`.)"""
    th_max = ground_clearance_tilt_rad(M, z_m + min(vz_mps, 0.0) * GROUND_TILT_LEAD_S)
    return tilt_bounded_axis(k_W, th_max)


@kernel
def landing_tilt_bound(M, G, z_m: float, wind_h_mps: float, k_W):
    """Landing, below ``G.land_hold_h + 0.3`` m: the commanded thrust axis ``k_W`` (unit,
    W) tilted at most the hover bound of :func:`hover_accel_limits` in the estimated wind
    (``max(hov_tilt_max, theta_trim + hov_tilt_margin)``). The hover bound acts on the
    acceleration; the wing in the estimated wind (outer allocation (42)) can tilt the
    attitude further: `moderate` seed 109, 3.5 m/s of estimated wind (bound 35 deg) and a
    2-3 m/s updraft, the command was 50-69 deg below 1 m and the ring touched down tilted
    51 deg."""
    if z_m >= G.land_hold_h + 0.3:
        return k_W
    th = max(G.hov_tilt_max, hover_trim_tilt_rad(M, wind_h_mps) + G.hov_tilt_margin)
    return tilt_bounded_axis(k_W, min(th, 1.48))


@kernel
def ground_layer_height_m(M) -> float:
    """Height (m) of the c.o.m. above which no tilt brings a wing contact point of
    ``M.contact_pts`` within ``TAKEOFF_GROUND_MARGIN_M`` of flat ground: the margin minus
    the lowest point over the 0-85 deg grid of ``M.clear_low_tab`` (white 0.41 m: the
    ring's lowest point, tilted 74 deg, is 0.36 m below the c.o.m.)."""
    return TAKEOFF_GROUND_MARGIN_M - float(np.min(M.clear_low_tab))


@kernel
def takeoff_vertical_reference(
    M, z_m: float, ref_z_m: float, ref_vz_mps: float
) -> tuple[float, float]:
    """Gust-aware take-off: the vertical reference (m, m/s) the position PID (36) tracks.

    The vehicle never descends toward the ground while it is in the ground layer
    (:func:`ground_layer_height_m`): one that the rotors' spin-up or the climb of
    :func:`takeoff_tilt_limit` lifted above its reference holds its height (``ref_z``
    raised to ``z``, the reference's climb rate not below 0) until the reference catches
    up. `moderate` seed 34 descended at 0.36 m/s from 0.3 m, tilted 35 deg, into the ground.
    Above the layer the floor stays at the layer's height, so the vehicle comes back to its
    reference there (continuous at the layer's top): held at its own height all the way
    up, a vehicle lifted 0.45 m early climbed the whole take-off 0.45 m above the reference
    (`paper-outdoor`, 0.37-0.42 m of RMS height error in the take-off, twice the paper
    cascade's whole-flight RMS).
    """
    floor = min(z_m, ground_layer_height_m(M))
    if ref_z_m < floor:
        return floor, max(ref_vz_mps, 0.0)
    return ref_z_m, ref_vz_mps


@kernel
def takeoff_tilt_limit(
    M, G, z_m: float, vz_mps: float, ax: float, ay: float, az: float
) -> tuple[float, float, float]:
    """Gust-aware take-off: climb clear of the ground before correcting sideways.

    The commanded horizontal acceleration (m/s^2, W) is scaled so that the thrust
    direction ``a + g e_z`` tilts at most :func:`ground_clearance_tilt_rad` at the height
    ``z_m``: the ring cannot touch the ground; the wind may blow the vehicle downwind until
    it is clear, and the position PID (36) brings it back from there. While that bound cuts
    the command, the vertical acceleration is at least ``TAKEOFF_CLIMB_ACCEL_G`` g, so the
    vehicle climbs out of the ground layer instead of skimming it (`moderate` seed 34,
    bounded alone: 3.3 m/s of drift at 0.12 m height in a 1.8 m/s downdraft, the trailing
    edge hit the ground), and at least ``G.k_pd (TAKEOFF_MIN_CLIMB_MPS - vz_mps)`` (at most
    ``G.a_fb_max``): the thrust lost in a downdraft is made up by feedback on the climb rate
    (`moderate` seed 95: a 0.3 g command in a 2-3.6 m/s downdraft kept the vehicle at
    0.12 m while it drifted at 5.6 m/s, and its trailing edge struck the ground at 1.5 s).
    ``vz_mps``: the vertical velocity (m/s, W). Returns the limited (ax, ay, az).
    """
    tilt_max = ground_clearance_tilt_rad(M, z_m)
    ah = math.sqrt(ax * ax + ay * ay)
    ah_max = max(az + M.g, 0.0) * math.tan(tilt_max)
    if ah > ah_max:
        climb = min(G.k_pd * (TAKEOFF_MIN_CLIMB_MPS - vz_mps), G.a_fb_max)
        az = max(az, TAKEOFF_CLIMB_ACCEL_G * M.g, climb)
        ah_max = (az + M.g) * math.tan(tilt_max)
        if ah > ah_max:
            s = ah_max / ah
            ax *= s
            ay *= s
    return ax, ay, az
