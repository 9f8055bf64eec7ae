"""Fly a :class:`~sim.delta.plan.DeltaPlan` and return the standard recording columns.

The kernel state is in the thesis frames (NED, FRD); the columns are in the twin's
convention (DESIGN.md §3, docs/delta-model.md): W = ENU, recorded body frame B' = FLU
(x nose, y left wing, z out of the top of the wing), ``q_WB`` Hamilton scalar first of
B' in W. The column set is :func:`column_names`: the standard columns for 2 rotors plus
``elevon_rad_0/1`` (left, right), ``elevon_ff_rad_0/1``, ``prop_cmd_0/1``,
``prop_ff_0/1`` and ``motor_saturated``. ``rotor_radps`` is ``k_omega w`` (2.48).
``power_W`` is a documented estimate (propeller torque (2.48) times speed over the
drive efficiency); ``motor_V`` = battery voltage times the command fraction.
"""

from __future__ import annotations

import functools

import numpy as np

from sim.annular.simulate import FlightResult
from sim.delta import closed_loop as cl
from sim.delta.model import loads, mrp_dcm, pack
from sim.delta.mrp import mrp_from_dcm, q_WB_from_mrp
from sim.delta.params import DeltaParams
from sim.delta.plan import DeltaPlan
from sim.delta.weathervane import weathervane_hover
from sim.recording.format import standard_column_names
from sim.recording.schema import ColumnGroup, indexed, scalar
from sim.wind.kernel import calm_mean

CRASH_REASONS = {
    0: "",
    1: "non-finite state",
    2: "hard impact with the ground",
    3: "ground contact while tilted more than 45 deg",
    4: "position error above 50 m",
}

EXTRA_GROUPS: tuple[ColumnGroup, ...] = (
    indexed("elevon_rad", 2, "rad", "Elevon deflection applied, 0 left 1 right, TE down +."),
    indexed("elevon_ff_rad", 2, "rad", "Feedforward (flatness) elevon deflection."),
    indexed("prop_cmd", 2, "1", "Propeller command w (PWM units, V_out = k_motor w)."),
    indexed("prop_ff", 2, "1", "Feedforward propeller command."),
    scalar("motor_saturated", "1", "1 when an actuator is at a limit."),
)


def column_names() -> list[str]:
    """Standard columns (2 rotors) plus the delta-wing extra groups."""
    return list(_column_names())


@functools.lru_cache(maxsize=1)
def _column_names() -> tuple[str, ...]:
    return tuple(standard_column_names(2, EXTRA_GROUPS))


def _ned(a: np.ndarray) -> np.ndarray:
    return np.stack([a[:, 1], a[:, 0], -a[:, 2]], axis=1)


def simulate_plan(
    p: DeltaParams,
    plan: DeltaPlan,
    wind_mean: np.ndarray | None = None,
    wind_seq: np.ndarray | None = None,
    record_rate_hz: float = 100.0,
    physics_rate_hz: float = 1000.0,
) -> FlightResult:
    """Run ``plan`` to its end (or a crash) in one :class:`~sim.delta.session.DeltaSession`
    segment; see module docstring."""
    from sim.delta.session import DeltaSession
    from sim.wind.input import WindInput

    wm = calm_mean() if wind_mean is None else np.asarray(wind_mean, dtype=np.float64)
    weathervane_hover(plan, wm)  # hover plans only: wing edge-on to the mean wind, in place
    ws = np.zeros((1, 6)) if wind_seq is None else wind_seq
    s = DeltaSession(p, plan, WindInput(wm, ws), record_rate_hz, physics_rate_hz)
    s.run_to_end()
    return s.result()


