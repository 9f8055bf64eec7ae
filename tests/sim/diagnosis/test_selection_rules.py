"""The selection rules of docs/diagnosis.md (Selection), each on a synthetic residual and
regressor set whose answer is known by construction:

- per-axis judgement: a large unexplained yaw residual beside a real force effect does not
  push the force effect under the gain gate (it would be under a pooled 5 % gate: checked
  by hand in the test);
- a constant body-fixed offset is fitted beside the effects: offset + drag gives drag with
  its true coefficient (a least-squares fit without the offset, in the test, is > 1.5x off);
- a finding that raises a held-out axis's NRMSE by more than 2 % is refused;
- the "moves with an unexplained residual" rule: a constant offset no longer demotes a
  varying effect, two constants on two axes still do, a force that predicts a moment
  residual through a small lever arm is kept, a sensor effect is not;
- band significance sees a few-Hz residual that the 1 s low-pass averages out;
- "too small to see": a candidate whose plausible magnitude stays under the noise.
"""

from __future__ import annotations

import numpy as np
import pytest

from sim.diagnosis.bands import band_z
from sim.diagnosis.diagnose import _cross_axis, too_small
from sim.diagnosis.explain import (
    K_FOLDS,
    MIN_GAIN,
    OFFSET_FORCE,
    Design,
    add_offsets,
    fit_theta,
    select,
)
from sim.diagnosis.signals import lowpass

N = 3000
DT = 0.01
T = np.arange(N) * DT
LP = np.full(6, 0.05)  # noise level of the low-passed residual, scaled units


