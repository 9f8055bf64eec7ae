"""The diagnosis loop on twin flights with concealed effects (the tool is never told).

Each concealed effect uses the same parameterisation in the plant and in the catalogue
(sim.effects.layout), so the fitted parameter must recover the concealed magnitude; a clean
flight must give no finding; an effect outside the catalogue must come out unexplained.
"""

from __future__ import annotations

import numpy as np
import pytest

from missions.compile import compile_mission
from sim.annular.params import white
from sim.annular.simulate import FlightOptions, simulate
from sim.diagnosis.catalogue import CATALOGUE
from sim.diagnosis.diagnose import diagnose
from sim.diagnosis.explain import Design, select
from sim.diagnosis.locate import locate
from sim.diagnosis.models import AnnularNominal
from sim.diagnosis.proof import Case, _mission, run_case
from sim.effects.fly import fly_spec
from sim.effects.override import builtin, parse_airframe
from sim.recording import Recording, make_metadata

REQUIRED_IDS = {
    "rotor_h_force", "rotor_rolling_moment", "rotor_pitching_moment", "rotor_drag", "body_drag",
    "steady_wind", "mass_error", "inertia_error", "com_offset", "thrust_coefficient_error",
    "torque_coefficient_error", "motor_lag", "wing_lift_error", "wing_drag_error",
    "wing_moment_error", "aero_hysteresis", "ground_effect", "slipstream_on_wing",
    "battery_sag", "imu_bias", "imu_bias_x", "imu_bias_y", "imu_bias_z", "sensor_latency",
    "thrust_axis_misalignment", "rotor_flapping_moment", "rotor_drag_per_axis",
    "arm_length_error", "thrust_exponent_error", "rotor_thrust_error",
    "surface_effectiveness_error",
}  # fmt: skip


def test_catalogue_has_every_required_effect_with_equation_and_sentence() -> None:
    ids = {e.id for e in CATALOGUE}
    assert REQUIRED_IDS <= ids
    for e in CATALOGUE:
        assert e.equation and e.sentence.endswith(".") and e.separate_by


def test_nominal_loads_reproduce_the_plant_on_noise_free_data() -> None:
    """Same model, ideal sensors, no aeroelastic noise: the force residual is rounding only
    (the recording's specific force comes from the same loads), and the moment residual is
    the Savitzky-Golay derivative error of the body rates."""
    p = white()
    m = _mission("line")
    ref = compile_mission(m, p.envelope)
    res = simulate(p, ref, FlightOptions(aeroelastic_noise=False), np.random.default_rng(0))
    meta = make_metadata(airframe="white", n_rotors=4, software_version="t", record_rate_hz=100)
    rec = Recording.from_columns(meta, {k: v for k, v in res.columns.items()})
    L = locate(rec, AnnularNominal(builtin("white")))
    F_scale = p.mass_kg * p.g_mps2
    assert np.max(np.abs(L.residual[:, :3])) < 1e-5 * F_scale
    # moments: the 0.11 s cubic window misses the fast part of the rate loop (the 500 Hz
    # controller's damping acts within a few ms), which is zero-mean over the 1 s low-pass
    # the diagnosis judges significance on: there it is a few % of the implied moment
    rms_m = np.sqrt(np.mean(L.residual_lp[:, 3:] ** 2))
    assert rms_m < 0.03 * np.sqrt(np.mean(L.ctx.implied[:, 3:] ** 2))


@pytest.mark.parametrize(
    "case",
    [
        Case("white", "line", None, {"mass_error": {"delta": 0.08}}),
        Case("blue", "line", None, {"com_offset": {"r_y_m": 0.01}}),
        Case("white", "line", None, recording={"steady_wind": {"v_x_mps": -2.0}}),
        Case("blue", "line", "light", {"wing_drag_error": {"delta": 0.3}}, sensors="ekf"),
    ],
    ids=lambda c: c.concealed,
)
def test_concealed_effect_is_named_first_and_its_magnitude_recovered(case: Case) -> None:
    row = run_case(case)
    assert row["ok"], row
    src = case.effects.get(case.concealed) or case.recording[case.concealed]
    for k, v in src.items():
        assert row["fitted"][k] == pytest.approx(v, rel=0.1, abs=0.02 * abs(v) + 1e-3)
    assert row["nrmse_reduction"] > 0.5


def test_clean_flight_gives_no_finding() -> None:
    row = run_case(Case("blue", "line", "light", sensors="sensors", seed=5, kind="clean"))
    assert row["ok"] and row["named"] is None


def test_effect_outside_the_catalogue_is_unexplained_with_its_location() -> None:
    row = run_case(Case("white", "line", None, {"bent_rotor_axis": {"tilt_rad": 0.05, "rotor": 0}},
                        kind="unexplained"))  # fmt: skip
    assert row["named"] is None
    assert "moment_z" in row["unexplained_axes"]  # r x (T sin tilt) about k
    assert any("concentrated at" in s for s in row["unexplained_where"])


def test_selection_on_held_out_blocks_is_sparse() -> None:
    """Residual = 0.3 x_a + noise with a second, unrelated candidate: only a is selected;
    pure noise selects nothing."""
    rng = np.random.default_rng(3)
    N = 3000
    t = np.arange(N) * 0.01
    xa = np.zeros((N, 6, 1))
    xa[:, 0, 0] = np.sin(0.7 * t)
    xb = np.zeros((N, 6, 1))
    xb[:, 2, 0] = np.cos(1.3 * t)
    y = 0.3 * xa[:, :, 0] + 0.1 * rng.standard_normal((N, 6))
    chunk = (t // 2.0).astype(np.int64)
    nch = int(chunk.max()) + 1
    folds = np.minimum(np.arange(nch) * 5 // nch, 4)
    d = Design(y, {"wing_lift_error": xa, "wing_drag_error": xb}, chunk, folds)
    sel = select(d, True, np.full(6, 0.05))
    assert sel.ids == ["wing_lift_error"]
    d0 = Design(
        0.1 * rng.standard_normal((N, 6)),
        {"wing_lift_error": xa, "wing_drag_error": xb},
        chunk,
        folds,
    )
    assert select(d0, True, np.full(6, 0.05)).ids == []


def test_diagnosis_json_has_the_contract_keys() -> None:
    spec = parse_airframe({"format": "twin-airframe", "version": 1, "base": "white",
                           "effects": {"rotor_h_force": {"delta": 0.3}}})  # fmt: skip
    f = fly_spec(_mission("line"), spec, seed=2)
    r = diagnose(f.recording, AnnularNominal(builtin("white"))).result
    for k in ("findings", "unexplained", "nrmse_before", "nrmse_after", "heldout"):
        assert k in r
    f0 = r["findings"][0]
    for k in ("effect", "axes", "parameters", "ci95", "variance_explained"):
        assert k in f0
    lo, hi = f0["ci95"]["delta"]
    assert lo < f0["parameters"]["delta"] < hi
    assert (
        r["prediction_1s"]["after"]["velocity_rms_mps"]
        < r["prediction_1s"]["before"]["velocity_rms_mps"]
    )
