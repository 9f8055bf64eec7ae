"""The generic vehicle model of a ``kind: multirotor`` file: new effects, wing plane,
control surfaces and file validation.

Synthetic flights of an X quadrotor: the body rates follow prescribed sinusoids, so the
moment the data imply is ``J dw/dt + w x J w`` (computed here by hand); the rotor commands
are the allocation inverse of the file's own geometry (``F_z = sum T_i``, ``M_x = sum y_i
T_i``, ``M_y = -sum x_i T_i``, ``M_z = -sum s_i k_m T_i``, ``T_i = k x_i^2``) for that
moment minus the concealed effect, written here from its defining formula; the specific
force is the thrust plus the effect's force over the mass, with accelerometer noise. The
tool, given only the file, must name the concealed effect and recover its magnitude.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from sim.diagnosis.diagnose import diagnose
from sim.diagnosis.nominal_generic import GenericFileError, parse_generic
from sim.recording import Recording, make_metadata

ARM = 0.16
POS = np.array([[ARM, -ARM, 0.0], [-ARM, ARM, 0.0], [ARM, ARM, 0.0], [-ARM, -ARM, 0.0]])
SPIN = np.array([1.0, 1.0, -1.0, -1.0])
K_N, K_M, MASS, J = 20.0, 0.016, 1.2, np.array([0.011, 0.011, 0.021])


def quad_file(**extra) -> dict:
    d = {
        "format": "twin-airframe", "version": 1, "kind": "multirotor", "name": "test-quad",
        "mass_kg": MASS, "J_B_kgm2": J.tolist(), "rotor_radius_m": 0.12,
        "rotors": [{"position_B_m": p.tolist(), "axis_B": [0, 0, 1], "spin": int(s)}
                   for p, s in zip(POS, SPIN, strict=True)],
        "thrust": {"input": "rotor_cmd", "k_N": K_N, "exponent": 2.0},
        "torque": {"k_m": K_M},
    }  # fmt: skip
    d.update(extra)
    return d


Effect = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def flight(effect: Effect | None, seed: int = 0, T_s: float = 90.0) -> Recording:
    """effect(x (N,4) commands, T (N,4) thrusts, v_air (N,3), w (N,3)) -> (F_e, M_e)."""
    rng = np.random.default_rng(seed)
    dt = 0.01
    t = np.arange(0.0, T_s, dt)
    N = len(t)
    v = np.stack([3.0 * np.sin(0.3 * t), 2.5 * np.cos(0.23 * t), 0.4 * np.sin(0.5 * t)], 1)
    p = np.cumsum(v, axis=0) * dt + np.array([0.0, 0.0, 10.0])
    q = np.tile([1.0, 0.0, 0.0, 0.0], (N, 1))
    fr = np.array([1.1, 0.9, 0.7])
    w = 0.25 * np.sin(fr[None, :] * t[:, None] + np.array([0.0, 1.0, 2.0]))
    dw = 0.25 * fr[None, :] * np.cos(fr[None, :] * t[:, None] + np.array([0.0, 1.0, 2.0]))
    M_req = J * dw + np.cross(w, J * w)
    Fz = MASS * (9.81 + 0.8 * np.sin(0.37 * t))
    A = np.vstack([np.ones(4), POS[:, 1], -POS[:, 0], -SPIN * K_M])
    Fe = np.zeros((N, 3))
    Me = np.zeros((N, 3))
    for _ in range(4):  # fixed point: the effect depends on the commands it changes
        rhs = np.column_stack([Fz - Fe[:, 2], M_req - Me])
        Ti = np.linalg.solve(A, rhs.T).T
        x = np.sqrt(np.maximum(Ti, 0.0) / K_N)
        if effect is None:
            break
        Fe, Me = effect(x, Ti, -v, w)
    F = np.column_stack([Fe[:, 0], Fe[:, 1], Ti.sum(axis=1) + Fe[:, 2]])
    acc = F / MASS + 0.05 * rng.standard_normal((N, 3))
    w_meas = w + 0.002 * rng.standard_normal((N, 3))
    cols = {"t_s": t}
    for name, arr in (("p_W_m", p), ("v_W_mps", v), ("w_B_radps", w_meas), ("acc_B_mps2", acc)):
        for j, c in enumerate("xyz"):
            cols[f"{name}_{c}"] = arr[:, j]
    for j, c in enumerate("wxyz"):
        cols[f"q_WB_{c}"] = q[:, j]
    for i in range(4):
        cols[f"rotor_cmd_{i}"] = x[:, i]
    meta = make_metadata(airframe="test-quad", n_rotors=4, software_version="test",
                         record_rate_hz=100.0)  # fmt: skip
    return Recording.from_columns(meta, cols)


def _v_perp(v_air: np.ndarray, w: np.ndarray, i: int) -> np.ndarray:
    vh = v_air - np.cross(w, POS[i])
    vh[:, 2] = 0.0
    return vh


def _named(rec: Recording, **extra) -> dict:
    r = diagnose(rec, parse_generic(quad_file(**extra), "test")).result
    return {f["effect"]: f for f in r["findings"]} | {"_r": r}


def test_flapping_moment_is_named_with_its_coefficient() -> None:
    k_f = -0.03  # N m s / m per unit command: disc tilts back, nose-down moment forward

    def eff(x, T, v_air, w):
        M = sum(k_f * x[:, i : i + 1] * np.cross([0.0, 0.0, 1.0], _v_perp(v_air, w, i))
                for i in range(4))  # fmt: skip
        return np.zeros_like(M), M

    n = _named(flight(eff))
    assert next(iter(n)) == "rotor_flapping_moment", n["_r"]["summary"]
    assert n["rotor_flapping_moment"]["parameters"]["k_f"] == pytest.approx(k_f, rel=0.1)


def test_one_weak_rotor_is_named_per_rotor() -> None:
    d2 = -0.08  # rotor 2 makes 8 % less thrust than the file says

    def eff(x, T, v_air, w):
        F = np.zeros((len(x), 3))
        F[:, 2] = d2 * T[:, 2]
        M = np.cross(POS[2], F) - SPIN[2] * K_M * F
        return F, M

    n = _named(flight(eff))
    assert "rotor_thrust_error" in n, n["_r"]["summary"]
    par = n["rotor_thrust_error"]["parameters"]
    assert par["delta_2"] == pytest.approx(d2, abs=0.015)
    for i in (0, 1, 3):
        assert abs(par[f"delta_{i}"]) < 0.015


def test_anisotropic_rotor_drag_is_fitted_per_axis() -> None:
    k_x, k_y = 0.05, 0.25  # 5x: a wing edge-on one way and broadside the other

    def eff(x, T, v_air, w):
        F = np.zeros((len(x), 3))
        M = np.zeros((len(x), 3))
        for i in range(4):
            vp = _v_perp(v_air, w, i)
            Fi = x[:, i : i + 1] * vp * np.array([k_x, k_y, 0.0])
            F += Fi
            M += np.cross(POS[i], Fi)
        return F, M

    n = _named(flight(eff))
    assert "rotor_drag_per_axis" in n, n["_r"]["summary"]
    par = n["rotor_drag_per_axis"]["parameters"]
    assert par["k_x"] == pytest.approx(k_x, rel=0.1)
    assert par["k_y"] == pytest.approx(k_y, rel=0.1)


def test_isotropic_rotor_drag_is_still_the_one_parameter_effect() -> None:
    k = 0.15

    def eff(x, T, v_air, w):
        F = np.zeros((len(x), 3))
        M = np.zeros((len(x), 3))
        for i in range(4):
            Fi = k * x[:, i : i + 1] * _v_perp(v_air, w, i)
            F += Fi
            M += np.cross(POS[i], Fi)
        return F, M

    n = _named(flight(eff, seed=2))
    first = next(iter(n))
    assert first in ("rotor_drag", "rotor_drag_per_axis"), n["_r"]["summary"]
    par = n[first]["parameters"]
    for v in par.values():
        assert v == pytest.approx(k, rel=0.1)


def test_x_part_of_an_imu_bias_is_allowed_beside_a_thrust_error() -> None:
    # 5 % weak thrust (a thrust-axis force ~ thrust) and a 0.3 m/s^2 body-x offset: the x
    # bias is plausible on its own even though a z bias would mimic the thrust error
    def eff(x, T, v_air, w):
        F = np.zeros((len(x), 3))
        F[:, 2] = -0.05 * T.sum(axis=1)
        F[:, 0] = MASS * 0.3
        M = -0.05 * (np.cross(POS[None, :, :], T[:, :, None] * [0, 0, 1.0]).sum(axis=1)
                     - (SPIN * K_M * T).sum(axis=1)[:, None] * [0, 0, 1.0])  # fmt: skip
        return F, M

    n = _named(flight(eff, seed=3))
    assert "imu_bias_x" in n, n["_r"]["summary"]
    assert n["imu_bias_x"]["parameters"]["b_x_mps2"] == pytest.approx(0.3, rel=0.1)
    assert "imu_bias_z" not in n


def test_clean_generic_flight_gives_no_finding() -> None:
    assert _named(flight(None, seed=4))["_r"]["findings"] == []


def test_tail_sitter_wing_in_the_body_yz_plane_lifts_against_the_normal_motion() -> None:
    # chord along the thrust axis z, span along y: normal n = z x y = -x. Moving along +z
    # with a small component along n (alpha = a), lift ~ q S cl a along i_A x y (hand:
    # (cos a, 0, sin a)), perpendicular to the velocity and pushing back along -n
    wing = {"area_m2": 0.2, "cl_alpha_per_rad": 3.0, "cd0": 0.0, "cd_alpha2": 0.0,
            "chord_B": [0, 0, 1], "span_B": [0, 1, 0]}  # fmt: skip
    m = parse_generic(quad_file(wing=wing), "test")
    a, V = math.radians(5.0), 10.0
    u = V * np.array([[-math.sin(a), 0.0, math.cos(a)]])  # body velocity, level attitude
    C = m.components(u, np.array([[1.0, 0, 0, 0]]), np.zeros((1, 3)), np.zeros((1, 4)),
                     np.zeros((1, 3)), np.array([10.0]))  # fmt: skip
    from sim.diagnosis import components as cm

    L = C[0, cm.C_WING_LIFT, :3]
    expect = 0.5 * 1.225 * V**2 * 0.2 * 3.0 * a * np.array([math.cos(a), 0.0, math.sin(a)])
    assert L == pytest.approx(expect, rel=1e-9)
    # the default plane (chord x, span y) is the old body x-z wing
    m0 = parse_generic(quad_file(wing={k: wing[k] for k in list(wing)[:4]}), "test")
    u0 = V * np.array([[math.cos(a), 0.0, math.sin(a)]])
    L0 = m0.components(u0, np.array([[1.0, 0, 0, 0]]), np.zeros((1, 3)), np.zeros((1, 4)),
                       np.zeros((1, 3)), np.array([10.0]))[0, cm.C_WING_LIFT, :3]  # fmt: skip
    assert np.linalg.norm(L0) == pytest.approx(np.linalg.norm(expect), rel=1e-9)
    assert L0 @ u0[0] == pytest.approx(0.0, abs=1e-9)


def test_elevon_deflection_mapping_from_the_logged_output() -> None:
    # trim 0.5 (servo centre 1500 us on the importer's 0..1 scale of 1000-2000 us),
    # max 0.35 rad: 0.75 -> 0.175 rad, 1.0 -> 0.35 rad, 0.25 -> -0.175 rad
    surf = [{"channel": 4, "trim": 0.5, "max_deflection_rad": 0.35,
             "force_B_m2_per_rad": [0, 0, 0], "moment_B_m3_per_rad": [0, 0.01, 0]}]  # fmt: skip
    d = quad_file(surfaces=surf)
    d["rotors"].append({"position_B_m": [0, 0, 0], "spin": 1, "k_N": 0.0})
    m = parse_generic(d, "test")
    x = np.zeros((3, 5))
    x[:, 4] = [0.75, 1.0, 0.25]
    assert m.deflections(x)[:, 0] == pytest.approx([0.175, 0.35, -0.175])


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"colour": "red"}, "colour"),
        ({"wing": {"area_m2": 0.2, "cd0": 0.02, "cd_alpha2": 0.5}}, "wing.cl_alpha_per_rad"),
        (
            {
                "wing": {
                    "area_m2": 0.2,
                    "cl_alpha_per_rad": 3,
                    "cd0": 0,
                    "cd_alpha2": 0,
                    "chord_B": [1, 0, 0],
                    "span_B": [1, 0, 0],
                }
            },
            "wing.span_B",
        ),
        ({"thrust": {"input": "rotor_cmd", "k_N": 20.0, "exponent": -1}}, "exponent"),
        ({"surfaces": [{"channel": -1}]}, "surfaces[0].channel"),
        ({"effects": {"rotor_drag": {"k": 0.1}}}, "effects.rotor_drag.k"),
        ({"effects": {"warp_drive": {}}}, "effects.warp_drive"),
        ({"J_B_kgm2": [0.01, 0.0, 0.02]}, "J_B_kgm2"),
    ],
)
def test_bad_file_gets_one_line_naming_the_field(change: dict, field: str) -> None:
    with pytest.raises(GenericFileError) as e:
        parse_generic(quad_file(**change), "quad.yaml")
    msg = str(e.value)
    assert "\n" not in msg and f"'{field}" in msg, msg


def test_bad_rotor_entry_names_the_rotor() -> None:
    d = quad_file()
    d["rotors"][2]["spin"] = 2
    with pytest.raises(GenericFileError, match=r"rotors\[2\]\.spin"):
        parse_generic(d, "quad.yaml")
    d = quad_file()
    d["rotors"][1]["propeller"] = "10x4.5"
    with pytest.raises(GenericFileError, match=r"rotors\[1\]\.propeller"):
        parse_generic(d, "quad.yaml")


def test_steady_wind_on_a_multirotor_file_with_a_drag_coefficient() -> None:
    # the file knows its rotor drag k; the vehicle flew in a steady wind nobody logged:
    # data drag k sum x_i (w_B + v_air - w x r_i)_perp, model drag without the wind
    k, wind = 0.15, np.array([2.0, -1.0, 0.0])

    def eff(x, T, v_air, w):
        F = np.zeros((len(x), 3))
        M = np.zeros((len(x), 3))
        for i in range(4):
            Fi = k * x[:, i : i + 1] * _v_perp(v_air + wind, w, i)
            F += Fi
            M += np.cross(POS[i], Fi)
        return F, M

    n = _named(flight(eff, seed=5), effects={"rotor_drag": {"k_Ns_per_m_rad": k}})
    assert "steady_wind" in n, n["_r"]["summary"]
    par = n["steady_wind"]["parameters"]
    assert par["v_x_mps"] == pytest.approx(wind[0], abs=0.15)
    assert par["v_y_mps"] == pytest.approx(wind[1], abs=0.15)


def test_bad_multirotor_file_on_the_command_line_is_one_line_exit_2(tmp_path, capsys) -> None:
    import yaml

    from server.cli import main
    from sim.recording import write_recording

    rec = flight(None, seed=6, T_s=10.0)
    csv = write_recording(tmp_path / "f.csv", rec.meta, rec.columns)
    d = quad_file(wing={"area_m2": 0.2, "cd0": 0.02, "cd_alpha2": 0.5})
    (tmp_path / "quad.yaml").write_text(yaml.safe_dump(d))
    with pytest.raises(SystemExit) as e:
        main(["diagnose", str(csv), "--airframe", str(tmp_path / "quad.yaml"), "--no-resim"])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    assert "field 'wing.cl_alpha_per_rad': missing" in err
