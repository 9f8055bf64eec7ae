"""The twin's feedback changes on the delta wing's mission plans (sim.delta.mission.
twin_feedback) and the propeller floor of the compiled controller (sim.delta.closed_loop,
item 4 of its docstring).

The thesis's decoupled PIDs all cross over at ~36 rad/s (seed 001 Sec. 5.1.2); along the
nose axis that is a position loop of ~20 propeller-command units per metre in hover, so a
few centimetres of climb overshoot take both propellers to zero and with them the
slipstream the hovering elevons act in. The twin re-tunes that channel for a fifth of its
crossover and keeps a floor under each propeller command on the hover branch.
"""

from __future__ import annotations

import numpy as np
import pytest

from sim.delta import closed_loop as cl
from sim.delta.mission import PROP_FLOOR_OF_FF, THRUST_CROSSOVER_SCALE, twin_feedback
from sim.delta.model import pack
from sim.delta.mrp import mrp_from_dcm
from sim.delta.params import DeltaParams
from sim.delta.plan import CONTROL_RATE_HZ, DeltaPlan, hover_plan


def _hold(p: DeltaParams) -> DeltaPlan:
    """A still-air 10 s hover at 10 m (NED D = -10), the thesis's design."""
    wp = np.array([[0.0, 0.0, -10.0, 0.0], [0.0, 0.0, -10.0, 0.0]])
    return hover_plan(p, wp, np.array([1.0, 2.0]), 10.0, True, "hover")


def _props_after_one_step(p: DeltaParams, row: np.ndarray, dz_up_m: float) -> np.ndarray:
    """Propeller commands of one control step at the row's own state, ``dz_up_m`` above."""
    M = pack(p)
    x = np.zeros(12)
    x[0:3] = row[cl.R_P : cl.R_P + 3]
    x[2] -= dz_up_m  # NED: up is -D
    # the reference attitude as the state's MRP (R_o^b = R_bo^T)
    R_bo = row[cl.R_RBO : cl.R_RBO + 9].reshape(3, 3)
    x[6:9] = mrp_from_dcm(R_bo.T)
    cs = np.zeros(cl.N_MEM)
    u, e, Rc, v0 = np.zeros(4), np.zeros(4), np.zeros(9), np.zeros(4)
    cl.control_step(M, x, row, 1.0 / CONTROL_RATE_HZ, cs, u, e, Rc, v0, np.zeros(3))
    return u[2:4].copy()


def test_the_floor_keeps_the_slipstream_when_the_wing_is_too_high() -> None:
    # GIVEN the hover plan's row (feedforward ~0.4986 per propeller, the hover trim) and the
    # wing 2 m above it, at rest, with the twin's thrust re-tune (0.8 command units per
    # metre: still more than the whole feedforward at 2 m)
    p = DeltaParams()
    plan = twin_feedback(_hold(p))
    row = plan.ref[2500].copy()
    ff = row[cl.R_UFF + 2 : cl.R_UFF + 4]
    assert ff == pytest.approx(0.4986, abs=2e-3)
    assert row[cl.R_TFLOOR] == PROP_FLOOR_OF_FF  # the hover branch: blend weight 1
    # WHEN one control step without the floor THEN both propellers are cut to the minimum
    no_floor = row.copy()
    no_floor[cl.R_TFLOOR] = 0.0
    assert _props_after_one_step(p, no_floor, 2.0) == pytest.approx([p.prop_cmd_min] * 2)
    # WHEN with the floor THEN each keeps 0.8 of its feedforward, exactly
    assert _props_after_one_step(p, row, 2.0) == pytest.approx(PROP_FLOOR_OF_FF * ff, rel=1e-12)
    # AND 2 m too low the feedback asks for more than the feedforward: the floor is idle
    low = _props_after_one_step(p, row, -2.0)
    assert (low > ff).all()
    assert low == pytest.approx(_props_after_one_step(p, no_floor, -2.0), rel=1e-12)


