"""Must-show (issue 17): a twin flight whose recorded body frame is tilted 6 deg from the
thrust axis, with rotor drag in the plant.

The white airframe flies the ``doublets`` excitation flight (lateral and vertical doublets,
yaw sweep) with a rotor drag ``F_i = k |Omega_i| v_perp,i`` it does not know and a logging
board rotated by ``R_BL = R_x(2 deg) R_y(5.7 deg)`` (tilt ``acos(cos 2 cos 5.7)`` = 6.0
deg). The diagnosis sees the nominal white airframe and the recording only.

Independent expectations:

- the tilt: the concealed angles themselves, inside the 95 % intervals;
- the rotor drag: on the annular model the H-force (29) ``H_i = k_rot c_PH,mu R |Omega_i|
  v_perp,i`` is the same regressor, so the equivalent H-force scaling is
  ``delta = k / (k_rot c_PH,mu R)`` with ``k_rot = rho (pi R)^2 / 2`` (hand calculation from
  the parameter file below);
- held-out: a second flight (other seed) predicted with the first flight's fit; every axis
  significant before is better after, and no accepted finding raises any axis's held-out
  NRMSE by more than 2 % (drop-one: the residual with all findings vs without that one).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.annular.params import white
from sim.diagnosis.catalogue import BY_ID
from sim.diagnosis.diagnose import _nrmse, diagnose
from sim.diagnosis.explain import savgol_smooth
from sim.diagnosis.locate import Z_SIGNIFICANT, locate
from sim.diagnosis.models import AnnularNominal
from sim.effects.excitation import doublets
from sim.effects.fly import fly_spec
from sim.effects.override import builtin, parse_airframe
from sim.effects.recording import realigned_recording

ROLL = math.radians(2.0)
PITCH = math.radians(5.7)
K_DRAG = 2e-4  # N s / (m rad)


def _fly(seed: int):
    spec = parse_airframe({
        "format": "twin-airframe", "version": 1, "base": "white",
        "effects": {"rotor_drag": {"k_Ns_per_m_rad": K_DRAG}},
        "recording": {"thrust_axis_misalignment": {"roll_rad": ROLL, "pitch_rad": PITCH}},
    })  # fmt: skip
    return fly_spec(doublets(), spec, seed=seed).recording


@pytest.mark.slow
def test_tilted_board_and_rotor_drag_are_named_and_held_out_error_falls() -> None:
    tilt_deg = math.degrees(math.acos(math.cos(ROLL) * math.cos(PITCH)))
    assert 5.0 <= tilt_deg <= 7.0
    rec, rec_h = _fly(1), _fly(11)
    model = AnnularNominal(builtin("white"))
    D = diagnose(rec, model, heldout=[rec_h])
    r = D.result
    named = {f["effect"]: f for f in r["findings"]}
    for f in r["findings"]:  # the numbers docs/diagnosis.md quotes (pytest -s)
        print(f["effect"], f["parameters"], f["ci95"], f["equivalent"])
    print("z", r["significance_z"])
    print("heldout", r["heldout"]["files"][0])
    # both named
    assert "thrust_axis_misalignment" in named, r["summary"]
    assert "rotor_h_force" in named, r["summary"]  # = rotor drag on this model (eq. (29))
    assert "rotor_drag" in named["rotor_h_force"]["equivalent"]
    f = named["thrust_axis_misalignment"]
    lo, hi = f["ci95"]["roll_rad"]
    assert lo <= ROLL <= hi
    lo, hi = f["ci95"]["pitch_rad"]
    assert lo <= PITCH <= hi
    p = white()
    k_rot = 0.5 * p.rho_kgpm3 * (math.pi * p.rotor_radius_m) ** 2
    delta_h = K_DRAG / (k_rot * p.rotor.c_PH_mu * p.rotor_radius_m)
    assert named["rotor_h_force"]["parameters"]["delta"] == pytest.approx(delta_h, rel=0.1)
    # held-out flight: every significant axis down
    hb = np.array(r["heldout"]["files"][0]["nrmse_before"])
    ha = np.array(r["heldout"]["files"][0]["nrmse_after"])
    sig = [a for a, z in enumerate(r["significance_z"].values()) if z > Z_SIGNIFICANT]
    assert sig
    for a in sig:
        assert ha[a] < hb[a], (a, hb, ha)
    assert np.all(ha <= 1.02 * hb), (hb, ha)
    # drop-one on the held-out flight: no accepted finding raises any axis by > 2 %
    theta = D.theta
    Lh0 = locate(rec_h, model)
    Lh = locate(realigned_recording(rec_h, *theta["thrust_axis_misalignment"]), model)

    def nr(L, ids):
        res = L.residual.copy()
        for e in ids:
            phi = BY_ID[e].regressor(L.ctx)
            if phi is not None:
                res -= phi @ theta[e]
        return np.array(
            _nrmse(savgol_smooth(res, L.ctx.dt_s), savgol_smooth(L.ctx.implied, L.ctx.dt_s))
        )

    rest = [e for e in D.ids if e != "thrust_axis_misalignment"]
    full = nr(Lh, rest)
    for e in D.ids:
        without = (
            nr(Lh0, rest)
            if e == "thrust_axis_misalignment"
            else nr(Lh, [x for x in rest if x != e])
        )
        assert np.all(full <= 1.02 * without + 1e-4), (e, full, without)
