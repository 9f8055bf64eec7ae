"""Only an airframe's own package looks at its parameter class (issue 21): no module outside
``sim/annular/``, ``sim/delta/`` and their ``sim/airframes/<name>.py`` does
``isinstance(..., AnnularParams | DeltaParams)``; everything else goes through
:mod:`sim.airframes`. The registry serves every name it lists."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from sim import airframes

REPO = Path(__file__).resolve().parents[1]
PARAM_CLASSES = {"AnnularParams", "DeltaParams"}
SCANNED = ("sim", "server", "web", "missions", "benchmarks", "scripts")
AIRFRAME_PACKAGES = (
    "sim/annular/",
    "sim/delta/",
    "sim/airframes/annular.py",
    "sim/airframes/delta.py",
)


def _names(node: ast.AST) -> set[str]:
    """Class names in an isinstance type argument (Name, Attribute, tuple, X | Y)."""
    out: set[str] = set()
    for sub in ast.walk(node):
        if isinstance(sub, ast.Name):
            out.add(sub.id)
        elif isinstance(sub, ast.Attribute):
            out.add(sub.attr)
    return out


def param_isinstance_lines(source: str) -> list[int]:
    """Line numbers of ``isinstance(x, T)`` calls whose T names a parameter class."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id == "isinstance"
            and len(node.args) == 2
            and _names(node.args[1]) & PARAM_CLASSES
        ):
            lines.append(node.lineno)
    return lines


def test_the_detector_finds_every_spelling() -> None:
    src = (
        "isinstance(p, DeltaParams)\n"
        "isinstance(p, params.AnnularParams)\n"
        "isinstance(p, (int, DeltaParams))\n"
        "isinstance(p, AnnularParams | DeltaParams)\n"
        "isinstance(p, LineMission)\n"
    )
    assert param_isinstance_lines(src) == [1, 2, 3, 4]


def test_no_isinstance_on_a_parameter_class_outside_its_package() -> None:
    offenders = []
    for top in SCANNED:
        for path in sorted((REPO / top).rglob("*.py")):
            rel = path.relative_to(REPO).as_posix()
            if rel.startswith(AIRFRAME_PACKAGES):
                continue
            for line in param_isinstance_lines(path.read_text(encoding="utf-8")):
                offenders.append(f"{rel}:{line}")
    assert offenders == [], "use sim.airframes instead: " + ", ".join(offenders)


@pytest.mark.parametrize("name", airframes.airframe_names())
def test_every_registered_name_builds_an_airframe_of_that_name(name: str) -> None:
    af = airframes.get_airframe(name)
    assert af.name == name
    assert af.envelope.airframe_id == name
    assert af.n_rotors >= 1 and af.physics_rate_hz > 0
    assert af.mavlink().mav_type in (19, 20)  # MAV_TYPE_VTOL_TAILSITTER_DUO/QUADROTOR
    assert af.visual().moving_parts


def test_mavlink_identity_of_the_two_wings() -> None:
    # MAVLink common.xml: 19 VTOL_TAILSITTER_DUOROTOR (two rotors), 20 ..._QUADROTOR
    assert airframes.get_airframe("delta").mavlink().mav_type == 19
    assert airframes.get_airframe("white").mavlink().mav_type == 20
    assert airframes.get_airframe("blue").mavlink().mav_type == 20
    # MAV_VTOL_STATE: 1 TRANSITION_TO_FW, 2 TRANSITION_TO_MC, 3 MC, 4 FW
    vs = airframes.MavlinkIdentity.vtol_state
    assert [vs(r) for r in airframes.REGIMES] == [3, 1, 4, 2]


def test_unknown_name_is_one_line_naming_the_field() -> None:
    with pytest.raises(airframes.AirframeError) as e:
        airframes.get_airframe("concorde")
    msg = str(e.value)
    assert "\n" not in msg and "field 'airframe'" in msg and "delta" in msg


NAME_SCANNED = ("sim",)
"""Where a branch on an airframe's name is refused: the numerical code reaches every
airframe through :mod:`sim.airframes` (envelope, diagnosis, flights). The command line's
and the console's presentation (which runner prints, which mesh is drawn) are not scanned
yet."""


def airframe_name_compare_lines(source: str, names: set[str]) -> list[int]:
    """Line numbers of comparisons (``==``, ``!=``, ``in``, ``not in``) with a string
    literal that is a registered airframe name."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Compare):
            continue
        for sub in ast.walk(node):
            if isinstance(sub, ast.Constant) and isinstance(sub.value, str) and sub.value in names:
                lines.append(node.lineno)
                break
    return lines


def test_the_name_detector_finds_every_spelling() -> None:
    src = (
        'if airframe == "delta": pass\n'
        'ok = name != "white"\n'
        'x = a in ("white", "blue")\n'
        'y = {"airframe": "delta"}\n'  # a value, not a branch
        'z = kind == "line"\n'
    )
    assert airframe_name_compare_lines(src, {"white", "blue", "delta"}) == [1, 2, 3]


def test_no_branch_on_an_airframe_name_outside_its_package() -> None:
    names = set(airframes.airframe_names())
    offenders = []
    for top in NAME_SCANNED:
        for path in sorted((REPO / top).rglob("*.py")):
            rel = path.relative_to(REPO).as_posix()
            if rel.startswith(AIRFRAME_PACKAGES) or rel.startswith("sim/airframes/"):
                continue
            for line in airframe_name_compare_lines(path.read_text(encoding="utf-8"), names):
                offenders.append(f"{rel}:{line}")
    assert offenders == [], "go through sim.airframes instead: " + ", ".join(offenders)


@pytest.mark.parametrize("name", airframes.airframe_names())
def test_every_airframe_gives_its_envelope_and_diagnosis_models(name: str) -> None:
    # GIVEN a registered airframe, WHEN the envelope and the diagnosis ask for its models
    af = airframes.get_airframe(name)
    env = af.envelope_model()
    model, _spec = af.diagnosis_model()
    # THEN they describe the same vehicle: its name, its rotor count, its mass
    assert env.name == name and env.params is af.params
    assert model.n_rotors == af.n_rotors
    assert model.mass_kg == pytest.approx(af.params.mass_kg)
    # AND the polar plot covers both horizontal directions by the airframe's symmetry
    assert set(env.polar_deg) == {"broadside", "edge_on"}
    assert len(env.polar_deg["broadside"]) == len(env.polar_deg["edge_on"]) >= 2
