"""Parameters of the annular-wing quadrotor tail-sitter (seed 000, Gill & D'Andrea 2020).

One frozen dataclass, :class:`AnnularParams`, holds every physical value of an airframe,
each field documented with its unit and source (``field(metadata=...)``). Values the paper
does not state are estimated here, once, with the reasoning written next to them
(DESIGN.md §4); they are model assumptions the diagnosis tool may later correct.

Airframes: ``white`` (flat-plate foam wing, 0.71 kg) and ``blue`` (E169 wing, 0.75 kg),
Tables 1-3 of the paper.

:class:`AnnularGains` holds the controller's tunables (Section 3); the paper does not
publish its gains, so ours are chosen from the bandwidths stated in their docstrings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from sim.airframe import FlightEnvelope


def _f(unit: str, source: str) -> Any:
    """Dataclass field carrying unit and source metadata (no default)."""
    return field(metadata={"unit": unit, "source": source})


# ----------------------------------------------------------------------------- Table 2


@dataclass(frozen=True)
class WingCoefficients:
    """Table 2: piece-wise linear lift/drag maps (19)-(20), pitching moment (22), noise (17)-(18).

    The printed table is rounded to two or three digits and is therefore not exactly
    continuous at the knots that the fit (21) constrains to be continuous. We keep the
    slopes and knot locations of Table 2 and *derive* the intercepts from continuity
    (see :func:`sim.annular.wing.continuous_lift_segments`); the derived intercepts differ
    from the printed ones by less than 0.01 (tested).
    """

    c_l_alpha_0: float = _f("1/rad", "Table 2")
    c_l_alpha_1: float = _f("1/rad", "Table 2")
    c_l_alpha_2: float = _f("1/rad", "Table 2 (re-derived from continuity, see class doc)")
    c_l_0_1: float = _f("-", "Table 2 (re-derived from continuity)")
    c_l_0_2: float = _f("-", "Table 2 (re-derived from continuity)")
    alpha_l_0: float = _f("rad", "Table 2")
    alpha_l_1: float = _f("rad", "Table 2")
    c_d_alpha_0: float = _f("1/rad", "Table 2")
    c_d_alpha_1: float = _f("1/rad", "Table 2")
    c_d_0: float = _f("-", "Table 2")
    c_d_1: float = _f("-", "Table 2 (re-derived from continuity)")
    alpha_d_0: float = _f("rad", "Table 2")
    c_p_alpha: float = _f(
        "-",
        "estimate: eq. (22) coefficient is not in Table 2; small negative = nose-down "
        "restoring about the quarter chord (Figure 5 shows |C_WP| << C_WL)",
    )
    eta_tau_s: float = _f("s", "Table 2 (tau of the AR(1) noise (18))")
    eta_u_var: float = _f("-", "Table 2 (Var[eta_u])")
    eta_Ts_s: float = _f("s", "Sec. 2.2.1 below (23): sampling period T_s of the noise sequence")


WHITE_WING_PRINTED = {
    "c_l_alpha_0": 8.78, "c_l_alpha_1": 0.42, "c_l_alpha_2": -1.97, "c_l_0_1": 1.13,
    "c_l_0_2": 3.10, "alpha_l_0": 0.135, "alpha_l_1": 0.825, "c_d_alpha_0": 1.90,
    "c_d_alpha_1": -2.16, "c_d_0": 0.31, "c_d_1": 4.87, "alpha_d_0": 1.125,
}  # fmt: skip
BLUE_WING_PRINTED = {
    "c_l_alpha_0": 7.45, "c_l_alpha_1": -0.12, "c_l_alpha_2": -1.79, "c_l_0_1": 1.38,
    "c_l_0_2": 2.81, "alpha_l_0": 0.182, "alpha_l_1": 0.860, "c_d_alpha_0": 1.90,
    "c_d_alpha_1": -0.66, "c_d_0": 0.16, "c_d_1": 2.80, "alpha_d_0": 1.03,
}  # fmt: skip
"""Table 2 exactly as printed (used by tests and by :func:`continuous_wing`)."""

ETA_TAU_S = 0.02  # Table 2
ETA_U_VAR = 100.0  # Table 2
ETA_TS_S = 0.001  # Sec. 2.2.1, below (23)
C_P_ALPHA = -0.05  # estimate, see WingCoefficients.c_p_alpha


def continuous_wing(printed: dict[str, float]) -> WingCoefficients:
    """Make Table 2 exactly continuous at every knot of (19)-(20).

    Kept from the table: ``c_l_alpha_0``, ``c_l_alpha_1``, ``alpha_l_0``, ``alpha_l_1``,
    ``c_d_alpha_0``, ``c_d_0``, ``c_d_alpha_1``, ``alpha_d_0``. Derived:

    - ``c_l_0_1 = (c_l_alpha_0 - c_l_alpha_1) alpha_l_0``  (continuity at alpha_l_0)
    - the middle segment of (19) must meet the mirrored outer segments at ``alpha_l_1`` and
      ``pi - alpha_l_1``; both conditions give ``c_l_0_2 = -c_l_alpha_2 pi/2`` and
      ``c_l_alpha_2 = -2 C_L(alpha_l_1) / (pi - 2 alpha_l_1)``
    - ``c_d_1 = (c_d_alpha_0 - c_d_alpha_1) alpha_d_0 + c_d_0``  (continuity at alpha_d_0)
    """
    p = printed
    c_l_0_1 = (p["c_l_alpha_0"] - p["c_l_alpha_1"]) * p["alpha_l_0"]
    cl_at_l1 = p["c_l_alpha_1"] * p["alpha_l_1"] + c_l_0_1
    c_l_alpha_2 = -2.0 * cl_at_l1 / (math.pi - 2.0 * p["alpha_l_1"])
    c_l_0_2 = -c_l_alpha_2 * math.pi / 2.0
    c_d_1 = (p["c_d_alpha_0"] - p["c_d_alpha_1"]) * p["alpha_d_0"] + p["c_d_0"]
    return WingCoefficients(
        c_l_alpha_0=p["c_l_alpha_0"],
        c_l_alpha_1=p["c_l_alpha_1"],
        c_l_alpha_2=c_l_alpha_2,
        c_l_0_1=c_l_0_1,
        c_l_0_2=c_l_0_2,
        alpha_l_0=p["alpha_l_0"],
        alpha_l_1=p["alpha_l_1"],
        c_d_alpha_0=p["c_d_alpha_0"],
        c_d_alpha_1=p["c_d_alpha_1"],
        c_d_0=p["c_d_0"],
        c_d_1=c_d_1,
        alpha_d_0=p["alpha_d_0"],
        c_p_alpha=C_P_ALPHA,
        eta_tau_s=ETA_TAU_S,
        eta_u_var=ETA_U_VAR,
        eta_Ts_s=ETA_TS_S,
    )


def lift_coefficient_scalar(w: WingCoefficients, alpha_rad: float) -> float:
    """Eq. (19) for ``alpha`` in [0, pi] (plain Python; used for the chord design rule)."""
    a = alpha_rad
    if a <= w.alpha_l_0:
        return w.c_l_alpha_0 * a
    if a <= w.alpha_l_1:
        return w.c_l_alpha_1 * a + w.c_l_0_1
    if a <= math.pi - w.alpha_l_1:
        return w.c_l_alpha_2 * a + w.c_l_0_2
    if a <= math.pi - w.alpha_l_0:
        return -(w.c_l_alpha_1 * (math.pi - a) + w.c_l_0_1)
    return -w.c_l_alpha_0 * (math.pi - a)


# ----------------------------------------------------------------------------- Table 3


@dataclass(frozen=True)
class RotorCoefficients:
    """Table 3: rotor force and moment maps (28)-(33), shared by both airframes."""

    c_PT_0: float = _f("-", "Table 3")
    c_PT_lc: float = _f("-", "Table 3")
    c_PT_mu2: float = _f("-", "Table 3")
    c_PT_lc2: float = _f("-", "Table 3")
    c_PH_mu: float = _f("-", "Table 3")
    c_PQ_0: float = _f("-", "Table 3")
    c_PQ_lc: float = _f("-", "Table 3")
    c_PQ_mu2: float = _f("-", "Table 3")
    c_PQ_lc2: float = _f("-", "Table 3")
    c_PR_mu: float = _f("-", "Table 3")
    c_PP_mu: float = _f("-", "Table 3")
    c_PP_lcmu: float = _f("-", "Table 3")


TABLE3 = RotorCoefficients(
    c_PT_0=0.0368, c_PT_lc=-0.107, c_PT_mu2=0.060, c_PT_lc2=-0.306, c_PH_mu=0.0883,
    c_PQ_0=0.00483, c_PQ_lc=0.00202, c_PQ_mu2=-0.0299, c_PQ_lc2=-0.111, c_PR_mu=0.0594,
    c_PP_mu=-0.00758, c_PP_lcmu=0.0,
)  # fmt: skip


# ----------------------------------------------------------------------------- airframe


@dataclass(frozen=True)
class AnnularParams:
    """Physical parameters of one annular-wing airframe (SI units)."""

    airframe_id: str = _f("-", "name")
    rho_kgpm3: float = _f("kg/m^3", "ISA sea level; seed 000 does not state rho")
    g_mps2: float = _f("m/s^2", "seed 000, g^I = (0, 0, 9.81)")
    mass_kg: float = _f("kg", "Table 1")
    J_B_kgm2: tuple[float, float, float] = _f(
        "kg m^2", "estimate from the component model in estimate_inertia()"
    )
    wing_diameter_m: float = _f("m", "Section 2.1: D fixed to 70 cm")
    wing_chord_m: float = _f(
        "m",
        "Section 2.1 design rule (7 N lift at 10 m/s, 12 deg) with Table 2: "
        "chord_from_design_rule()",
    )
    wing: WingCoefficients = _f("-", "Table 2")
    rotor: RotorCoefficients = _f("-", "Table 3")
    rotor_radius_m: float = _f("m", "Master Airscrew 8x4.5 (Table 1): 8 in diameter")
    arm_length_m: float = _f(
        "m",
        "estimate: Figure 2 is not in the text seed; 8 in props inside a 0.70 m ring need "
        "0.144 m < l < 0.248 m (no prop overlap, tips inside the ring); 0.17 m leaves 3.7 cm "
        "between props and 7.8 cm to the ring",
    )
    rotor_angles_rad: tuple[float, ...] = _f(
        "rad", "eq. (53): rotors 0..3 at -45, -135, 135, 45 deg about k (X layout of Fig. 3)"
    )
    rotor_spin: tuple[float, ...] = _f(
        "-", "eq. (53) third row: rotors 0, 2 spin about -k, rotors 1, 3 about +k"
    )
    rotor_height_m: float = _f(
        "m", "estimate: rotor discs in the plane through the c.o.m. normal to k"
    )
    J_P_kgm2: float = _f(
        "kg m^2",
        "estimate: 9 g 8x4.5 prop as a rod, m L^2/12 = 3.1e-5, plus ~0.4e-5 for the motor bell",
    )
    K_m_Vs_per_rad: float = _f(
        "V s/rad (= N m/A)",
        "estimate: a 1400 Kv motor on 3S, expressed per unit of the paper's rotor speed; see "
        "motor_constant_note() for why the paper's Omega is ~2.1x below shaft rad/s",
    )
    R_m_ohm: float = _f("ohm", "estimate: 22xx-size outrunner winding + ESC + wiring")
    battery_V: float = _f(
        "V", "3S LiPo under load, 3 x 4.0 V (Table 1 motor on 3S; 4.2 V/cell full, 3.7 nominal)"
    )
    esc_current_limit_A: float = _f("A", "Table 1 ESC: SN20A, 20 A continuous rating")
    esc_efficiency: float = _f(
        "-",
        "calibrated so that hover draws the measured 116 W/kg (Table 1): calibrate_efficiency()",
    )
    rotor_min_radps: float = _f("rad/s", "estimate: ESC idle speed while armed in flight")
    rotor_max_radps: float = _f(
        "rad/s",
        "estimate: command limit just below the 3S top speed (~730 rad/s at 12 V); Table 3 was "
        "fitted up to 600 rad/s, so above that the maps are extrapolated",
    )
    contact_stiffness_Npm: float = _f("N/m", "penalty ground model, per contact point")
    contact_damping_Nspm: float = _f("N s/m", "penalty ground model, per contact point")
    contact_friction: float = _f("-", "Coulomb coefficient, foam/plastic on grass/asphalt")
    contact_slip_mps: float = _f("m/s", "regularisation speed of the friction law")
    contact_points_per_edge: int = _f("-", "points on each of the wing's two edges")
    max_speed_mps: float = _f(
        "m/s",
        "level-flight trim of the plant needs 603 rad/s at 12 m/s (power.solve_trim), leaving "
        "117 rad/s below the command limit for control and gusts",
    )
    max_accel_mps2: float = _f("m/s^2", "estimate: half the thrust margin at hover")
    max_climb_rate_mps: float = _f("m/s", "estimate")
    max_altitude_m: float = _f("m", "regulatory ceiling for small UAS (120 m)")

    @property
    def wing_area_m2(self) -> float:
        """S = D c, the reference planform area of (13)-(15), m^2."""
        return self.wing_diameter_m * self.wing_chord_m

    @property
    def n_rotors(self) -> int:
        return len(self.rotor_angles_rad)

    @property
    def rotor_positions_B_m(self) -> np.ndarray:
        """p_{P_i/B} in B, m, shape (n, 3)."""
        a = np.asarray(self.rotor_angles_rad)
        pos = np.zeros((len(a), 3))
        pos[:, 0] = self.arm_length_m * np.cos(a)
        pos[:, 1] = self.arm_length_m * np.sin(a)
        pos[:, 2] = self.rotor_height_m
        return pos

    @property
    def contact_points_B_m(self) -> np.ndarray:
        """Ground-contact points: the wing's trailing edge (tail, -k side, 3/4 chord behind
        the c.o.m. at the quarter chord) and leading edge, evenly around the ring, m."""
        n = self.contact_points_per_edge
        th = np.arange(n) * 2.0 * np.pi / n + np.pi / n
        r = 0.5 * self.wing_diameter_m
        te = np.stack([r * np.cos(th), r * np.sin(th), np.full(n, -0.75 * self.wing_chord_m)], 1)
        le = np.stack([r * np.cos(th), r * np.sin(th), np.full(n, 0.25 * self.wing_chord_m)], 1)
        return np.vstack([te, le])

    @property
    def rest_height_m(self) -> float:
        """c.o.m. height when standing on the trailing edge, with static compression, m."""
        n_te = self.contact_points_per_edge
        return 0.75 * self.wing_chord_m - self.mass_kg * self.g_mps2 / (
            n_te * self.contact_stiffness_Npm
        )

    @property
    def envelope(self) -> FlightEnvelope:
        return FlightEnvelope(
            airframe_id=self.airframe_id,
            max_speed_mps=self.max_speed_mps,
            max_accel_mps2=self.max_accel_mps2,
            max_climb_rate_mps=self.max_climb_rate_mps,
            max_altitude_m=self.max_altitude_m,
            rest_height_m=self.rest_height_m,
        )

    def describe(self) -> list[tuple[str, str, str, str]]:
        """(name, value, unit, source) for every field: the parameter table of the report."""
        rows = []
        for f in fields(self):
            rows.append(
                (f.name, repr(getattr(self, f.name)), f.metadata["unit"], f.metadata["source"])
            )
        return rows


@dataclass(frozen=True)
class AnnularGains:
    """Controller tunables of Section 3 (the paper does not publish its gains).

    Position PID (36): natural frequency 4 rad/s, damping 1, integrator at 8 1/s^3
    (poles of s^3 + 8 s^2 + 16 s + 8 at -0.7 and -3.7 +- 1.4j). Its bandwidth is a fifth of the
    tilt loop's. The integrator is what absorbs the rotor H-force that the allocation
    neglects (Sec. 3.3): 2.7 N at 10 m/s, 39 % of the weight (Table 3, eq. (29)).
    Attitude (48): tilt loop ~ 20 rad/s; twist loop ~ 5 rad/s (yaw authority is small:
    c_PQ,0 R / c_PT,0 = 1.3 cm lever). Motor PI (69): ~ 80 rad/s speed loop.
    """

    control_rate_hz: float = _f("Hz", "Section 4: fixed 500 Hz fast thread")
    k_pp: float = _f("1/s^2", "eq. (36) proportional gain")
    k_pi: float = _f("1/s^3", "eq. (36) integral gain")
    k_pd: float = _f("1/s", "eq. (36) derivative gain")
    pos_int_limit_m_s: float = _f("m s", "anti-windup clamp of the (36) integral, per axis")
    max_feedback_accel_mps2: float = _f(
        "m/s^2", "limit on |feedback part of (36)|, 2 g (not in the paper: upset recovery)"
    )
    max_descent_accel_fraction_g: float = _f(
        "g", "commanded downward acceleration at most this fraction of g (a_z + g >= 0.2 g)"
    )
    k_p_tilt: float = _f("N m", "eq. (48) tilt gain")
    k_p_psi: float = _f("N m", "eq. (48) twist gain (full attitude error term)")
    K_D_Nms: tuple[float, float, float] = _f("N m s", "eq. (48) K_D, diagonal")
    k_p_omega: float = _f("V s/rad", "eq. (69) P gain (sign: Omega_cmd - Omega)")
    k_i_omega: float = _f("V/rad", "eq. (69) I gain")
    outer_newton_iters: int = _f("-", "max Newton iterations for (42)")
    outer_newton_tol_N: float = _f("N", "force residual tolerance of (42)")
    inner_iters: int = _f("-", "max fixed-point iterations of Algorithm 1")
    inner_tol_radps: float = _f("rad/s", "Algorithm 1 stopping tolerance")
    wind_obs_filter_s: float = _f(
        "s", "wind observer (sim.annular.wind_observer; not in the paper, whose allocation "
        "assumes still air, Sec. 3.3): low-pass of force and acceleration"
    )
    wind_obs_tau_s: float = _f("s", "wind observer: convergence time constant")
    wind_obs_rate_hz: float = _f("Hz", "wind observer update rate (a divisor of the 500 Hz)")
    wind_obs_lambda_Nspm: float = _f(
        "N s/m", "wind observer: Levenberg-Marquardt damping of dF/dw (holds weak directions)"
    )
    wind_obs_max_mps: float = _f("m/s", "wind observer: clamp on |w_hat| (severe: W20 45 kt)")
    wind_obs_blend_mps: tuple[float, float] = _f(
        "m/s", "wind estimate used in the allocation from 0 at the first reference speed to "
        "fully at the second (hover keeps the paper's no-wing solution)"
    )
    wind_obs_min_height_m: float = _f(
        "m", "wind observer frozen below this height (ground contact is not in its model)"
    )
    # ---- the twin's default controller (sim.annular.gust; not in the paper) ----
    hover_tilt_max_deg: float = _f(
        "deg", "tilt of the commanded thrust direction at most this while the reference "
        "speed is below hover_speed_mps (vertical before horizontal, PX4's MPC_TILTMAX_AIR)"
    )
    hover_tilt_margin_deg: float = _f(
        "deg", "the hover tilt bound is at least the steady-hover tilt in the estimated wind "
        "plus this"
    )
    hover_speed_mps: float = _f("m/s", "reference speed below which the hover limits apply")
    hover_min_vertical_fraction_g: float = _f(
        "g", "in hover the commanded a_z + g is at least this fraction of g"
    )
    landing_hold_height_m: float = _f(
        "m", "gust-aware landing: wait at this height while the estimated wind needs a "
        "steady-hover tilt above landing_max_wind_tilt_deg"
    )
    landing_max_wind_tilt_deg: float = _f("deg", "gust-aware landing: see landing_hold_height_m")
    landing_max_height_error_m: float = _f(
        "m", "landing: the height error is at most this far below (the catch-up descent rate)"
    )
    landing_max_descent_mps: float = _f("m/s", "landing: descent speed at most this")
    attitude_error_max_deg: float = _f(
        "deg", "tilt error seen by (48) at most this (a rate-limited approach of big commands)"
    )


DEFAULT_GAINS = AnnularGains(
    control_rate_hz=500.0,
    k_pp=16.0,
    k_pi=8.0,
    k_pd=8.0,
    pos_int_limit_m_s=2.0,
    max_feedback_accel_mps2=19.62,
    max_descent_accel_fraction_g=0.8,
    k_p_tilt=12.0,
    k_p_psi=1.5,
    K_D_Nms=(0.55, 0.55, 0.30),
    k_p_omega=0.02,
    k_i_omega=1.0,
    outer_newton_iters=20,
    outer_newton_tol_N=1e-9,
    inner_iters=30,
    inner_tol_radps=1e-7,
    wind_obs_filter_s=0.05,
    wind_obs_tau_s=0.3,
    wind_obs_rate_hz=100.0,
    wind_obs_lambda_Nspm=0.1,
    wind_obs_max_mps=25.0,
    wind_obs_blend_mps=(2.0, 5.0),
    wind_obs_min_height_m=0.5,
    hover_tilt_max_deg=35.0,
    hover_tilt_margin_deg=20.0,
    hover_speed_mps=2.0,
    hover_min_vertical_fraction_g=0.5,
    attitude_error_max_deg=20.0,
    landing_hold_height_m=1.5,
    landing_max_wind_tilt_deg=15.0,
    landing_max_height_error_m=0.3,
    landing_max_descent_mps=1.2,
)


# ----------------------------------------------------------------------------- estimates


def chord_from_design_rule(
    wing: WingCoefficients,
    diameter_m: float,
    rho_kgpm3: float,
    lift_N: float = 7.0,
    speed_mps: float = 10.0,
    alpha_rad: float = math.radians(12.0),
) -> float:
    """Section 2.1: the chord that gives ``lift_N`` at ``speed_mps`` and ``alpha_rad``.

    ``c = L / (C_WL(alpha) rho V^2 / 2 D)`` with the Table 2 map (19); gives 0.134 m
    (white) and 0.121 m (blue).
    """
    cl = lift_coefficient_scalar(wing, alpha_rad)
    return lift_N / (cl * 0.5 * rho_kgpm3 * speed_mps**2 * diameter_m)


def estimate_inertia(
    mass_kg: float, ring_mass_kg: float, diameter_m: float, chord_m: float, arm_m: float
) -> tuple[float, float, float]:
    """Component estimate of J_B (kg m^2), principal axes of Figure 3.

    - ring (foam/printed wing) of radius D/2 and length c along k:
      J_zz = m r^2, J_xx = m (r^2/2 + c^2/12);
    - four motor+prop+ESC pods of 45 g at the arm radius (at 45 deg: each adds m l^2/2
      about x and y, m l^2 about z);
    - the rest (battery, flight computer, tubes) as a solid cylinder of radius 3 cm and
      length 20 cm along k.
    """
    r = 0.5 * diameter_m
    m_pod = 0.045
    n_pod = 4
    m_core = mass_kg - ring_mass_kg - n_pod * m_pod
    r_core, len_core = 0.03, 0.20
    j_zz = ring_mass_kg * r**2 + n_pod * m_pod * arm_m**2 + 0.5 * m_core * r_core**2
    j_xx = (
        ring_mass_kg * (0.5 * r**2 + chord_m**2 / 12.0)
        + 0.5 * n_pod * m_pod * arm_m**2
        + m_core * (3 * r_core**2 + len_core**2) / 12.0
    )
    return (j_xx, j_xx, j_zz)


def motor_constant_note() -> str:
    """Why K_m is expressed per unit of the paper's rotor speed (used in reports)."""
    return (
        "Table 3 with the paper's rotor speeds implies a hover shaft power of 25 W for the "
        "white vehicle, below the ideal induced power T^1.5/sqrt(2 rho A) = 32 W (a figure of "
        "merit above 1), and a real 8x4.5 propeller needs about 2.1x the paper's 271 rad/s to "
        "lift 1.74 N. The paper's Omega is therefore kept as the model's rotor-speed variable "
        "and the motor is a 1400 Kv motor (6.8e-3 V s/rad at the shaft) expressed in that "
        "variable: K_m = 2.13 x 6.8e-3 = 0.0145 V s/rad, which on 3S gives a static top speed "
        "of about 730 rad/s at 12 V under load, above the 600 rad/s top of the wind-tunnel sweep."
    )


