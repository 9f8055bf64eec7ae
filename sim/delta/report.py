"""Report figures of the delta wing's Chapter 5 scenarios: feedforward only against
feedforward + feedback, like seed 001 Figs. 5.3-5.16 (controlled variable, its error, and
the attitude in (vertical) Euler angles)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from sim.delta.attitude import euler_zyx, vertical_euler
from sim.delta.model import mrp_dcm
from sim.delta.mrp import mrp_from_q_WB
from sim.recording import Recording
from sim.report.canvas import TIME_LABEL, new_figure

A = NDArray[np.float64]

ALPHA_MIN_AIRSPEED_MPS = 2.0
"""Below this airspeed the angle of attack is not drawn (undefined in still hover)."""


def _angles(rec: Recording, group: str, vertical: bool) -> A:
    q = rec.quat(group)
    out = np.empty((q.shape[0], 3))
    for i in range(q.shape[0]):
        s = mrp_from_q_WB(*q[i])
        R = tuple(np.array(mrp_dcm(*s)).reshape(3, 3).T.ravel())  # R_b^o
        out[i] = vertical_euler(R) if vertical else euler_zyx(R)
    return out


def controlled_variable(rec: Recording, kind: str) -> tuple[str, A, A]:
    """(label, flown, reference) of the scenario's controlled variable."""
    if kind == "hover_climb":
        return "altitude z [m]", rec.vec("p_W_m")[:, 2], rec.vec("p_ref_W_m")[:, 2]
    if kind == "hover_roll":
        flown = _angles(rec, "q_WB", True)[:, 0]
        ref = _angles(rec, "q_cmd_WB", True)[:, 0]
        return "roll phi (vertical Euler) [deg]", np.degrees(flown), np.degrees(ref)
    return (
        "airspeed v_a [m/s]",
        rec.columns["airspeed_mps"],
        np.linalg.norm(rec.vec("v_ref_W_mps"), axis=1),
    )


def thesis_comparison_figure(runs: list[tuple[str, Recording]], kind: str) -> Figure:
    """Controlled variable (reference dashed), its error, and the three attitude angles."""
    fig, ax = new_figure(3, 1, row_height_in=2.4)
    vertical = kind != "level_speed_change"
    names = ("phi", "theta", "psi")
    for label, rec in runs:
        t = rec.t_s
        ylab, y, yr = controlled_variable(rec, kind)
        ax[0].plot(t, y, label=label)
        ax[1].plot(t, y - yr, label=label)
        ang = np.degrees(_angles(rec, "q_WB", vertical))
        for j in range(3):
            ax[2].plot(t, ang[:, j], label=f"{names[j]} {label}", lw=1.0)
    _l, _y, yr = controlled_variable(runs[0][1], kind)
    ax[0].plot(runs[0][1].t_s, yr, "k--", lw=1.0, label="reference")
    ax[0].set_ylabel(ylab)
    ax[1].set_ylabel("error")
    ax[2].set_ylabel(("vertical " if vertical else "") + "Euler angles [deg]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=3)
    ax[-1].set_xlabel(TIME_LABEL)
    return fig


def transition_figure(rec: Recording) -> Figure:
    """A wing-borne line's transitions: angle of attack and pitch of the nose above the
    horizon, airspeed and altitude, elevon and propeller commands (flown, feedforward
    dashed) against time."""
    fig, ax = new_figure(4, 1, row_height_in=2.2)
    t = rec.t_s
    c = rec.columns
    q = rec.quat("q_WB")
    # nose = body x (FLU) in W: first column of R_WB
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    nose_up = 2.0 * (x * z - w * y)
    pitch = np.degrees(np.arcsin(np.clip(nose_up, -1.0, 1.0)))
    alpha = np.where(c["airspeed_mps"] > ALPHA_MIN_AIRSPEED_MPS, c["alpha_rad"], np.nan)
    ax[0].plot(t, np.degrees(alpha), label=f"alpha (airspeed > {ALPHA_MIN_AIRSPEED_MPS:g} m/s)")
    ax[0].plot(t, pitch, label="pitch of the nose above the horizon")
    ax[0].set_ylabel("[deg]")
    ax[1].plot(t, c["airspeed_mps"], label="airspeed [m/s]")
    ax[1].plot(t, rec.vec("p_W_m")[:, 2], label="altitude [m]")
    ax[1].plot(t, rec.vec("p_ref_W_m")[:, 2], "k--", lw=0.8, label="altitude ref [m]")
    for i, side in enumerate(("left", "right")):
        ax[2].plot(t, np.degrees(c[f"elevon_rad_{i}"]), label=f"elevon {side}")
        ax[2].plot(t, np.degrees(c[f"elevon_ff_rad_{i}"]), "--", lw=0.8, label=f"ff {side}")
        ax[3].plot(t, c[f"prop_cmd_{i}"], label=f"prop {side}")
        ax[3].plot(t, c[f"prop_ff_{i}"], "--", lw=0.8, label=f"ff {side}")
    ax[2].set_ylabel("elevon [deg]")
    ax[3].set_ylabel("prop command w")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=3)
    ax[-1].set_xlabel(TIME_LABEL)
    return fig