def _design(y: np.ndarray, X: dict[str, np.ndarray], offsets: bool = True) -> Design:
    chunk = (T // 2.0).astype(np.int64)
    nch = int(chunk.max()) + 1
    folds = np.minimum(np.arange(nch) * K_FOLDS // nch, K_FOLDS - 1)
    d = Design(y, X, chunk, folds, bounds={"rotor_drag": 10.0})
    if offsets:
        add_offsets(d)
    return d


def _drag_regressor(vx: np.ndarray, vy: np.ndarray) -> np.ndarray:
    x = np.zeros((N, 6, 1))
    x[:, 0, 0] = -vx
    x[:, 1, 0] = -vy
    return x


def test_big_unexplained_yaw_does_not_hide_a_real_drag_force() -> None:
    """GIVEN a drag force on x, y (k = 0.3) and a 25x larger yaw residual no candidate
    explains WHEN selected THEN rotor_drag is named with its coefficient, although its share
    of the pooled sum of squares is under the old pooled 5 % gate."""
    rng = np.random.default_rng(1)
    vx, vy = np.sin(0.7 * T), np.cos(0.45 * T)
    k = 0.3
    y = 0.1 * rng.standard_normal((N, 6))
    y[:, 0] += -k * vx
    y[:, 1] += -k * vy
    y[:, 5] += 3.0 * np.sin(0.23 * T + 0.4) + 2.0 * np.sin(1.1 * T)
    # hand calculation: drag's share of the pooled sum of squares
    share = (k**2 * (np.sum(vx**2) + np.sum(vy**2))) / np.sum(y**2)
    assert share < MIN_GAIN
    tq = np.zeros((N, 6, 1))
    tq[:, 5, 0] = np.cos(0.05 * T)  # a yaw candidate with the wrong shape
    d = _design(y, {"rotor_drag": _drag_regressor(vx, vy), "torque_coefficient_error": tq})
    sel = select(d, True, LP)
    assert "rotor_drag" in sel.ids
    th = fit_theta(d, sel.fitted)["rotor_drag"][0]
    assert th == pytest.approx(k, rel=0.05)


def test_constant_offset_and_drag_give_drag_with_its_true_coefficient() -> None:
    """GIVEN a lateral constant body-fixed offset (-1.19, -0.28) plus drag on a flight with
    a mean body velocity WHEN selected THEN drag is named and an offset fitted beside it;
    the drag coefficient is within 1.5x of the truth, where drag alone fits it > 1.5x off."""
    rng = np.random.default_rng(2)
    vx = 2.0 + np.sin(0.5 * T)
    vy = 1.0 + 0.8 * np.cos(0.3 * T)
    k = 0.15
    y = 0.05 * rng.standard_normal((N, 6))
    y[:, 0] += -k * vx - 1.19
    y[:, 1] += -k * vy - 0.28
    X = {"rotor_drag": _drag_regressor(vx, vy)}
    a = X["rotor_drag"].reshape(N * 6, 1)
    k_alone = float(np.linalg.lstsq(a, y.reshape(-1), rcond=None)[0][0])
    assert k_alone > 1.5 * k  # the premise: drag alone absorbs the offset
    d = _design(y, X)
    sel = select(d, True, LP)
    assert sel.ids == ["rotor_drag"]
    assert OFFSET_FORCE in sel.offsets
    th = fit_theta(d, sel.fitted)
    assert k / 1.5 < th["rotor_drag"][0] < 1.5 * k
    assert th[OFFSET_FORCE][:2] == pytest.approx([-1.19, -0.28], abs=0.05)


def _leaky(s2_gain: float) -> tuple[Design, float]:
    rng = np.random.default_rng(3)
    s = np.sin(0.6 * T)
    s2 = np.sign(np.sin(0.17 * T))  # unrelated to anything on force_y
    y = 0.1 * rng.standard_normal((N, 6))
    y[:, 0] += 0.3 * s
    x = np.zeros((N, 6, 1))
    x[:, 0, 0] = s
    x[:, 1, 0] = s2_gain * s2
    return _design(y, {"wing_lift_error": x}, offsets=False), float(np.sum(y[:, 1] ** 2))


def test_a_finding_that_raises_a_held_out_axis_is_refused() -> None:
    """GIVEN a candidate that explains force_x but carries a wrong-shaped force_y column
    WHEN selected THEN it is refused (force_y held-out NRMSE up > 2 %, by an added error
    above the noise level of the low-passed residual); without the force_y column the same
    candidate is accepted."""
    d, ss_y = _leaky(0.3)
    # the noise level of the 1 s low-passed white noise (sigma 0.1), measured on a sample
    lp = float(
        np.sqrt(np.mean(lowpass(0.1 * np.random.default_rng(9).standard_normal(N), DT) ** 2))
    )
    assert 0.005 < lp < 0.02  # ~ sigma * sqrt(noise gain of a 101-sample quadratic fit)
    # hand calculation of the fit: theta = <x, y> / <x, x> = 0.3 (N/2) / (N/2 + 0.09 N) ...
    sel = select(d, True, np.full(6, lp))
    assert sel.ids == []
    why = [r["reason"] for s in sel.steps for r in s.get("rejected", s.get("rejected_before", []))]
    assert any("force_y" in w for w in why)
    # ... and the force_y sum of squares it adds: (theta * 0.3)^2 N, > 4 % of force_y's
    th = 0.3 * 0.5 / (0.5 + 0.09)
    assert (th * 0.3) ** 2 * N / ss_y > 1.02**2 - 1
    assert th * 0.3 > 3 * lp  # the added error is above the noise: a worse fit, not noise
    d0, _ = _leaky(0.0)
    assert select(d0, True, np.full(6, lp)).ids == ["wing_lift_error"]


def test_a_change_at_the_noise_floor_of_another_axis_does_not_refuse() -> None:
    """GIVEN the same candidate with a force_y column 10x smaller (added error far under the
    low-pass noise level, though the force_y NRMSE may move by > 2 %) WHEN selected THEN
    accepted: a change at the noise floor is not a worse fit."""
    d, _ = _leaky(0.03)
    assert select(d, True, LP).ids == ["wing_lift_error"]


def _cross(contrib: dict[str, np.ndarray], r_lp: np.ndarray, z: np.ndarray):
    d = _design(np.zeros((N, 6)), {}, offsets=False)
    return _cross_axis(DT, d, contrib, r_lp, z, np.full(6, 0.01))


def test_a_constant_offset_does_not_demote_a_varying_effect() -> None:
    """GIVEN a constant unexplained body-x force offset and a thrust-axis effect whose
    contribution varies (uncentred cosine with the offset 0.94: the old rule demoted it)
    WHEN judged THEN it is kept."""
    c = np.zeros((N, 6))
    c[:, 2] = 1.0 + 0.5 * np.sin(0.5 * T)
    r = np.zeros((N, 6))
    r[:, 0] = 1.19 + 0.001 * np.sin(3.0 * T)
    cos = float(c[:, 2] @ r[:, 0] / np.linalg.norm(c[:, 2]) / np.linalg.norm(r[:, 0]))
    assert cos > 0.9
    demoted, _ = _cross({"thrust_coefficient_error": c}, r, np.array([50, 0, 0, 0, 0, 0.0]))
    assert demoted == []


def test_two_constants_on_two_axes_still_demote() -> None:
    """GIVEN a constant force-x contribution (imu_bias) and a constant unexplained yaw
    residual (a bent rotor axis puts both there) WHEN judged THEN demoted, with the kind of
    missing physics named."""
    c = np.zeros((N, 6))
    c[:, 0] = 0.12
    r = np.zeros((N, 6))
    r[:, 5] = 0.02 + 0.001 * np.sin(0.4 * T)
    demoted, _ = _cross({"imu_bias": c}, r, np.array([0, 0, 0, 0, 0, 12.0]))
    assert [x["effect"] for x in demoted] == ["imu_bias"]
    assert "off the centre of mass" in demoted[0]["missing"]


def test_lever_arm_keeps_a_real_force_and_demotes_a_sensor_effect() -> None:
    """GIVEN a varying force-y contribution and an unexplained moment-x residual equal to
    that force at a 0.05 m lever arm WHEN judged THEN a real load (rotor_drag) is kept with
    a note giving the lever arm; a sensor effect with the same contribution is demoted."""
    c = np.zeros((N, 6))
    c[:, 1] = 0.5 * np.sin(0.4 * T) + 0.3 * np.sin(1.3 * T)
    r = np.zeros((N, 6))
    r[:, 3] = -0.05 * c[:, 1]
    z = np.array([0, 0, 0, 20.0, 0, 0])
    demoted, notes = _cross({"rotor_drag": c}, r, z)
    assert demoted == []
    assert notes[0]["lever_arm_m"] == pytest.approx(-0.05, rel=1e-3)
    demoted, _ = _cross({"imu_bias": c}, r, z)
    assert [x["effect"] for x in demoted] == ["imu_bias"]


def test_a_moment_effect_that_predicts_a_force_residual_is_demoted() -> None:
    c = np.zeros((N, 6))
    c[:, 5] = np.sin(0.4 * T) + 0.5 * np.sin(1.1 * T)
    r = np.zeros((N, 6))
    r[:, 0] = 2.0 * c[:, 5] + 0.3
    demoted, _ = _cross({"torque_coefficient_error": c}, r, np.array([20.0, 0, 0, 0, 0, 0]))
    assert demoted and demoted[0]["heldout_r2"] > 0.99


def test_band_significance_sees_a_few_hz_burst_the_low_pass_misses() -> None:
    """GIVEN white noise (sigma 1) WHEN tested in bands THEN z < 3; GIVEN a 3 Hz residual of
    amplitude 4 during 2 s of every 20 s THEN z > 3 in 1-5 Hz, not in 5-20 Hz. Hand estimate:
    noise power in 1-5 Hz = sigma^2 * 4 Hz / 50 Hz = 0.08; the burst's mean power over the
    flight 0.1 * 4^2 / 2 = 0.8; the quiet windows hold the noise only, so
    z = sqrt((0.08 + 0.8) / 0.08) = 3.3."""
    rng = np.random.default_rng(4)
    n = rng.standard_normal((6000, 1))
    z_noise = [band_z(n, DT, b)[0] for b in ((1.0, 5.0), (5.0, 20.0))]
    assert max(z_noise) < 3.0
    t = np.arange(6000) * DT
    burst = np.where((t % 20.0) < 2.0, 4.0 * np.sin(2 * np.pi * 3.0 * t), 0.0)[:, None]
    z_lo = band_z(n + burst, DT, (1.0, 5.0))[0]
    z_hi = band_z(n + burst, DT, (5.0, 20.0))[0]
    assert z_lo == pytest.approx(3.3, rel=0.25)
    assert z_hi < 3.0


def test_too_small_to_see_lists_an_effect_the_flight_cannot_excite() -> None:
    """GIVEN ground_effect whose regressor at 20 % of its bound (k = 0.6) carries 1 % of
    the noise level and mass_error whose carries 10x WHEN listed THEN only ground_effect,
    with the manoeuvre that would show it."""
    tiny = np.zeros((N, 6, 1))
    tiny[:, 2, 0] = 0.05 * 0.01 / 0.6
    big = np.zeros((N, 6, 1))
    big[:, 2, 0] = 0.05 * 10.0 / 0.1
    d = _design(np.zeros((N, 6)), {"ground_effect": tiny, "mass_error": big}, offsets=False)
    out = too_small(d, LP, [])
    assert [o["effect"] for o in out] == ["ground_effect"]
    assert "hover at several heights" in out[0]["statement"]
    assert out[0]["z_at_reference"] == pytest.approx(0.01, rel=1e-6)
