"""The delta's in-flight weathervane on the measured air (issue 20,
:func:`sim.delta.closed_loop.weathervane`): the span follows the air the vehicle meets.

Hand geometry. Nose up (x_B up), the reference R_b^o with columns x_B = (0, 0, -1),
y_B = (0, 1, 0) (east), z_B = (1, 0, 0) (north, the belly). Turning it about x_B by d,
``R_x(d)``, moves the span to y' = cos d y_B + sin d z_B; air from azimuth a (NED, from north
toward east) arriving with speed U has the components a_y = U sin a, a_z = U cos a, so it is
edge-on (a_z' = -sin d a_y + cos d a_z = 0) at d = atan(a_z / a_y) = pi/2 - a, folded into
(-pi/2, pi/2]. Physics bound of the closed-loop test: nose up, both elevons at their 30 deg
limit balance about 3.5 m/s of air normal to the wing (docs/delta-model.md "Wind" item 1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.delta import closed_loop as cl
from sim.delta.line_hover import WEATHERVANE_GAIN_PER_S, weathervane_gains
from sim.delta.mission import HOVER_PITCH_CROSSOVER_SCALE
from sim.delta.params import DeltaParams
from sim.delta.plan import hover_plan
from sim.delta.simulate import simulate_plan
from sim.trajectory.phases import PHASE_GROUND, PHASE_HOVER, PHASE_LANDED
from sim.wind.kernel import calm_mean

P = DeltaParams()
NOSE_UP = (0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0)
"""Row-major R_b^o with columns x_B = up (NED (0, 0, -1)), y_B = east, z_B = north."""
DT = 1.0 / 500.0


def _run(air_N: np.ndarray, gain: float, steps: int) -> tuple[np.ndarray, list[float]]:
    cs = np.zeros(cl.N_MEM)
    cs[cl.M_WHAT : cl.M_WHAT + 3] = air_N  # the estimate has settled on the wind
    ds = []
    for _ in range(steps):
        cl.weathervane(NOSE_UP, gain, cs, (0.0, 0.0, 0.0), tuple(air_N), DT)
        ds.append(float(cs[cl.M_WV]))
    return cs, ds


@settings(max_examples=30, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(2.0, 8.0))
def test_span_turns_edge_on_to_the_air_within_rate_and_acceleration(a: float, U: float) -> None:
    """GIVEN air from any azimuth a at 2-8 m/s (full gain) WHEN followed for 20 s THEN d
    reaches the hand edge-on angle pi/2 - a (mod pi) and never moves faster than
    WV_RATE_RADPS nor changes its rate faster than WV_ACCEL_RADPS2."""
    air = np.array([U * math.cos(a), U * math.sin(a), 0.0])
    _cs, ds = _run(air, WEATHERVANE_GAIN_PER_S, 10000)
    want = math.pi / 2 - a
    gap = (ds[-1] - want + math.pi / 2) % math.pi - math.pi / 2
    assert abs(gap) < 1e-3
    rates = np.diff(np.concatenate([[0.0], ds])) / DT
    assert float(np.abs(rates).max()) <= cl.WV_RATE_RADPS * (1 + 1e-9)
    acc = np.diff(np.concatenate([[0.0], rates])) / DT
    assert float(np.abs(acc[1:]).max()) <= cl.WV_ACCEL_RADPS2 * (1 + 1e-6)
    # the nearer edge-on heading: never more than a quarter turn
    assert abs(ds[-1]) <= math.pi / 2 + 1e-3


def test_zero_gain_or_still_air_holds_the_heading() -> None:
    """GIVEN gain 0 (ground rows) or air below WV_MIN_AIR_MPS WHEN stepped THEN d stays 0
    and the reference attitude is returned unchanged."""
    _cs, ds = _run(np.array([3.0, 0.0, 0.0]), 0.0, 100)
    assert max(abs(d) for d in ds) == 0.0
    _cs, ds = _run(np.array([0.5 * cl.WV_MIN_AIR_MPS, 0.0, 0.0]), 1.0, 100)
    assert max(abs(d) for d in ds) == 0.0
    cs = np.zeros(cl.N_MEM)
    assert cl.weathervane(NOSE_UP, 0.0, cs, (0.0, 0.0, 0.0), (3.0, 0.0, 0.0), DT) == NOSE_UP


def test_gains_only_where_the_reference_is_airborne() -> None:
    """GIVEN rows on the ground, landed, in hover below and above 1 m over the rest height
    WHEN the gains are set THEN only the airborne row above 1 m gets the gain."""
    h = np.array([0.1, 10.0, 0.9 + 0.1, 1.2 + 0.1, 10.0])
    ph = np.array([PHASE_GROUND, PHASE_LANDED, PHASE_HOVER, PHASE_HOVER, PHASE_HOVER])
    g = weathervane_gains(h, ph, 0.1)
    assert g.tolist() == [0.0, 0.0, 0.0, WEATHERVANE_GAIN_PER_S, WEATHERVANE_GAIN_PER_S]


def _gust_on_the_belly(peak_mps: float, t0_s: float, rise_s: float, n_s: float):
    """(mean, seq) of a calm forecast and an unforeseen wind toward ENU north (the belly of
    the phi = 0 hover, tests/sim/delta/test_weathervane.py): a half 1-cosine from t0 over
    rise_s to ``peak_mps``, then held; seq rows are physics steps (1 kHz)."""
    t = np.arange(int(n_s * 1000)) / 1000.0
    s = np.clip((t - t0_s) / rise_s, 0.0, 1.0)
    seq = np.zeros((t.size, 6))
    seq[:, 1] = peak_mps * 0.5 * (1.0 - np.cos(math.pi * s))
    return calm_mean(), seq


def _normal_and_span_air(c: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Air (wind minus velocity) along the recorded body z (normal) and y (span), m/s."""
    from sim.rotations import quat_to_rotmat

    q = np.stack([c[f"q_WB_{a}"] for a in "wxyz"], 1)
    air = np.stack([c[f"wind_W_mps_{a}"] - c[f"v_W_mps_{a}"] for a in "xyz"], 1)
    ab = np.array([quat_to_rotmat(q[i]).T @ air[i] for i in range(len(q))])
    return ab[:, 2], ab[:, 1]


