"""Trim of the delta wing as a root solve of f(x, u) = xdot_trim (seed 001 Sec. 4.1).

- Hover (4.4)-(4.6): nose up, ``sigma = (0, tan(pi/4 / 2), 0)`` (R_o^b a 90 deg rotation
  about y_b), elevons zero, ``w = sqrt(m g / (rho S_prop C_prop)) / k_motor`` = 0.4986 with
  the listing's rho = 1.225 (0.4901 with the prose's 1.2682).
- Steady level flight at airspeed V (4.7)-(4.9), as listing A.3 l.62-66: y, z, v_y,
  sigma_1, sigma_3, p, q, r fixed at zero and every derivative fixed, ``xi' = (V, 0, 0)``.
  With wings level and symmetric inputs (``d_el = d_er = delta``, ``w_l = w_r = w``) the
  lateral equations hold identically and the longitudinal ones are three equations
  (v_x' = 0, v_z' = 0, q' = 0) in three unknowns (alpha, delta, w); pitch equals alpha
  (level flight), so sigma_2 = tan(alpha / 4). We solve them with Newton on the analytic
  model (scipy ``root``, tolerance 1e-14) and report the norm of the whole 12-component
  residual ``f(x, u) - xdot_trim``. Matlab's ``trim`` (SQP on the same cost) stops at its
  own tolerances; we do not force its numbers (see :data:`THESIS_TRIM`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import root

from sim.delta.model import Model, f, lift_coefficient, pack
from sim.delta.params import PROSE_G_MPS2, PROSE_RHO_KGPM3, DeltaParams

THESIS_TRIM: dict[float, dict[str, Any]] = {
    0.0: {"alpha_rad": None, "elevon_rad": 0.0, "prop_cmd": 0.4986, "source": "eq. (4.6)"},
    20.0: {"alpha_rad": 0.0254, "elevon_rad": -0.014, "prop_cmd": 0.6404,
           "source": "Sec. 4.2.1, eq. (4.23)"},
    25.0: {"alpha_rad": 0.0163, "elevon_rad": None, "prop_cmd": None, "source": "Sec. 4.2.1"},
}  # fmt: skip
"""Trim values printed in the thesis, by airspeed (m/s)."""


@dataclass(frozen=True)
class Trim:
    """A trim point: state x (12, thesis form), inputs u (4,), residual norm."""

    speed_mps: float
    x: np.ndarray
    u: np.ndarray
    residual: float
    alpha_rad: float

    def x_u_vector(self) -> np.ndarray:
        """(alpha, delta, w) of a symmetric trim."""
        return np.array([self.alpha_rad, self.u[0], self.u[2]])

    @property
    def elevon_rad(self) -> float:
        return float(self.u[0])

    @property
    def prop_cmd(self) -> float:
        return float(self.u[2])


CONTINUATION_FROM_MPS = 15.0
"""Below this speed the level trim is found by continuation from it."""


def hover_prop_cmd(p: DeltaParams, rho_kgpm3: float | None = None) -> float:
    """Hover propeller command (4.5), PWM."""
    rho = p.rho_kgpm3 if rho_kgpm3 is None else rho_kgpm3
    return math.sqrt(p.mass_kg * p.g_mps2 / (rho * p.S_prop_m2 * p.C_prop)) / p.k_motor_mps


def hover_state(altitude_m: float = 4.0, x_m: float = 0.0, y_m: float = 0.0) -> np.ndarray:
    """Hover state (4.4): NED position, nose up (sigma_2 = tan(pi/8) = 0.4142)."""
    x = np.zeros(12)
    x[0], x[1], x[2] = x_m, y_m, -altitude_m
    x[7] = math.tan(math.pi / 8.0)
    return x


def xdot_trim(speed_mps: float) -> np.ndarray:
    """Required derivative (4.9): xi' = (V, 0, 0), all else zero."""
    d = np.zeros(12)
    d[0] = speed_mps
    return d


def level_state(speed_mps: float, alpha_rad: float, altitude_m: float = 4.0) -> np.ndarray:
    """Level-flight state (4.7) heading north with pitch = alpha."""
    x = np.zeros(12)
    x[2] = -altitude_m
    x[3] = speed_mps * math.cos(alpha_rad)
    x[5] = speed_mps * math.sin(alpha_rad)
    x[7] = math.tan(alpha_rad / 4.0)  # MRP of a pitch rotation: tan(theta / 4)
    return x


def solve_hover(p: DeltaParams, altitude_m: float = 4.0) -> Trim:
    M = pack(p)
    w = hover_prop_cmd(p)
    x = hover_state(altitude_m)
    u = np.array([0.0, 0.0, w, w])
    res = float(np.linalg.norm(f(M, x, u) - xdot_trim(0.0)))
    return Trim(0.0, x, u, res, math.pi / 2.0)


