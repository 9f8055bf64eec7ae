"""Packing of :class:`~sim.annular.params.AnnularParams` for the compiled kernels.

numba cannot take a frozen dataclass, so the kernels receive the plain floats and small
arrays of :class:`Model`, built once per flight by :func:`pack`. Field names mirror the
parameter dataclass; nothing here is a new parameter value, only derived products
(e.g. ``k_rot = rho (pi R)^2 / 2``, the common factor of (28)-(33)).

:func:`pack` returns the model as one numpy record (a structured scalar, the arrays as
fixed-shape fields), not as the ``NamedTuple``: numba passes a record to every kernel
as one pointer, while a tuple is passed as its ~120 flattened members and each of its
seven arrays is reference-counted (an atomic increment and decrement) at every call
between kernels. That traffic was ~45 % of a control period (docs/performance.md,
"Reference counting and division checks"). The kernels read ``M.field`` either way; the
record is read-only by convention, like the tuple.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from sim.annular.params import AnnularGains, AnnularParams


class Model(NamedTuple):
    rho: float
    g: float
    m: float
    Jxx: float
    Jyy: float
    Jzz: float
    S: float
    chord: float
    cl_a0: float
    cl_a1: float
    cl_a2: float
    cl_01: float
    cl_02: float
    al0: float
    al1: float
    cd_a0: float
    cd_a1: float
    cd_0: float
    cd_1: float
    ad0: float
    cp_a: float
    eta_tau: float
    eta_u_var: float
    eta_Ts: float
    R: float
    k_rot: float  # rho (pi R)^2 / 2, eqs. (28)-(33)
    cT0: float
    cTlc: float
    cTmu2: float
    cTlc2: float
    cHmu: float
    cQ0: float
    cQlc: float
    cQmu2: float
    cQlc2: float
    cRmu: float
    cPmu: float
    cPlcmu: float
    rotor_pos: np.ndarray  # (n, 3) m, in B
    spin: np.ndarray  # (n,) +-1, rotor angular velocity is spin * Omega * k_B
    J_P: float
    K_m: float
    R_m: float
    V_batt: float
    i_max: float
    eta_esc: float
    om_min: float
    om_max: float
    contact_pts: np.ndarray  # (m, 3) m, in B
    contact_radius: float  # max |r_c|: no point can touch while p_z exceeds it
    k_c: float
    c_c: float
    mu_c: float
    v_slip: float
    G_inv: np.ndarray  # (n, n): inverse of the allocation geometry of (53)
    fx_on: bool  # plant effects enabled (sim.effects); False: the nominal model exactly
    fx: np.ndarray  # (NFX,) plant-effect magnitudes, layout sim.effects.layout
    # steady-hover tilt (rad) in a horizontal wind of i * HOVER_TILT_STEP_MPS, from the
    # outer allocation (42) of this model (sim.annular.gust.hover_trim_tilt_table)
    hov_tilt_tab: np.ndarray = np.zeros(1)
    # lowest contact point (m, relative to the c.o.m.) at tilts 0, 1, ... 85 deg
    # (sim.annular.gust.ground_clearance_low_table)
    clear_low_tab: np.ndarray = np.zeros(1)


class Gains(NamedTuple):
    dt: float
    k_pp: float
    k_pi: float
    k_pd: float
    int_lim: float
    a_fb_max: float
    az_min: float
    k_tilt: float
    k_psi: float
    KDx: float
    KDy: float
    KDz: float
    k_p_om: float
    k_i_om: float
    outer_iters: int
    outer_tol: float
    inner_iters: int
    inner_tol: float
    wo_on: bool
    wo_every: int
    wo_tau_f: float
    wo_tau_w: float
    wo_lambda: float
    wo_max_mps: float
    wo_min_h: float
    wo_v0: float
    wo_v1: float
    ctrl: int  # CONTROLLER_PAPER (seed 000 as published) or CONTROLLER_TWIN (sim.annular.gust)
    hov_tilt_max: float
    hov_tilt_margin: float
    hov_v: float
    hov_az_min: float
    tilt_p_max: float
    land_hold_h: float
    land_tilt: float
    land_ez_min: float
    land_v_max: float


def allocation_geometry(p: AnnularParams) -> np.ndarray:
    """G of (53) without the k_T0 / k_tau0 row scales: rows (tau_x, tau_y, tau_z, T).

    tau_x = sum p_y,i T_i, tau_y = -sum p_x,i T_i (from p x (0, 0, T)), tau_z = sum -s_i Q_i
    (reaction of the drag torque on a rotor spinning about s_i k), T = sum T_i.
    """
    pos = p.rotor_positions_B_m
    spin = np.asarray(p.rotor_spin)
    return np.vstack([pos[:, 1], -pos[:, 0], -spin, np.ones(len(spin))])


def as_record(model: Model | Gains) -> np.record:
    """``model`` (or the gains) as one aligned numpy record: floats as float64, flags as
    bool, integers as int64, arrays as float64 fields of their shape (module docstring)."""
    fields: list[tuple[str, Any] | tuple[str, Any, tuple[int, ...]]] = []
    for name, value in model._asdict().items():
        if isinstance(value, np.ndarray):
            fields.append((name, np.float64, value.shape))
        elif isinstance(value, bool | np.bool_):
            fields.append((name, np.bool_))
        elif isinstance(value, int | np.integer):
            fields.append((name, np.int64))
        else:
            fields.append((name, np.float64))
    rec = np.zeros(1, dtype=np.dtype(fields, align=True)).view(np.recarray)[0]
    for name, value in model._asdict().items():
        rec[name] = value
    return rec


def pack(p: AnnularParams, effects: np.ndarray | None = None) -> np.record:
    """Pack ``p`` for the kernels (a record of :class:`Model`'s fields, see
    :func:`as_record`). ``effects``: optional (NFX,) plant-effect vector
    (:mod:`sim.effects.layout`) that only the plant dynamics read; the controller flies
    the nominal model. None or all zeros: the nominal plant."""
    from sim.annular.gust import GROUND_CLEARANCE_GRID_DEG, hover_tilt_table_size
    from sim.effects.layout import NFX

    fx = np.zeros(NFX) if effects is None else np.asarray(effects, dtype=np.float64).copy()
    if fx.shape != (NFX,):
        raise ValueError(f"effects: shape {fx.shape}, expected ({NFX},)")
    w, r = p.wing, p.rotor
    G = allocation_geometry(p)
    model = Model(
        rho=p.rho_kgpm3, g=p.g_mps2, m=p.mass_kg,
        Jxx=p.J_B_kgm2[0], Jyy=p.J_B_kgm2[1], Jzz=p.J_B_kgm2[2],
        S=p.wing_area_m2, chord=p.wing_chord_m,
        cl_a0=w.c_l_alpha_0, cl_a1=w.c_l_alpha_1, cl_a2=w.c_l_alpha_2, cl_01=w.c_l_0_1,
        cl_02=w.c_l_0_2, al0=w.alpha_l_0, al1=w.alpha_l_1, cd_a0=w.c_d_alpha_0,
        cd_a1=w.c_d_alpha_1, cd_0=w.c_d_0, cd_1=w.c_d_1, ad0=w.alpha_d_0, cp_a=w.c_p_alpha,
        eta_tau=w.eta_tau_s, eta_u_var=w.eta_u_var, eta_Ts=w.eta_Ts_s,
        R=p.rotor_radius_m, k_rot=0.5 * p.rho_kgpm3 * (math.pi * p.rotor_radius_m) ** 2,
        cT0=r.c_PT_0, cTlc=r.c_PT_lc, cTmu2=r.c_PT_mu2, cTlc2=r.c_PT_lc2, cHmu=r.c_PH_mu,
        cQ0=r.c_PQ_0, cQlc=r.c_PQ_lc, cQmu2=r.c_PQ_mu2, cQlc2=r.c_PQ_lc2, cRmu=r.c_PR_mu,
        cPmu=r.c_PP_mu, cPlcmu=r.c_PP_lcmu,
        rotor_pos=np.ascontiguousarray(p.rotor_positions_B_m),
        spin=np.asarray(p.rotor_spin, dtype=np.float64),
        J_P=p.J_P_kgm2, K_m=p.K_m_Vs_per_rad, R_m=p.R_m_ohm, V_batt=p.battery_V,
        i_max=p.esc_current_limit_A,
        eta_esc=p.esc_efficiency, om_min=p.rotor_min_radps, om_max=p.rotor_max_radps,
        contact_pts=np.ascontiguousarray(p.contact_points_B_m),
        contact_radius=float(np.linalg.norm(p.contact_points_B_m, axis=1).max()),
        k_c=p.contact_stiffness_Npm, c_c=p.contact_damping_Nspm, mu_c=p.contact_friction,
        v_slip=p.contact_slip_mps,
        G_inv=np.ascontiguousarray(np.linalg.inv(G)),
        fx_on=bool(np.any(fx != 0.0)), fx=fx,
        hov_tilt_tab=np.zeros(hover_tilt_table_size()),
        clear_low_tab=np.zeros(GROUND_CLEARANCE_GRID_DEG),
    )  # fmt: skip
    rec = as_record(model)
    hov_tilt_tab, clear_low_tab = parameter_tables(p, rec)
    rec["hov_tilt_tab"] = hov_tilt_tab
    rec["clear_low_tab"] = clear_low_tab
    return rec


_TABLES: dict[int, tuple[AnnularParams, np.ndarray, np.ndarray]] = {}
"""id(params) -> (params, hover tilt table, ground clearance table): the tables of the
last few parameter objects :func:`pack` saw (the entry holds its object, so the id is not
reused while it is kept)."""
N_TABLES_KEPT = 8
"""Parameter objects whose tables :func:`parameter_tables` keeps (oldest dropped first)."""


def parameter_tables(p: AnnularParams, model: np.record) -> tuple[np.ndarray, np.ndarray]:
    """The steady-hover tilt table and the ground-clearance table of ``p`` (rad, m),
    computed once per (frozen) parameter object: they depend only on the parameters, not on
    the plant effects or the flight (``model`` is the packed ``p``, used on a miss).

    The two arrays are kept per parameter object (each record holds a copy). A campaign
    worker used to rebuild them for each flight (~2 ms of its ~10 ms set-up)."""
    hit = _TABLES.get(id(p))
    if hit is not None and hit[0] is p:
        return hit[1], hit[2]
    from sim.annular.gust import (  # local: gust's kernels take a Model
        ground_clearance_low_table,
        hover_trim_tilt_table,
    )

    hov = hover_trim_tilt_table(model)
    low = ground_clearance_low_table(model.contact_pts)
    while len(_TABLES) >= N_TABLES_KEPT:
        _TABLES.pop(next(iter(_TABLES)))
    _TABLES[id(p)] = (p, hov, low)
    return hov, low


CONTROLLER_PAPER = 0
CONTROLLER_TWIN = 1
CONTROLLERS = {"paper": CONTROLLER_PAPER, "twin": CONTROLLER_TWIN}
"""``--controller`` names of the annular wing: the seed's cascade, or the twin's default."""


def pack_gains(g: AnnularGains, wind_observer: bool = True, controller: str = "twin") -> np.record:
    """Pack ``g`` as a record of :class:`Gains`' fields (:func:`as_record`, one pointer per
    kernel call); ``wind_observer`` False flies the paper's still-air allocation (Sec. 3.3).

    ``controller``: "paper" flies seed 000's cascade as published (with the robustness
    additions of docs/annular-model.md); "twin" adds the disturbance rejection of
    :mod:`sim.annular.gust`."""
    if controller not in CONTROLLERS:
        known = sorted(CONTROLLERS)
        raise ValueError(f"field 'controller': value {controller!r} is not known (known: {known})")
    gains = Gains(
        dt=1.0 / g.control_rate_hz, k_pp=g.k_pp, k_pi=g.k_pi, k_pd=g.k_pd,
        int_lim=g.pos_int_limit_m_s,
        a_fb_max=g.max_feedback_accel_mps2,
        az_min=-g.max_descent_accel_fraction_g * 9.81, k_tilt=g.k_p_tilt, k_psi=g.k_p_psi,
        KDx=g.K_D_Nms[0], KDy=g.K_D_Nms[1], KDz=g.K_D_Nms[2],
        k_p_om=g.k_p_omega, k_i_om=g.k_i_omega,
        outer_iters=g.outer_newton_iters, outer_tol=g.outer_newton_tol_N,
        inner_iters=g.inner_iters, inner_tol=g.inner_tol_radps,
        wo_on=wind_observer, wo_every=max(1, round(g.control_rate_hz / g.wind_obs_rate_hz)),
        wo_tau_f=g.wind_obs_filter_s, wo_tau_w=g.wind_obs_tau_s,
        wo_lambda=g.wind_obs_lambda_Nspm, wo_max_mps=g.wind_obs_max_mps,
        wo_min_h=g.wind_obs_min_height_m, wo_v0=g.wind_obs_blend_mps[0],
        wo_v1=g.wind_obs_blend_mps[1],
        ctrl=CONTROLLERS[controller],
        hov_tilt_max=math.radians(g.hover_tilt_max_deg),
        hov_tilt_margin=math.radians(g.hover_tilt_margin_deg), hov_v=g.hover_speed_mps,
        hov_az_min=(g.hover_min_vertical_fraction_g - 1.0) * 9.81,
        tilt_p_max=math.sin(0.5 * math.radians(g.attitude_error_max_deg)),
        land_hold_h=g.landing_hold_height_m, land_tilt=math.radians(g.landing_max_wind_tilt_deg),
        land_ez_min=g.landing_max_height_error_m, land_v_max=g.landing_max_descent_mps,
    )  # fmt: skip
    return as_record(gains)