def test_twin_feedback_retunes_the_thrust_channel_and_floors_the_hover_branch() -> None:
    # GIVEN the thesis's hover plan with its blend weight set to a ramp 1 -> 0 (a flare's end
    # read backwards: hover branch to wing-borne)
    p = DeltaParams()
    plan = _hold(p)
    n = plan.ref.shape[0]
    plan.ref[:, cl.R_BLEND] = np.linspace(1.0, 0.0, n)
    before = plan.ref.copy()
    # WHEN the twin's changes are applied
    twin = twin_feedback(plan)
    # THEN the plan given is untouched and the new one differs only in the thrust PID and
    # the floor: K_P x s^2, K_I x s^3, K_D x s with s = 0.2 (the inertia rule of
    # sim.delta.plan.retune_pitch), the floor 0.8 x the blend weight
    assert np.array_equal(plan.ref, before)
    s = THRUST_CROSSOVER_SCALE
    assert s == 0.2 and PROP_FLOOR_OF_FF == 0.8
    r = twin.ref
    assert r[:, cl.R_KP] == pytest.approx(before[:, cl.R_KP] * 0.04, rel=1e-12)
    assert r[:, cl.R_KI] == pytest.approx(before[:, cl.R_KI] * 0.008, rel=1e-12)
    assert r[:, cl.R_KD] == pytest.approx(before[:, cl.R_KD] * 0.2, rel=1e-12)
    assert r[:, cl.R_TFLOOR] == pytest.approx(0.8 * np.linspace(1.0, 0.0, n), abs=1e-15)
    changed = np.zeros(cl.N_REF, dtype=bool)
    changed[[cl.R_KP, cl.R_KI, cl.R_KD, cl.R_TFLOOR]] = True
    assert np.array_equal(r[:, ~changed], before[:, ~changed])


def test_the_floor_rises_to_the_feedforward_while_an_elevon_saturates() -> None:
    # GIVEN the same hover row and the wing 2 m above it (the thrust loop wants less than
    # the 0.8 floor), and now also pitched 25 deg about its span axis y_B away from the
    # reference attitude (the pitch loop's demand far beyond the 30 deg of elevon)
    p = DeltaParams()
    row = twin_feedback(_hold(p)).ref[2500].copy()
    ff = row[cl.R_UFF + 2 : cl.R_UFF + 4]
    M = pack(p)
    x = np.zeros(12)
    x[0:3] = row[cl.R_P : cl.R_P + 3]
    x[2] -= 2.0
    R_bo = row[cl.R_RBO : cl.R_RBO + 9].reshape(3, 3)
    a = np.radians(25.0)
    R_y = np.array([[np.cos(a), 0.0, np.sin(a)], [0.0, 1.0, 0.0], [-np.sin(a), 0.0, np.cos(a)]])
    x[6:9] = mrp_from_dcm((R_bo @ R_y).T)
    cs = np.zeros(cl.N_MEM)
    u, e, Rc, v0 = np.zeros(4), np.zeros(4), np.zeros(9), np.zeros(4)
    # WHEN one control step (the elevon rate limit is measured from the feedforward, so the
    # first step's deflection is rate-limited; the demand is what saturates)
    cl.control_step(M, x, row, 1.0 / CONTROL_RATE_HZ, cs, u, e, Rc, v0, np.zeros(3))
    # THEN the attitude error is the 25 deg, and each propeller is held at its full
    # feedforward (PROP_FLOOR_SATURATED_OF_FF = 1), not at 0.8 of it
    assert np.degrees(np.linalg.norm(e[1:4])) == pytest.approx(25.0, abs=0.5)
    assert cl.PROP_FLOOR_SATURATED_OF_FF == 1.0
    assert u[2:4] == pytest.approx(ff, rel=1e-12)
    # AND without the twin's floor (R_TFLOOR = 0, the thesis's rows) nothing is raised
    row[cl.R_TFLOOR] = 0.0
    cs[:] = 0.0
    cl.control_step(M, x, row, 1.0 / CONTROL_RATE_HZ, cs, u, e, Rc, v0, np.zeros(3))
    assert u[2:4] == pytest.approx([p.prop_cmd_min] * 2)