def _build(
    airframe_id: str, mass_kg: float, ring_mass_kg: float, printed: dict[str, float]
) -> AnnularParams:
    rho = 1.225
    diameter = 0.70
    arm = 0.17
    wing = continuous_wing(printed)
    chord = chord_from_design_rule(wing, diameter, rho)
    base = AnnularParams(
        airframe_id=airframe_id,
        rho_kgpm3=rho,
        g_mps2=9.81,
        mass_kg=mass_kg,
        J_B_kgm2=estimate_inertia(mass_kg, ring_mass_kg, diameter, chord, arm),
        wing_diameter_m=diameter,
        wing_chord_m=chord,
        wing=wing,
        rotor=TABLE3,
        rotor_radius_m=0.1016,
        arm_length_m=arm,
        rotor_angles_rad=tuple(math.radians(a) for a in (-45.0, -135.0, 135.0, 45.0)),
        rotor_spin=(-1.0, 1.0, -1.0, 1.0),
        rotor_height_m=0.0,
        J_P_kgm2=3.5e-5,
        K_m_Vs_per_rad=0.0145,
        R_m_ohm=0.12,
        battery_V=12.0,
        esc_current_limit_A=20.0,
        esc_efficiency=1.0,  # replaced by calibrate_efficiency below
        rotor_min_radps=60.0,
        rotor_max_radps=720.0,
        contact_stiffness_Npm=3000.0,
        contact_damping_Nspm=20.0,
        contact_friction=0.8,
        contact_slip_mps=0.05,
        contact_points_per_edge=8,
        max_speed_mps=12.0,
        max_accel_mps2=6.0,
        max_climb_rate_mps=3.0,
        max_altitude_m=120.0,
    )
    from sim.annular.power import calibrate_efficiency  # local: power imports params

    return replace(base, esc_efficiency=calibrate_efficiency(base, 116.0))


# Ring masses: estimate. The white foam ring ~0.20 kg; the blue wing is the only difference
# between the vehicles (Sec. 2.1), so it carries the 0.04 kg mass difference.
def white() -> AnnularParams:
    """The white vehicle: flat-plate foam wing, 0.71 kg (Tables 1-2)."""
    return _build("white", 0.71, 0.20, WHITE_WING_PRINTED)


def blue() -> AnnularParams:
    """The blue vehicle: E169 wing, 0.75 kg (Tables 1-2)."""
    return _build("blue", 0.75, 0.24, BLUE_WING_PRINTED)


AIRFRAMES = {"white": white, "blue": blue}