def record_columns(
    p: DeltaParams, plan: DeltaPlan, rec: np.ndarray, rec_every: int, row0: int = 0
) -> dict[str, np.ndarray]:
    """Kernel record rows -> standard named columns (ENU / FLU); ``rec`` holds the
    recorded rows ``row0, row0 + 1, ...`` of the flight."""
    M = pack(p)
    m = rec.shape[0]
    idx = (row0 + np.arange(m)) * rec_every
    X = rec[:, cl.C_X : cl.C_X + 12]
    U = rec[:, cl.C_U : cl.C_U + 4]
    Uff = rec[:, cl.C_UFF : cl.C_UFF + 4]
    R_ob = np.array([np.array(mrp_dcm(*X[i, 6:9])).reshape(3, 3) for i in range(m)])
    vI = np.einsum("nji,nj->ni", R_ob, X[:, 3:6])
    q = np.array([q_WB_from_mrp(*X[i, 6:9]) for i in range(m)])
    Rc = rec[:, cl.C_RCMD : cl.C_RCMD + 9].reshape(m, 3, 3)
    qc = np.array([q_WB_from_mrp(*mrp_from_dcm(Rc[i].T)) for i in range(m)])
    ref = plan.ref[idx]
    flu = np.array([1.0, -1.0, -1.0])
    w = U[:, 2:4]
    Om = p.k_omega_radps * w
    shaft = p.k_T_p_Nms2 * Om**3
    P_e = shaft / p.drive_efficiency
    V = p.battery_V * np.clip(w / p.prop_cmd_max, 0.0, None)
    amps = np.where(V > 1e-9, P_e / np.maximum(V, 1e-9), 0.0)
    va = rec[:, cl.C_VA]
    kp = 0.5 * p.rho_kgpm3 * p.S_prop_m2 * p.C_prop
    thrust = np.sum(kp * ((p.k_motor_mps * w) ** 2 - va[:, None] ** 2), axis=1)
    tau = np.zeros((m, 3))
    for i in range(m):
        R = mrp_dcm(*X[i, 6:9])
        wind = rec[i, cl.C_WIND : cl.C_WIND + 3]
        vb = X[i, 3:6] - np.array(R).reshape(3, 3) @ wind
        _F, tt, _a = loads(M, R, tuple(vb), tuple(X[i, 9:12]), tuple(U[i]))
        tau[i] = tt
    sat = (
        (np.abs(U[:, 0:2]) >= p.elevon_max_rad - 1e-9).any(axis=1)
        | (w <= p.prop_cmd_min + 1e-9).any(axis=1)
        | (w >= p.prop_cmd_max - 1e-9).any(axis=1)
    )
    groups: dict[str, np.ndarray] = {
        "t_s": rec[:, cl.C_T],
        "p_W_m": _ned(X[:, 0:3]),
        "v_W_mps": _ned(vI),
        "q_WB": q,
        "w_B_radps": X[:, 9:12] * flu,
        "acc_B_mps2": rec[:, cl.C_SF : cl.C_SF + 3] * flu,
        "rotor_radps": Om,
        "rotor_cmd_radps": Om,
        "motor_V": V,
        "motor_A": amps,
        "p_ref_W_m": _ned(ref[:, cl.R_P : cl.R_P + 3]),
        "v_ref_W_mps": _ned(ref[:, cl.R_V : cl.R_V + 3]),
        "a_ref_W_mps2": _ned(plan.a_ref_I[idx]),
        "q_cmd_WB": qc,
        "thrust_cmd_N": thrust,
        "tau_cmd_B_Nm": tau * flu,
        "wind_W_mps": _ned(rec[:, cl.C_WIND : cl.C_WIND + 3]),
        "airspeed_mps": va,
        "alpha_rad": rec[:, cl.C_ALPHA],
        "power_W": P_e.sum(axis=1),
        "phase": plan.phase[idx].astype(float),
        "contact": (rec[:, cl.C_TOUCH] > 0).astype(float),
        "elevon_rad": U[:, 0:2],
        "elevon_ff_rad": Uff[:, 0:2],
        "prop_cmd": w,
        "prop_ff": Uff[:, 2:4],
        "motor_saturated": sat.astype(float),
    }
    cols: dict[str, np.ndarray] = {}
    for name, g, j in _column_sources(tuple(groups)):
        arr = groups[g]
        cols[name] = np.asarray(arr if j < 0 else arr[:, j], dtype=float)
    return cols


@functools.lru_cache(maxsize=4)
def _column_sources(groups: tuple[str, ...]) -> tuple[tuple[str, str, int], ...]:
    """(column, group, component or -1) for every column of :func:`column_names`."""
    out: list[tuple[str, str, int]] = []
    for name in column_names():
        for g in groups:
            if name == g:
                out.append((name, g, -1))
                break
            if name.startswith(g + "_"):
                suf = name[len(g) + 1 :]
                comps = {"x": 0, "y": 1, "z": 2}
                if g in ("q_WB", "q_cmd_WB"):
                    comps = {"w": 0, "x": 1, "y": 2, "z": 3}
                j = comps.get(suf, int(suf) if suf.isdigit() else -1)
                if j >= 0:
                    out.append((name, g, j))
                    break
        else:
            raise KeyError(f"no data for column {name}")
    return tuple(out)
