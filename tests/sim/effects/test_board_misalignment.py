"""The thrust-axis / board misalignment recording effect and its catalogue regressor.

Hand derivations: a board rotated by ``R_BL = R_x(phi) R_y(theta)`` from the thrust frame
reads, in hover (``f_B = g e_z``), ``R_BL^T g e_z = g (-sin(theta) cos(phi), sin(phi),
cos(theta) cos(phi))`` (multiply out ``R_y(-theta) R_x(-phi) e_z``); the recorded attitude
must agree with it (gravity seen through ``q_WL`` is the recorded specific force); and the
first-order regressor of a thrust ``T e_z`` is ``T e_z x e_x = T e_y`` (roll) and
``T e_z x e_y = -T e_x`` (pitch).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.diagnosis import components as cm
from sim.diagnosis.catalogue import BY_ID
from sim.diagnosis.context import Context
from sim.effects.override import parse_airframe
from sim.effects.recording import (
    apply_recording_effects,
    board_rotation,
    misaligned_board,
    realigned_board,
)
from sim.rotations import quat_to_rotmat


def _hover_cols(n: int = 5, yaw_rad: float = 0.7) -> dict[str, np.ndarray]:
    q = np.array([math.cos(yaw_rad / 2), 0.0, 0.0, math.sin(yaw_rad / 2)])
    cols = {"t_s": np.arange(n) * 0.01}
    for j, c in enumerate("wxyz"):
        cols[f"q_WB_{c}"] = np.full(n, q[j])
    for c, v in zip("xyz", (0.0, 0.0, 9.81), strict=True):
        cols[f"acc_B_mps2_{c}"] = np.full(n, v)
    for c, v in zip("xyz", (0.1, -0.2, 0.3), strict=True):
        cols[f"w_B_radps_{c}"] = np.full(n, v)
    return cols


def test_hover_specific_force_in_the_tilted_board_matches_the_hand_formula() -> None:
    phi, th = math.radians(2.0), math.radians(5.7)
    out = misaligned_board(_hover_cols(), phi, th)
    f = np.array([out[f"acc_B_mps2_{c}"][0] for c in "xyz"])
    expect = 9.81 * np.array([-math.sin(th) * math.cos(phi), math.sin(phi),
                              math.cos(th) * math.cos(phi)])  # fmt: skip
    assert f == pytest.approx(expect, abs=1e-12)
    # gravity seen through the recorded attitude is the recorded specific force
    q = np.array([out[f"q_WB_{c}"][0] for c in "wxyz"])
    R_WL = quat_to_rotmat(q[None, :])[0]
    assert R_WL.T @ np.array([0.0, 0.0, 9.81]) == pytest.approx(f, abs=1e-12)
    # rates are the same vector in the rotated frame: |w| unchanged, R_BL w_L = w_B
    w = np.array([out[f"w_B_radps_{c}"][0] for c in "xyz"])
    assert board_rotation(phi, th) @ w == pytest.approx([0.1, -0.2, 0.3], abs=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-3.0, 3.0))
def test_realigned_board_is_the_exact_inverse(phi: float, th: float, yaw: float) -> None:
    cols = _hover_cols(yaw_rad=yaw)
    back = realigned_board(misaligned_board(cols, phi, th), phi, th)
    for k, v in cols.items():
        assert back[k] == pytest.approx(v, abs=1e-12), k


def test_misalignment_is_a_recording_effect_of_the_airframe_file() -> None:
    spec = parse_airframe({
        "format": "twin-airframe", "version": 1, "base": "white",
        "recording": {"thrust_axis_misalignment": {"roll_rad": 0.03, "pitch_rad": -0.05}},
    })  # fmt: skip
    out = apply_recording_effects(_hover_cols(), spec.recording)
    assert out["acc_B_mps2_x"][0] == pytest.approx(-9.81 * math.sin(-0.05) * math.cos(0.03))
    assert spec.fx() is None  # nothing changes in the plant


def _ctx(pred: np.ndarray) -> Context:
    n = pred.shape[0]
    return Context(
        t_s=np.arange(n) * 0.01, dt_s=0.01, mass_kg=1.0, J_B=np.ones(3), w_B=np.zeros((n, 3)),
        dw_B=np.zeros((n, 3)), C=np.zeros((n, cm.NC, 6)), weights=np.zeros(cm.NC), pred=pred,
        implied=pred, rotor_rate_term=np.zeros((n, 6)), dpred_dwind=np.zeros((n, 6, 3)),
        alpha_dot=np.zeros(n), battery_V=None, battery_A=None, battery_V_ref=None,
        rotor_source="rotor_radps", has_wing=False, has_hforce=False, force_source="test",
    )  # fmt: skip


def test_regressor_of_a_thrust_is_thrust_times_the_sideways_unit_vectors() -> None:
    T = np.linspace(5.0, 12.0, 50)
    pred = np.zeros((50, 6))
    pred[:, 2] = T
    X = BY_ID["thrust_axis_misalignment"].regressor(_ctx(pred))
    assert X is not None and X.shape == (50, 6, 2)
    assert X[:, 1, 0] == pytest.approx(T)  # roll: +T e_y
    assert X[:, 0, 1] == pytest.approx(-T)  # pitch: -T e_x
    assert np.abs(X[:, 2:, :]).max() == 0.0


def test_least_squares_on_the_exact_rotation_recovers_small_angles() -> None:
    # loads rotated exactly (R_BL^T F); the first-order regressor recovers the angles to
    # second order (|error| < tilt^2)
    rng = np.random.default_rng(3)
    F = np.column_stack([rng.normal(0, 1, 200), rng.normal(0, 1, 200), rng.uniform(5, 12, 200)])
    pred = np.hstack([F, np.zeros((200, 3))])
    phi, th = 0.02, -0.03
    implied = F @ board_rotation(phi, th)  # rows: (R^T F)^T
    X = BY_ID["thrust_axis_misalignment"].regressor(_ctx(pred))
    assert X is not None
    r = (implied - F).reshape(-1)
    A = X[:, :3, :].reshape(-1, 2)
    est = np.linalg.lstsq(A, r, rcond=None)[0]
    assert est == pytest.approx([phi, th], abs=(0.03**2))
