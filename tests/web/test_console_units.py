"""Fast checks of the console's pure parts: derived quantities, history, colours, cameras,
meshes, the Mission dropdown and the status notice (no browser)."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from web import cameras, derived, geometry
from web.gui import StatusLine, mission_choices, status_markdown
from web.history import RunHistory
from web.world import colormap

REPO = Path(__file__).resolve().parents[2]


def _snap(t: float, **kw: object) -> dict[str, object]:
    base: dict[str, object] = {
        "t_s": t, "p_W_m": [t, 0.0, 10.0], "v_W_mps": [1.0, 0.0, 0.0],
        "q_WB_wxyz": [1.0, 0.0, 0.0, 0.0], "p_ref_W_m": [t, 0.0, 10.3],
        "rotor_radps": [270.0, 271.0, 272.0, 273.0], "power_W": 100.0,
    }  # fmt: skip
    base.update(kw)
    return base


def test_tilt_of_a_quaternion_is_the_angle_of_k_to_vertical() -> None:
    assert derived.tilt_deg(_snap(0.0)) == 0.0
    q = derived.axis_angle_wxyz((0, 1, 0), math.radians(84.0))
    assert abs(derived.tilt_deg(_snap(0.0, q_WB_wxyz=list(q))) - 84.0) < 1e-9
    R = derived.rotation_wxyz(q)
    assert np.allclose(R @ R.T, np.eye(3))


def test_history_integrates_energy_and_tracking_error() -> None:
    h = RunHistory("f", 4)
    for k in range(11):
        assert h.append(_snap(0.1 * k))
    assert not h.append(_snap(1.0))  # same time again: not a new sample
    a = h.array()
    assert a.shape == (11, 13)
    assert abs(h.energy_J() - 100.0) < 1e-9  # 100 W for 1 s
    assert np.allclose(a[:, 6], 0.3)  # |p - p_ref|
    assert np.allclose(a[:, 9:], [270.0, 271.0, 272.0, 273.0])
    h.append(_snap(0.05))  # time went back: a new replay of the same id
    assert len(h) == 1


def test_colormap_goes_green_to_red() -> None:
    c = colormap(np.array([0.0, 1.0, 2.0, np.nan]))
    assert tuple(c[0][:2]) == (0, 255) and tuple(c[1][:2]) == (255, 0)
    assert tuple(c[2]) == tuple(c[1]) and tuple(c[3]) == tuple(c[0])


def test_camera_modes() -> None:
    s = _snap(5.0)
    assert cameras.camera_pose("free", s) is None
    cam, look = cameras.camera_pose("chase", s)  # type: ignore[misc]
    assert np.allclose(look, [5.0, 0.0, 10.0]) and cam[0] < look[0] and cam[2] > look[2]
    cam, look = cameras.camera_pose("top", s)  # type: ignore[misc]
    assert cam[2] - look[2] == cameras.TOP_HEIGHT_M
    _, look = cameras.camera_pose("follow reference", s)  # type: ignore[misc]
    assert np.allclose(look, [5.0, 0.0, 10.3])


def test_meshes_are_closed_index_sets() -> None:
    for v, f in (geometry.ring(0.35, 0.13, 0.01), geometry.disc(0.1), geometry.blade(0.1, 0.02),
                 geometry.delta_wing(1.4, 0.33), geometry.tower(3.0, 1.9, 87.6)):  # fmt: skip
        assert v.ndim == 2 and v.shape[1] == 3 and f.max() < len(v) and f.min() >= 0
    v, _ = geometry.ring(0.35, 0.134, 0.012)
    assert abs(np.hypot(v[:, 0], v[:, 1]).max() - 0.356) < 1e-6


def _mission(mid: str, name: str, kind: str = "line", **content: object) -> dict[str, object]:
    return {"id": mid, "name": name, "kind": kind, "content": {"name": name, **content}}


def test_mission_dropdown_lists_default_examples_then_uploads() -> None:
    examples = [
        {"file": "line.json", "name": "L", "kind": "line", "content": {"name": "L", "a": 1}},
        {"file": "thesis/c.json", "name": "C", "kind": "hover_climb",
         "content": {"name": "C", "b": 2}},
    ]  # fmt: skip
    default = _mission("d1", "L", a=1)
    stored = [
        default,
        _mission("x2", "C", "hover_climb", b=2),  # a stored copy of an example
        _mission("u3", "mine", "circle", laps=2),
        _mission("u4", "C", "hover_climb", b=3),  # same name, other content: an upload
    ]
    got = mission_choices(default, examples, stored)
    assert list(got.items()) == [
        ("(default) L", ("default", None)),
        ("L (example line.json)", ("example", "line.json")),
        ("C (example thesis/c.json)", ("example", "thesis/c.json")),
        ("mine (circle, u3)", ("stored", "u3")),
        ("C (hover_climb, u4)", ("stored", "u4")),
    ]
    # a fresh server: no uploads, the examples are there from the start
    assert list(mission_choices(None, examples, []).values()) == [
        ("default", None),
        ("example", "line.json"),
        ("example", "thesis/c.json"),
    ]


def test_shipped_examples_are_the_briefed_files() -> None:
    from server.service.example_missions import example_files, example_path

    files = example_files()
    assert files[:4] == ["line.json", "circle.json", "turbine_inspection.json",
                         "waypoints_example.json"]  # fmt: skip
    thesis = sorted(p.name for p in (REPO / "missions" / "thesis").glob("*.json"))
    assert files[4:7] == [f"thesis/{n}" for n in thesis] and len(thesis) == 3
    assert files[7:] == ["farm_inspection.json", "farm_inspection_fast.json"]  # live fleets
    assert example_path("../pyproject.toml") is None and example_path("line_fast.json") is None


def test_a_notice_stays_above_every_refresh_until_cleared() -> None:
    handle = SimpleNamespace(content="")
    line = StatusLine(handle, "**Twin** - no flight yet")
    assert handle.content == "**Twin** - no flight yet"
    line.say("⛔ **Start refused**: at most 1 flight")
    for k in range(5):  # the publisher refreshes the live status
        line.show(f"**flight f1**: flying, t = {k}.0 s")
        assert handle.content.startswith("⛔ **Start refused**: at most 1 flight  \n")
        assert handle.content.endswith(f"t = {k}.0 s")
    line.say(None)  # the user acts again
    assert handle.content == "**flight f1**: flying, t = 4.0 s"
    assert status_markdown(None, "x") == "x" and status_markdown("n", "x") == "n  \nx"


def test_the_headline_carries_a_deferred_landing_until_the_flight_ends() -> None:
    # GIVEN the status of a delta asked to land while wing-borne (REST "notice"); THEN the
    # console's first status line says when it will land while the flight is live, and
    # drops it once the flight has ended (the landing has happened)
    from web.console import flight_headline

    note = "landing after the back-transition, at t = 23.4 s"
    st = {"kind": "flight", "id": "f1", "state": "landing", "mission_name": "line",
          "airframe": "delta", "notice": note}  # fmt: skip
    assert flight_headline(st) == (
        "**flight f1**: landing, line, delta - landing after the back-transition, at t = 23.4 s"
    )
    assert flight_headline({**st, "state": "landed"}) == "**flight f1**: landed, line, delta"
    assert flight_headline({**st, "notice": None}) == "**flight f1**: landing, line, delta"