def _longitudinal(M: Model, V: float, z: np.ndarray, h: float) -> np.ndarray:
    alpha, delta, w = z
    r = f(M, level_state(V, alpha, h), np.array([delta, delta, w, w])) - xdot_trim(V)
    return np.array([r[3], r[5], r[10]])


def solve_level(
    p: DeltaParams, speed_mps: float, altitude_m: float = 4.0, guess: np.ndarray | None = None
) -> Trim:
    """Steady level trim at airspeed ``speed_mps`` (see module docstring).

    Raises
    ------
    ValueError
        If no trim exists (below the stall speed) or Newton does not converge.
    """
    M = pack(p)
    V = float(speed_mps)
    if guess is None and V < CONTINUATION_FROM_MPS:
        # near the stall the Newton basin is small: continue from CONTINUATION_FROM_MPS down
        z = solve_level(p, CONTINUATION_FROM_MPS, altitude_m).x_u_vector()
        for Vi in np.linspace(CONTINUATION_FROM_MPS, V, 12)[1:]:
            z = root(lambda zz, Vi=Vi: _longitudinal(M, Vi, zz, altitude_m), z, method="hybr",
                     tol=1e-14).x  # fmt: skip
        guess = z
    if guess is None:
        # initial guess: lift = weight with the small-angle lift slope, moment balance
        qbar = 0.5 * p.rho_kgpm3 * V * V * p.S_m2
        a0 = p.mass_kg * p.g_mps2 / (qbar * 2.0 * p.c1_lift)
        guess = np.array([a0, -p.C_m_alpha * a0 / (2.0 * p.C_m_delta_e), 0.55])
    sol = root(lambda z: _longitudinal(M, V, z, altitude_m), guess, method="hybr", tol=1e-14)
    alpha, delta, w = sol.x
    x = level_state(V, alpha, altitude_m)
    u = np.array([delta, delta, w, w])
    res = float(np.linalg.norm(f(M, x, u) - xdot_trim(V)))
    if not sol.success and res > 1e-9:
        raise ValueError(f"field 'speed': no level trim at {V:g} m/s ({sol.message})")
    if not (0.0 < alpha < math.radians(30.0)) or not (p.prop_cmd_min <= w <= p.prop_cmd_max):
        raise ValueError(
            f"field 'speed': value {V:g} m/s has no level trim inside the envelope "
            f"(alpha {alpha:.3f} rad, prop {w:.3f})"
        )
    return Trim(V, x, u, res, float(alpha))


def max_lift_coefficient(p: DeltaParams, speed_mps: float) -> float:
    """max over alpha in (0, 45 deg) of C_L(alpha, Re(V)) (2.30)."""
    M = pack(p)
    a = np.linspace(1e-4, math.radians(45.0), 4501)
    return float(max(lift_coefficient(M, float(ai), speed_mps) for ai in a))


def stall_speed(p: DeltaParams, tol_mps: float = 1e-3) -> float:
    """Lowest speed of the level-trim family (its fold at C_L,max), m/s, by bisection."""
    lo, hi = 5.0, CONTINUATION_FROM_MPS
    while hi - lo > tol_mps:
        mid = 0.5 * (lo + hi)
        try:
            solve_level(p, mid)
            hi = mid
        except ValueError:
            lo = mid
    return hi


def prose_hover_prop_cmd(p: DeltaParams) -> float:
    """(4.5) with the prose's rho = 1.2682 (Sec. 2.3) and g = 9.81 (Sec. 2.2): 0.4901.

    (With the prose's rho and the listing's g = 9.80665 it is 0.4900.)
    """
    rho, g = PROSE_RHO_KGPM3, PROSE_G_MPS2
    return math.sqrt(p.mass_kg * g / (rho * p.S_prop_m2 * p.C_prop)) / p.k_motor_mps


THESIS_PRINTED_STEP = 1e-4
"""Last printed digit of the thesis's trim values (4 decimals)."""


def compare_printed(name: str, ours: float, printed: float, unit: str = "") -> str:
    """One sentence setting ``ours`` beside a value the thesis prints with 4 decimals.

    The verdict is computed: "agrees" when ``|ours - printed|`` is within half the last
    printed digit (:data:`THESIS_PRINTED_STEP` / 2, i.e. ``ours`` rounds to the printed
    value), "differs" otherwise; the difference is shown either way.
    """
    d = ours - printed
    u = f" {unit}" if unit else ""
    verdict = "agrees with" if abs(d) <= 0.5 * THESIS_PRINTED_STEP else "differs from"
    rel = f", {d / printed:+.2%}" if printed != 0.0 else ""
    return (
        f"{name} {ours:.4f}{u} {verdict} the thesis's {printed:.4f}{u} "
        f"(difference {d:+.2e}{u}{rel}; agreement means within half its last digit, "
        f"{0.5 * THESIS_PRINTED_STEP:.0e})"
    )


