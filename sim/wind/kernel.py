"""Compiled wind look-up used inside the physics loop of every airframe.

The wind acting on a vehicle at physics step ``j`` and altitude ``z`` is the mean wind of
the altitude profile plus the pre-generated stochastic part (turbulence and discrete gusts):

    v_wind_W = U(z) d_W + seq[j, 0:3]        (m/s, ENU)
    w_wind_W = seq[j, 3:6]                    (rad/s: rotational turbulence p, q, r in W)

``mean`` is a float array (layout ``MEAN_*`` below); ``seq`` has shape (N, 6), one row per
physics step (a single row means "constant"). Everything random was drawn before the
flight from the scenario's seeded ``numpy.random.Generator``, so replays are bit-identical.

Profiles U(z): uniform; power law ``U_ref (z / z_ref)^alpha``; logarithmic
``U_ref ln(z / z0) / ln(z_ref / z0)``; both evaluated at ``max(z, z_min)``.
"""

from __future__ import annotations

import math

import numpy as np

from sim.jit import kernel

MEAN_SPEED = 0  # U_ref, m/s
MEAN_DIR_X = 1  # unit vector the air moves toward (ENU x)
MEAN_DIR_Y = 2  # (ENU y)
MEAN_Z_REF = 3  # reference height of U_ref, m
MEAN_PROFILE = 4  # 0 uniform, 1 power law, 2 logarithmic
MEAN_ALPHA = 5  # power-law exponent
MEAN_Z0 = 6  # roughness length, m
MEAN_Z_MIN = 7  # profile floor, m
N_MEAN = 8

PROFILE_UNIFORM = 0
PROFILE_POWER = 1
PROFILE_LOG = 2


def calm_mean() -> np.ndarray:
    """Mean-wind parameters of still air."""
    m = np.zeros(N_MEAN)
    m[MEAN_DIR_X] = 1.0
    m[MEAN_Z_REF] = 10.0
    m[MEAN_Z0] = 0.03
    m[MEAN_Z_MIN] = 0.5
    return m


def constant_wind(v_W_mps: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """(mean, seq) for a constant, uniform wind vector (horizontal part as the mean)."""
    m = calm_mean()
    vh = math.hypot(v_W_mps[0], v_W_mps[1])
    m[MEAN_SPEED] = vh
    if vh > 0.0:
        m[MEAN_DIR_X] = v_W_mps[0] / vh
        m[MEAN_DIR_Y] = v_W_mps[1] / vh
    seq = np.zeros((1, 6))
    seq[0, 2] = v_W_mps[2]
    return m, seq


@kernel
def mean_speed_at(mean, z: float) -> float:
    """U(z) of the profile, m/s."""
    prof = int(mean[MEAN_PROFILE])
    if prof == PROFILE_UNIFORM:
        return mean[MEAN_SPEED]
    zz = max(z, mean[MEAN_Z_MIN])
    if prof == PROFILE_POWER:
        return mean[MEAN_SPEED] * (zz / mean[MEAN_Z_REF]) ** mean[MEAN_ALPHA]
    z0 = mean[MEAN_Z0]
    return mean[MEAN_SPEED] * math.log(zz / z0) / math.log(mean[MEAN_Z_REF] / z0)


@kernel
def wind_at(mean, seq, j: int, z: float):
    """Wind velocity (m/s) and rotation (rad/s) in W at physics step ``j``, altitude ``z``."""
    n = seq.shape[0]
    i = j if j < n else n - 1
    U = mean_speed_at(mean, z)
    v = (U * mean[MEAN_DIR_X] + seq[i, 0], U * mean[MEAN_DIR_Y] + seq[i, 1], seq[i, 2])
    w = (seq[i, 3], seq[i, 4], seq[i, 5])
    return v, w
