"""Sampled turbulence: exact discretisation, variance within 5 % of sigma^2 and Welch PSD
within 1 dB of the analytic spectra over the resolved band, gusts and the mean profile.

Record lengths are chosen so that 5 % is at least 4 standard errors of the variance
(relative s.e. sqrt(2 tau / T), tau = L / V); the Welch bands hold >= 8 bins of >= 20
segments, so 1 dB is several standard deviations of a band estimate.
"""

import math

import numpy as np
import pytest

from missions.scenarios.schema import WindScenario
from sim.wind import kernel
from sim.wind.build import FlightConditions, build_wind, mean_parameters
from sim.wind.check import check_turbulence
from sim.wind.discretise import lyapunov_form, van_loan
from sim.wind.forms import DRYDEN_8785C, NOISE_INTENSITY, mil_model
from sim.wind.gusts import Gust, gust_profile
from sim.wind.mil import scales_8785c


def scenario(model="dryden-mil-f-8785c", **turb):
    t = {"model": model, **turb}
    if not model.startswith("kaimal") and "w20_kt" not in t:
        t["intensity"] = "light"
    return WindScenario.model_validate({"version": 1, "name": "t", "turbulence": t})


@pytest.mark.parametrize(
    "model", ["dryden-mil-f-8785c", "dryden-mil-hdbk-1797", "von-karman-mil-hdbk-1797"]
)
def test_variance_and_psd_of_mil_models(model):
    # GIVEN light turbulence at 50 m (sigma_u = 1.23, sigma_w = 0.772 m/s), V = 30 m/s:
    # tau_u = 202 / 30 = 6.7 s; over T = 1e5 s the variance s.e. is sqrt(13.5/1e5) = 1.2 %
    cond = FlightConditions(50.0, 30.0, 1.0e5, 0.02)
    r = check_turbulence(scenario(model), cond, np.random.default_rng(7))
    # THEN the sample variance is within 5 % of sigma^2 and the PSD within 1 dB
    assert r.expected_sigma["u"] == pytest.approx(1.23, abs=0.005)
    assert r.expected_sigma["w"] == pytest.approx(0.772, abs=0.001)
    for c in "uvw":
        assert abs(r.variance_rel_error[c]) < 0.05, (c, r.variance_rel_error)
        assert r.psd_max_dev_db[c] < 1.0, (c, r.psd_max_dev_db)
    assert len(r.bands) >= 10


def test_psd_at_the_physics_step_including_rotational_components():
    # GIVEN the 1 kHz physics step and V = 50 m/s (tau_u = 4 s: segments of 131 s)
    cond = FlightConditions(50.0, 50.0, 4000.0, 1e-3)
    r = check_turbulence(scenario(), cond, np.random.default_rng(3))
    # THEN over 0.03-50 Hz every component, p, q, r included, is within 1 dB
    assert r.band_hz[1] == pytest.approx(50.0)
    for c in "uvwpqr":
        assert r.psd_max_dev_db[c] < 1.0, (c, r.psd_max_dev_db)
    # and p, q, r (tau of 0.02-1 s) are within 5 % of their filters' variance
    for c in "pqr":
        assert abs(r.variance_rel_error[c]) < 0.05, (c, r.variance_rel_error)


def test_kaimal_variance_and_psd():
    # class B, V_hub 8 m/s at 90 m: sigma_1 = 1.624 m/s, L_1 = 340 m; V = 10 m/s, tau_u = 34 s
    # T = 3e5 s: s.e. sqrt(68/3e5) = 1.5 %
    s = scenario("kaimal-iec-61400-1", turbine_class="B", hub_speed_mps=8.0, hub_height_m=90.0)
    r = check_turbulence(s, FlightConditions(90.0, 10.0, 3.0e5, 0.1), np.random.default_rng(5))
    assert r.expected_sigma["u"] == pytest.approx(1.624)
    for c in "uvw":
        assert abs(r.variance_rel_error[c]) < 0.05, (c, r.variance_rel_error)
        assert r.psd_max_dev_db[c] < 1.0, (c, r.psd_max_dev_db)