def _explain(speed_mps: float, ours: Trim, p: DeltaParams) -> str:
    """The trim beside the thesis; every verdict computed from the numbers shown."""
    thesis = THESIS_TRIM.get(float(speed_mps))
    if speed_mps == 0.0:
        assert thesis is not None
        return (
            f"Hover (4.5): w = sqrt(m g / (rho S_prop C_prop)) / k_motor with the listing's "
            f"rho = {p.rho_kgpm3} kg/m^3 and g = {p.g_mps2} m/s^2: "
            + compare_printed("w", ours.prop_cmd, float(thesis["prop_cmd"]))
            + f". The prose's rho = {PROSE_RHO_KGPM3} (Sec. 2.3) with g = {PROSE_G_MPS2} "
            f"gives {prose_hover_prop_cmd(p):.4f}."
        )
    if abs(speed_mps - 20.0) < 1e-12:
        assert thesis is not None
        t25 = solve_level(p, 25.0)
        d_d = t25.elevon_rad - float(thesis["elevon_rad"])
        d_w = t25.prop_cmd - float(thesis["prop_cmd"])
        return (
            compare_printed("alpha", ours.alpha_rad, float(thesis["alpha_rad"]), "rad")
            + f". The thesis's inputs ({thesis['elevon_rad']}, {thesis['prop_cmd']}) "
            f"leave a residual {thesis_residual(p, 20.0):.3g} in the model at 20 m/s "
            f"(ours: {ours.residual:.1e}); our 25 m/s trim is delta {t25.elevon_rad:.4f} rad "
            f"({d_d:+.1e} from the thesis's delta), w {t25.prop_cmd:.4f} ({d_w:+.1e} from its "
            f"w). Listing A.3 solves 20 m/s then 25 m/s and the inputs it displays last "
            f"(l.91) are u_trim2 of the second point, labelled 'u_trim'."
        )
    if thesis is not None and thesis.get("alpha_rad") is not None:
        return (
            compare_printed("alpha", ours.alpha_rad, float(thesis["alpha_rad"]), "rad")
            + f" ({thesis['source']})."
        )
    return "The thesis reports trim values at 20 and 25 m/s only."


def thesis_residual(p: DeltaParams, speed_mps: float) -> float:
    """Norm of f(x, u) - xdot_trim at the thesis's printed (alpha, delta, w) at 20 m/s."""
    t: dict[str, Any] = THESIS_TRIM[speed_mps]
    a, d, w = float(t["alpha_rad"]), float(t["elevon_rad"]), float(t["prop_cmd"])
    M = pack(p)
    r = f(M, level_state(speed_mps, a), np.array([d, d, w, w])) - xdot_trim(speed_mps)
    return float(np.linalg.norm(r))


def trim_summary(p: DeltaParams, speed_mps: float) -> dict[str, object]:
    """JSON-ready trim report for ``twin trim --airframe delta`` (ours beside the thesis).

    Raises
    ------
    ValueError
        Below the stall speed (one line naming the field ``speed``).
    """
    if speed_mps == 0.0:
        t = solve_hover(p)
    else:
        vs = stall_speed(p)
        if speed_mps < vs:
            raise ValueError(
                f"field 'speed': value {speed_mps:g} m/s is below the stall speed {vs:.2f} m/s "
                "of airframe 'delta' (use --hover for hover)"
            )
        t = solve_level(p, speed_mps)
    thesis = THESIS_TRIM.get(float(speed_mps))
    out: dict[str, object] = {
        "airframe": p.airframe_id,
        "mode": "hover" if speed_mps == 0.0 else "level",
        "speed_mps": float(speed_mps),
        "prop_cmd": t.prop_cmd,
        "prop_cmd_lr": [float(t.u[2]), float(t.u[3])],
        "elevon_rad": t.elevon_rad,
        "elevon_lr_rad": [float(t.u[0]), float(t.u[1])],
        "alpha_rad": t.alpha_rad,
        "alpha_deg": math.degrees(t.alpha_rad),
        "pitch_rad": t.alpha_rad,
        "rotor_radps": [float(p.k_omega_radps * t.u[2])] * 2,
        "residual": t.residual,
        "rho_kgpm3": p.rho_kgpm3,
        "thesis": thesis,
        "explanation": _explain(float(speed_mps), t, p),
    }
    if speed_mps == 0.0:
        out["prop_cmd_prose_rho"] = prose_hover_prop_cmd(p)
        out["prose_rho_kgpm3"] = PROSE_RHO_KGPM3
    else:
        out["stall_speed_mps"] = vs
    if abs(speed_mps - 20.0) < 1e-12:
        out["thesis_residual"] = thesis_residual(p, 20.0)
    return out