@pytest.mark.slow
def test_unforeseen_wind_on_the_belly_beyond_the_elevons_is_turned_edge_on() -> None:
    """GIVEN a hover planned in a calm forecast (heading phi = 0, the missions' hover gains)
    and a wind of 5 m/s on its belly that rises over 3 s from t = 4 s (beyond what the
    elevons hold broadside, ~3.5 m/s) WHEN flown without the weathervane THEN it crashes;
    WITH it (gain on every row) THEN it does not crash, holds its position within 0.5 m,
    and ends with the air along the span: normal component below 0.3 m/s, span component
    the whole 5 m/s (hand geometry: |a| = 5 m/s, the vehicle at rest)."""
    wp = np.array([[0.0, 0.0, -6.0, 0.0], [0.0, 0.0, -6.0, 0.0]])
    mean, seq = _gust_on_the_belly(5.0, 4.0, 3.0, 26.0)
    kw = {"pitch_crossover_scale": HOVER_PITCH_CROSSOVER_SCALE}
    plain = hover_plan(P, wp, np.array([10.0, 20.0]), 25.0, True, "hover", **kw)
    r0 = simulate_plan(P, plain, mean, seq)
    assert r0.crashed
    vaned = hover_plan(P, wp, np.array([10.0, 20.0]), 25.0, True, "hover", **kw)
    vaned.ref[:, cl.R_WV] = WEATHERVANE_GAIN_PER_S
    r1 = simulate_plan(P, vaned, mean, seq)
    assert not r1.crashed, r1.crash_reason
    c = r1.columns
    err = np.sqrt(sum((c[f"p_W_m_{a}"] - c[f"p_ref_W_m_{a}"]) ** 2 for a in "xyz"))
    assert float(err.max()) < 0.5
    n, span = _normal_and_span_air(c)
    late = c["t_s"] > 20.0
    assert float(np.abs(n[late]).max()) < 0.3
    assert float(np.abs(span[late]).min()) == pytest.approx(5.0, abs=0.05)
