"""Trim and electrical power of the annular wing (Table 1 check).

Hover and steady level flight are solved on the *plant* model (wing (11)-(22) and the full
rotor maps (26)-(33), including the H-force and in-plane moments the controller neglects):
unknowns are the angle of attack, a small bank about the velocity and the rotor speeds,
equations are zero linear and angular acceleration with each motor at the voltage that
holds its speed, ``u = K_m Omega + R_m Q / K_m`` (steady (9)).

Electrical power per motor is ``u i`` with ``i = Q / K_m``; the battery supplies
``sum(u i) / eta``. The one efficiency ``eta`` is calibrated so that hover draws the
measured 116 W/kg of Table 1 (it absorbs the ESC, the propeller's losses and the scale of
the paper's rotor speed, see ``params.motor_constant_note``). The 10 m/s level-flight power
is then a prediction of the model, to compare with Table 1's 139 W/kg (white) and
100 W/kg (blue).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from sim.annular.dynamics import N_BASE, derivative
from sim.annular.model import pack
from sim.annular.rotor import rotor_loads_B
from sim.memo import memoized
from sim.rotations import quat_rotate_inv_t

if TYPE_CHECKING:
    from sim.annular.params import AnnularParams


@dataclass(frozen=True)
class Trim:
    """A steady flight condition of the plant."""

    speed_mps: float
    alpha_rad: float
    bank_rad: float
    omega_radps: np.ndarray
    motor_V: np.ndarray
    motor_A: np.ndarray
    power_W: float
    residual: float

    def specific_power_W_per_kg(self, mass_kg: float) -> float:
        return self.power_W / mass_kg


def _state(
    p: AnnularParams, speed: float, alpha: float, bank: float, omega: np.ndarray
) -> np.ndarray:
    """Flying along +x_W at ``speed`` with k_B at ``alpha`` above the velocity, banked."""
    # k_B = cos(a) e_x + sin(a) e_z, rotated by `bank` about the velocity (x) axis
    th = 0.5 * math.pi - alpha  # tilt of k from vertical, about +y
    q_tilt = np.array([math.cos(th / 2), 0.0, math.sin(th / 2), 0.0])
    q_bank = np.array([math.cos(bank / 2), math.sin(bank / 2), 0.0, 0.0])
    from sim.rotations import quat_mul

    q = quat_mul(q_bank, q_tilt)
    x = np.zeros(N_BASE + p.n_rotors)
    x[2] = 50.0
    x[3] = speed
    x[6:10] = q
    x[N_BASE:] = omega
    return x


def _holding_voltages(p: AnnularParams, M, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    q = tuple(x[6:10])
    v_air_B = quat_rotate_inv_t(q, (-x[3], -x[4], -x[5]))
    n = p.n_rotors
    u = np.empty(n)
    cur = np.empty(n)
    w = x[10:13]
    for i in range(n):
        r = M.rotor_pos[i]
        v_ap = np.asarray(v_air_B) - np.cross(w, r)
        _, _, _, Q = rotor_loads_B(M, (v_ap[0], v_ap[1], v_ap[2]), x[N_BASE + i], M.spin[i])
        cur[i] = Q / M.K_m
        u[i] = M.K_m * x[N_BASE + i] + M.R_m * cur[i]
    return u, cur


def solve_trim(p: AnnularParams, speed_mps: float) -> Trim:
    """Steady level flight at ``speed_mps`` (0 for hover) of the plant model.

    ``scipy.optimize`` is imported here: the annular wing's parameters call this only when
    their calibration is not in the memo directory, so a campaign worker does not import it
    (~0.4 s)."""
    from scipy.optimize import least_squares

    M = pack(p)
    n = p.n_rotors
    om_h = math.sqrt(p.mass_kg * p.g_mps2 / (n * p.rotor.c_PT_0 * M.k_rot * p.rotor_radius_m**2))
    zero = np.zeros(3)
    eta = np.zeros(3)
    dx = np.zeros(N_BASE + n)

    if speed_mps <= 0.0:

        def res_h(z: np.ndarray) -> np.ndarray:
            x = _state(p, 0.0, 0.5 * math.pi, 0.0, z)
            u, _ = _holding_voltages(p, M, x)
            derivative(M, x, u, zero, zero, eta, dx)
            return np.concatenate([dx[3:6], dx[10:13]])[[2, 3, 4, 5]]

        sol = least_squares(res_h, np.full(n, om_h), xtol=1e-14, ftol=1e-14, gtol=1e-14)
        alpha, bank, omega = 0.5 * math.pi, 0.0, sol.x
    else:

        def res_f(z: np.ndarray) -> np.ndarray:
            x = _state(p, speed_mps, z[0], z[1], z[2:])
            u, _ = _holding_voltages(p, M, x)
            derivative(M, x, u, zero, zero, eta, dx)
            return np.concatenate([dx[3:6], dx[10:13]])

        z0 = np.concatenate([[0.25, 0.0], np.full(n, 1.5 * om_h)])
        lo = np.concatenate([[0.0, -0.5], np.full(n, 0.0)])
        hi = np.concatenate([[0.5 * math.pi, 0.5], np.full(n, 2000.0)])
        sol = least_squares(res_f, z0, bounds=(lo, hi), xtol=1e-14, ftol=1e-14, gtol=1e-14)
        alpha, bank, omega = float(sol.x[0]), float(sol.x[1]), sol.x[2:]
    x = _state(p, speed_mps, alpha, bank, omega)
    u, cur = _holding_voltages(p, M, x)
    derivative(M, x, u, zero, zero, eta, dx)
    residual = float(np.linalg.norm(np.concatenate([dx[3:6], dx[10:13]])))
    power = float(np.sum(u * cur)) / p.esc_efficiency
    return Trim(speed_mps, alpha, bank, np.asarray(omega), u, cur, power, residual)


@memoized
def calibrate_efficiency(p: AnnularParams, hover_specific_power_W_per_kg: float) -> float:
    """The ``eta`` for which hover draws ``hover_specific_power_W_per_kg`` (Table 1: 116).

    Memoized (:mod:`sim.memo`): a hover trim, ~1 s, that every start of the annular wing's
    parameters would otherwise repeat."""
    t = solve_trim(replace(p, esc_efficiency=1.0), 0.0)
    return t.power_W / (hover_specific_power_W_per_kg * p.mass_kg)