def test_unit_noise_mistake_would_be_caught():
    # The common mistake (unit-PSD noise with the pi-form gains) scales sigma by 0.564:
    # the stationary variance of our discretised filter is sigma^2, not 0.318 sigma^2.
    s = scales_8785c(50.0, 7.7)
    ss = mil_model(DRYDEN_8785C, s, 10.0, 0.7, rotational=False)
    from sim.wind.discretise import discretise

    cov = discretise(ss, 1e-3).stationary_output_covariance()
    assert cov[0, 0] == pytest.approx(s.sigma_u_mps**2, rel=1e-9)
    # second method: the continuous Lyapunov equation A P + P A^T + pi B B^T = 0 (the
    # pi-form gains need white noise of intensity pi), solved by scipy, gives sigma_u^2 too;
    # with unit intensity it would give sigma_u^2 / pi, the mistake
    from scipy.linalg import solve_continuous_lyapunov

    P = solve_continuous_lyapunov(ss.A, -math.pi * ss.B @ ss.B.T)
    assert (ss.C @ P @ ss.C.T)[0, 0] == pytest.approx(s.sigma_u_mps**2, rel=1e-9)
    P1 = solve_continuous_lyapunov(ss.A, -ss.B @ ss.B.T)
    assert (ss.C @ P1 @ ss.C.T)[0, 0] == pytest.approx(s.sigma_u_mps**2 / math.pi, rel=1e-9)
    assert NOISE_INTENSITY * (ss.C @ P1 @ ss.C.T)[0, 0] == pytest.approx(s.sigma_u_mps**2)


def test_van_loan_and_lyapunov_form_agree():
    ss = mil_model(DRYDEN_8785C, scales_8785c(20.0, 8.0), 10.0, 0.7)
    Qc = NOISE_INTENSITY * ss.B @ ss.B.T
    for h in (1e-3, 0.05):
        a1, q1 = van_loan(ss.A, Qc, h)
        a2, q2 = lyapunov_form(ss.A, Qc, h)
        np.testing.assert_allclose(a1, a2, rtol=1e-10, atol=1e-14)
        # the Lyapunov form loses ~log10(tau/h) digits to cancellation: agree to 1e-4
        np.testing.assert_allclose(q1, q2, rtol=1e-4, atol=1e-9 * np.abs(q1).max())


def test_one_minus_cosine_gust_shape():
    # GIVEN a 4 m/s, 20 m gust convected at 10 m/s starting at 1 s: it lasts 2 s
    g = Gust(4.0, 20.0, (0.0, 1.0, 0.0), 1.0)
    t = np.array([0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5])
    v = gust_profile(g, t, 10.0)
    # THEN v = 2 (1 - cos(2 pi x / 20)) with x = 10 (t - 1): 0, 0, 2, 4, 2, 0, 0
    np.testing.assert_allclose(v, [0, 0, 2, 4, 2, 0, 0], atol=1e-12)
    ramp = gust_profile(Gust(4.0, 20.0, (1.0, 0.0, 0.0), 1.0, "ramp"), t, 10.0)
    # ramp form: v = 2 (1 - cos(pi x / 20)) up to x = 20, then 4
    c1, c3 = math.cos(math.pi / 4), math.cos(3 * math.pi / 4)
    np.testing.assert_allclose(ramp, [0, 0, 2 * (1 - c1), 2, 2 * (1 - c3), 4, 4], atol=1e-12)


def test_power_and_log_profiles_in_the_kernel():
    base = {"version": 1, "name": "m"}
    p = mean_parameters(
        WindScenario.model_validate({**base, "mean": {"speed_mps": 5.0, "profile": "power",
                                                      "shear_exponent": 0.2}})
    )  # fmt: skip
    # U(40) = 5 (40/10)^0.2 = 6.598 m/s
    assert kernel.mean_speed_at(p, 40.0) == pytest.approx(5.0 * 4.0**0.2)
    lg = mean_parameters(
        WindScenario.model_validate({**base, "mean": {"speed_mps": 5.0, "profile": "log",
                                                      "roughness_length_m": 0.1}})
    )  # fmt: skip
    # U(40) = 5 ln(400) / ln(100) = 6.505 m/s; below the 0.5 m floor U is U(0.5)
    assert kernel.mean_speed_at(lg, 40.0) == pytest.approx(5 * math.log(400) / math.log(100))
    assert kernel.mean_speed_at(lg, 0.0) == kernel.mean_speed_at(lg, 0.5)


