"""The proof suite: concealed effects flown by the twin, diagnosed against the nominal model.

Each case flies a mission (``missions/line.json``, ``missions/circle.json``, the delta's
Chapter 5 scenarios ``missions/thesis/*.json``, or an excitation flight of
:mod:`sim.effects.excitation`: ``doublets`` (rate doublets, yaw sweep, thrust steps),
``low_hover`` (ground-effect staircase), ``sprints``) with an airframe override that switches
one catalogue effect on (the controller does not know it), in still air or a turbulence
scenario, with sensor noise or the EKF, logging measured rotor speeds, only speed commands or
only duties (``rotor_log``), and diagnoses the recording against the *nominal* built-in
airframe (``white``, ``blue`` or ``delta``), without being told. Scored:

- ``top1_accuracy``: the first finding names the concealed effect (an exactly equivalent
  regressor listed in ``equivalent`` counts: the two are one physical effect on this model);
- ``median_nrmse_reduction``: held-out residual NRMSE reduction over the axes that were
  significant before;
- ``clean_false_positive_rate``: recordings without an effect that produce any finding;
- ``unexplained_cases``: effects outside the catalogue (a bent rotor axis) must come out as
  "unexplained" with no finding.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sim.airframes import get_airframe
from sim.diagnosis.diagnose import diagnose
from sim.effects.excitation import KINDS, Excitation, doublets, low_hover, sprints

MISSIONS_DIR = Path(__file__).resolve().parents[2] / "missions"


@dataclass(frozen=True)
class Case:
    airframe: str
    mission: str
    wind: str | None
    effects: dict[str, dict[str, float]] = field(default_factory=dict)
    recording: dict[str, dict[str, float]] = field(default_factory=dict)
    sensors: str = "sensors"
    seed: int = 1
    kind: str = "concealed"  # concealed | clean | unexplained
    rotor_log: str = "speed"  # speed | command | duty (sim.effects.recording.ROTOR_LOGS)

    @property
    def concealed(self) -> str | None:
        ids = list(self.effects) + list(self.recording)
        return ids[0] if ids else None

    @property
    def label(self) -> str:
        mag = ""
        for d in (self.effects, self.recording):
            for eid, v in d.items():
                mag = eid + "(" + ",".join(f"{k}={x:g}" for k, x in v.items()) + ")"
        log = "" if self.rotor_log == "speed" else f"/{self.rotor_log}"
        return (f"{self.airframe}/{self.mission}/{self.wind or 'calm'}/{self.sensors}{log}"
                f"/s{self.seed} {mag or 'clean'}")  # fmt: skip


def proof_cases() -> list[Case]:
    """>= 20 concealed cases over the annular (white, blue) and delta airframes, line,
    circle, excitation and Chapter 5 missions and two wind conditions, >= 10 clean cases,
    and two cases of an effect outside the catalogue."""
    C = Case
    cases = [
        C("white", "line", None, {"mass_error": {"delta": 0.08}}),
        C("white", "line", None, {"rotor_h_force": {"delta": 0.3}}),
        C("white", "line", "light", {"com_offset": {"r_x_m": 0.01}}),
        C("white", "line", None, {"thrust_coefficient_error": {"delta": 0.06}}),
        C("white", "line", "light", {"body_drag": {"CdA_m2": 0.02}}),
        C("white", "line", None, {"wing_lift_error": {"delta": 0.2}}),
        C("white", "line", None, recording={"imu_bias_y": {"b_y_mps2": 0.3}}),
        C("white", "line", None, recording={"steady_wind": {"v_x_mps": 2.0, "v_y_mps": 1.0}}),
        C("white", "line", "light", {"wing_drag_error": {"delta": 0.3}}),
        C("white", "line", None, recording={"sensor_latency": {"tau_s": 0.04}}),
        C("white", "circle", "light", {"mass_error": {"delta": 0.1}}, sensors="ekf"),
        C("white", "circle", None, {"com_offset": {"r_y_m": -0.01}}, sensors="ekf"),
        C("blue", "circle", None, {"mass_error": {"delta": -0.08}}),
        C("blue", "circle", "light", {"rotor_h_force": {"delta": -0.25}}),
        C("blue", "circle", None, {"com_offset": {"r_y_m": -0.012}}),
        C("blue", "circle", "light", {"thrust_coefficient_error": {"delta": -0.06}}),
        C("blue", "circle", None, {"body_drag": {"CdA_m2": 0.03}}),
        C("blue", "circle", None, {"wing_lift_error": {"delta": -0.15}}),
        C("blue", "circle", "light", recording={"imu_bias_x": {"b_x_mps2": -0.25}}),
        C("blue", "circle", None, recording={"steady_wind": {"v_y_mps": -2.5}}),
        C("blue", "circle", None, {"wing_drag_error": {"delta": 0.25}}),
        C("blue", "line", None, {"rotor_h_force": {"delta": 0.3}}, sensors="ekf"),
        C("blue", "line", "light", {"body_drag": {"CdA_m2": 0.025}}, sensors="ekf"),
        C("blue", "line", None, {"thrust_coefficient_error": {"delta": 0.07}}),
        # effects only an excitation flight separates (sim.effects.excitation)
        C(
            "white",
            "doublets",
            None,
            {"inertia_error": {"delta_x": 0.3, "delta_y": 0.3, "delta_z": 0.3}},
        ),
        C("blue", "doublets", None, {"inertia_error": {"delta_z": 0.3}}, sensors="ekf"),
        C("white", "doublets", None, {"torque_coefficient_error": {"delta": 0.3}}),
        C("blue", "doublets", None, {"torque_coefficient_error": {"delta": -0.25}}, seed=2),
        C("white", "doublets", None, {"motor_lag": {"tau_s": 0.04}}, rotor_log="command"),
        C(
            "blue",
            "doublets",
            None,
            {"motor_lag": {"tau_s": 0.03}},
            sensors="ekf",
            rotor_log="command",
        ),
        C("white", "doublets", None, {"battery_sag": {"R_int_ohm": 0.15}}, rotor_log="duty"),
        C("blue", "doublets", "light", {"battery_sag": {"R_int_ohm": 0.1}}, rotor_log="duty"),
        C("white", "low_hover", None, {"ground_effect": {"k": 1.0}}),
        C("blue", "low_hover", None, {"ground_effect": {"k": 1.5}}, sensors="ekf"),
        C("white", "line", None, {"slipstream_on_wing": {"k": 0.3}}),
        # effects real logs carry: a logging board tilted from the thrust axis, rotor drag
        C(
            "white",
            "line",
            None,
            recording={"thrust_axis_misalignment": {"roll_rad": 0.03, "pitch_rad": -0.04}},
        ),
        C(
            "blue",
            "circle",
            None,
            recording={"thrust_axis_misalignment": {"roll_rad": -0.05, "pitch_rad": 0.03}},
        ),
        C("white", "doublets", None, {"rotor_drag": {"k_Ns_per_m_rad": 2e-4}}),
        C("blue", "circle", "light", {"slipstream_on_wing": {"k": 0.3}}),
        # the delta wing (seed 001): its own model, line mission and Chapter 5 scenarios
        C("delta", "line", None, {"mass_error": {"delta": 0.08}}),
        C("delta", "line", None, {"thrust_coefficient_error": {"delta": 0.06}}),
        C("delta", "line", None, {"wing_lift_error": {"delta": 0.15}}),
        C("delta", "line", None, {"wing_drag_error": {"delta": 0.3}}),
        C("delta", "line", None, recording={"imu_bias_y": {"b_y_mps2": 0.3}}),
        C("delta", "thesis/hover_roll_45deg", None, {"mass_error": {"delta": 0.08}}),
        C("delta", "thesis/hover_roll_45deg", None, recording={"imu_bias_z": {"b_z_mps2": 0.3}}),
    ]
    clean = [
        C(a, m, w, sensors=s, seed=seed, kind="clean")
        for (a, m, w, s, seed) in [
            ("white", "line", None, "sensors", 2), ("white", "line", "light", "sensors", 3),
            ("white", "circle", None, "sensors", 4), ("white", "circle", "light", "ekf", 5),
            ("white", "line", None, "ekf", 6), ("blue", "line", None, "sensors", 7),
            ("blue", "line", "light", "sensors", 8), ("blue", "circle", None, "sensors", 9),
            ("blue", "circle", "light", "ekf", 10), ("blue", "line", None, "ekf", 11),
            ("white", "doublets", None, "sensors", 12), ("white", "low_hover", None, "sensors", 13),
            ("delta", "line", None, "sensors", 14),
            ("delta", "thesis/hover_roll_45deg", None, "sensors", 15),
            ("delta", "thesis/climb_4_to_8m", None, "sensors", 16),
            ("delta", "thesis/level_20_to_25mps", None, "sensors", 17),
        ]
    ] + [
        C("blue", "doublets", None, seed=18, kind="clean", rotor_log="command"),
        C("white", "doublets", "light", seed=19, kind="clean", rotor_log="duty"),
    ]  # fmt: skip
    odd = [
        C("white", "line", None, {"bent_rotor_axis": {"tilt_rad": 0.05, "rotor": 0}},
          kind="unexplained"),
        C("blue", "circle", None, {"bent_rotor_axis": {"tilt_rad": 0.05, "rotor": 2}},
          kind="unexplained"),
    ]  # fmt: skip
    return cases + clean + odd


def _mission(name: str) -> Any:
    if name in KINDS:
        exc: dict[str, Excitation] = {"doublets": doublets(), "low_hover": low_hover(),
                                      "sprints": sprints()}  # fmt: skip
        return exc[name]
    from missions.schema import load_any_mission

    return load_any_mission(MISSIONS_DIR / f"{name}.json")


def _wind(name: str | None) -> Any:
    if name is None:
        return None
    from missions.scenarios import load_scenario

    return load_scenario(name)


def _same_bias(named: str | None, concealed: str | None, first: dict[str, Any]) -> bool:
    """An accelerometer bias on one axis (``imu_bias_y``) named as the 3-axis ``imu_bias``
    (or the reverse) is the same effect when the fitted bias lies on that axis."""
    fam = ("imu_bias", "imu_bias_x", "imu_bias_y", "imu_bias_z")
    if named not in fam or concealed not in fam:
        return False
    if concealed == "imu_bias" or named != "imu_bias":
        return True
    b = {k[2]: abs(v) for k, v in first["parameters"].items()}
    return max(b, key=lambda c: b[c]) == concealed[-1]


def run_case(case: Case, timer: Callable[[], float] | None = None) -> dict[str, Any]:
    """Fly and diagnose one case; the diagnosis sees only the recording and the nominal
    airframe. ``timer``: a clock of the caller's (``time.perf_counter``) for the row's
    ``fly_s`` and ``diagnose_s`` (None: not timed, both None)."""

    def now() -> float:
        return timer() if timer is not None else 0.0

    t0 = now()
    af = get_airframe(case.airframe)
    rec = af.fly_concealed(_mission(case.mission), case.effects, case.recording,
                           seed=case.seed, wind=_wind(case.wind), sensors=case.sensors,
                           rotor_log=case.rotor_log)  # fmt: skip
    model, _spec = af.diagnosis_model()
    t1 = now()
    D = diagnose(rec, model)
    t2 = now()
    r = D.result
    first = r["findings"][0] if r["findings"] else None
    named = None if first is None else first["effect"]
    ok: bool
    if case.kind == "concealed":
        ok = first is not None and (
            named == case.concealed
            or case.concealed in first["equivalent"]
            or _same_bias(named, case.concealed, first)
        )
    elif case.kind == "clean":
        ok = not r["findings"]
    else:
        ok = not r["findings"] and bool(r["unexplained"])
    fitted = None
    truth = None
    in_ci = None
    if ok and case.kind == "concealed" and first is not None and named == case.concealed:
        src = case.effects.get(case.concealed or "") or case.recording.get(case.concealed or "", {})
        truth = {k: float(src.get(k, 0.0)) for k in first["parameters"]}
        fitted = first["parameters"]
        in_ci = all(lo <= truth[k] <= hi for k, (lo, hi) in first["ci95"].items())
    return {
        "case": case.label,
        "airframe": case.airframe,
        "kind": case.kind,
        "concealed": case.concealed,
        "named": named,
        "ok": bool(ok),
        "truth": truth,
        "fitted": fitted,
        "truth_in_ci95": in_ci,
        "nrmse_reduction": r["nrmse_reduction_significant_axes"],
        "unexplained_axes": [u["axis"] for u in r["unexplained"]],
        "unexplained_where": [u["statement"] for u in r["unexplained"]][:2],
        "fly_s": t1 - t0 if timer is not None else None,
        "diagnose_s": t2 - t1 if timer is not None else None,
    }


def run_proof(
    cases: list[Case] | None = None,
    progress: Callable[[dict[str, Any]], None] | None = None,
    timer: Callable[[], float] | None = None,
) -> dict[str, Any]:
    """Run the cases and score them (see module docstring); ``timer`` as in :func:`run_case`."""
    rows = []
    for c in cases or proof_cases():
        row = run_case(c, timer)
        rows.append(row)
        if progress is not None:
            progress(row)
    conc = [r for r in rows if r["kind"] == "concealed"]
    clean = [r for r in rows if r["kind"] == "clean"]
    odd = [r for r in rows if r["kind"] == "unexplained"]
    reds = [r["nrmse_reduction"] for r in conc if r["nrmse_reduction"] is not None]
    return {
        "cases": len(conc),
        "top1_accuracy": float(np.mean([r["ok"] for r in conc])) if conc else None,
        "median_nrmse_reduction": float(np.median(reds)) if reds else None,
        "truth_in_ci95_fraction": float(np.mean([bool(r["truth_in_ci95"]) for r in conc
                                                 if r["truth_in_ci95"] is not None]))
        if any(r["truth_in_ci95"] is not None for r in conc) else None,
        "clean_cases": len(clean),
        "clean_false_positive_rate": float(np.mean([not r["ok"] for r in clean])) if clean else None,  # noqa: E501
        "cases_by_airframe": {a: sum(r["airframe"] == a for r in conc)
                              for a in sorted({r["airframe"] for r in conc})},
        "unexplained_cases": len(odd),
        "unexplained_correct": int(sum(r["ok"] for r in odd)),
        "rows": rows,
    }  # fmt: skip
