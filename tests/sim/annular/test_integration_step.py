"""The physics step: RK4 at the 500 Hz control rate is converged, and the aeroelastic noise
(17) keeps its own 1 ms period (23) whatever the physics step.

GIVEN the paper's line and circle (calm air, noise off, so the flights are deterministic)
WHEN they are flown with the physics at 500 Hz (the default: one RK4 step per control
     period) and at 4 kHz (8 steps per period)
THEN the trajectories agree within 10 um and 1e-3 deg over the whole flight, take-off and
     touchdown included: RK4's error (O(h^4)) is far below anything else in the model, so
     the default step costs no fidelity.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from missions.compile import compile_mission
from missions.schema import load_mission
from sim.annular.params import white
from sim.annular.simulate import FlightOptions, simulate


def _fly(mission: str, physics_rate_hz: float, noise: bool, seed: int = 0):
    p = white()
    ref = compile_mission(load_mission(mission), p.envelope)
    opts = FlightOptions(physics_rate_hz=physics_rate_hz, aeroelastic_noise=noise)
    return simulate(p, ref, opts, np.random.default_rng(seed))


@pytest.mark.parametrize("mission", ["missions/line.json", "missions/circle.json"])
def test_500hz_rk4_matches_a_4khz_integration(mission: str) -> None:
    assert FlightOptions().physics_rate_hz == 500.0
    a = _fly(mission, 500.0, noise=False)
    b = _fly(mission, 4000.0, noise=False)
    assert not a.crashed and not b.crashed
    P = np.stack([a.columns[f"p_W_m_{c}"] for c in "xyz"], axis=1)
    P0 = np.stack([b.columns[f"p_W_m_{c}"] for c in "xyz"], axis=1)
    Q = np.stack([a.columns[f"q_WB_{c}"] for c in "wxyz"], axis=1)
    Q0 = np.stack([b.columns[f"q_WB_{c}"] for c in "wxyz"], axis=1)
    assert P.shape == P0.shape
    assert np.max(np.linalg.norm(P - P0, axis=1)) < 10e-6
    d_att_deg = np.degrees(2.0 * np.arccos(np.clip(np.abs(np.sum(Q * Q0, axis=1)), 0.0, 1.0)))
    assert np.max(d_att_deg) < 1e-3


@pytest.mark.parametrize("physics_rate_hz", [500.0, 2000.0])
def test_noise_keeps_its_1ms_discretisation_at_any_physics_step(physics_rate_hz: float) -> None:
    # (23) with T_s = 1 ms, tau = 0.02 s, Var[eta_u] = 100: a = 0.95, stationary
    # std = sqrt(T_s^2 100 / (1 - a^2)) = 0.0320 (a 2 ms Euler step would give 0.0453)
    a = 1.0 - 0.001 / 0.02
    expected = math.sqrt(1e-6 * 100.0 / (1.0 - a * a))
    f = _fly("missions/line.json", physics_rate_hz, noise=True, seed=4)
    for comp in "LDP":
        eta = f.columns[f"eta_wing_{comp}"][100:]
        assert np.std(eta) == pytest.approx(expected, rel=0.06)


def test_same_noise_sequence_at_1khz_and_500hz_physics() -> None:
    # the noise is drawn per 1 ms tick, not per physics step: a record row at t_k holds
    # the noise after tick 2k at either physics rate, so the recorded sequences are equal
    # (the noise does not depend on the state)
    a = _fly("missions/line.json", 500.0, noise=True, seed=7)
    b = _fly("missions/line.json", 1000.0, noise=True, seed=7)
    assert len(a.columns["t_s"]) == len(b.columns["t_s"])
    for comp in "LDP":
        np.testing.assert_array_equal(a.columns[f"eta_wing_{comp}"], b.columns[f"eta_wing_{comp}"])