def test_same_seed_same_wind_and_gusts_do_not_change_turbulence():
    cond = FlightConditions(10.0, 10.0, 20.0, 1e-3)
    s = scenario()
    a, _ = build_wind(s, cond, np.random.default_rng(11))
    b, _ = build_wind(s, cond, np.random.default_rng(11))
    c, _ = build_wind(s, cond, np.random.default_rng(12))
    assert np.array_equal(a.seq, b.seq)
    assert not np.array_equal(a.seq, c.seq)
    with_gust = WindScenario.model_validate(
        {**s.model_dump(), "gusts": [{"amplitude_mps": 3.0, "length_m": 20.0, "start_s": 5.0}]}
    )
    d, _ = build_wind(with_gust, cond, np.random.default_rng(11))
    t = np.arange(a.seq.shape[0]) * 1e-3
    outside = (t < 5.0) | (t > 7.0)
    assert np.array_equal(d.seq[outside], a.seq[outside])
    assert np.max(d.seq[:, 0] - a.seq[:, 0]) == pytest.approx(3.0, abs=1e-6)


@pytest.mark.parametrize("n_ulps", [-3, -1, 0, 1, 3])
@pytest.mark.parametrize(("duration_s", "dt_s", "n"), [(0.1 + 0.2, 0.01, 31), (51.53, 1e-3, 51531)])
def test_a_whole_number_of_steps_gives_its_samples_whatever_the_last_bit(
    n_ulps, duration_s, dt_s, n
):
    # GIVEN a flight of a whole number of physics steps up to rounding (0.30000000000000004 s
    # at 10 ms: 30 steps; 51.53 s at 1 ms: 51530), nudged a few ulps; THEN the wind has one
    # sample per step boundary, 31 and 51531 by hand, never one more
    d = duration_s
    for _ in range(abs(n_ulps)):
        d = float(np.nextafter(d, math.inf if n_ulps > 0 else -math.inf))
    w, _ = build_wind(scenario(), FlightConditions(10.0, 10.0, d, dt_s), np.random.default_rng(1))
    assert w.seq.shape[0] == n


DISCRETISE_IN_A_NEW_PROCESS = """
import hashlib, json
from sim.wind.discretise import discretise
from sim.wind.forms import DRYDEN_8785C, mil_model
from sim.wind.mil import scales_8785c
f = discretise(mil_model(DRYDEN_8785C, scales_8785c(30.0, 7.7), 10.0, 0.7), 1e-3)
arrays = (f.Ad, f.L, f.C, f.L0)
print(json.dumps([[a.flags.c_contiguous for a in arrays],
                  [hashlib.sha256(a.tobytes()).hexdigest() for a in arrays]]))
"""


def test_a_memoized_filter_is_the_computed_one_bit_for_bit(tmp_path):
    # GIVEN two fresh processes sharing an empty memo directory: the first computes the
    # filter (scipy.linalg) and stores it, the second reads it back
    import json
    import os
    import subprocess
    import sys

    env = {**os.environ, "TWIN_MEMO_DIR": str(tmp_path)}

    def run() -> list:
        out = subprocess.run(
            [sys.executable, "-c", DISCRETISE_IN_A_NEW_PROCESS],
            capture_output=True, text=True, check=True, env=env,
        )  # fmt: skip
        return json.loads(out.stdout.strip().splitlines()[-1])

    computed = run()
    assert any(tmp_path.iterdir())  # the first process stored it
    read_back = run()
    # THEN both give the same matrices, bit for bit, all in C order (one compiled layout)
    assert read_back == computed
    assert computed[0] == [True, True, True, True]
