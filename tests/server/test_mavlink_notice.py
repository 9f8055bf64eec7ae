"""MAVLink NAV_LAND accepted with a deferred action: the ACK is ACCEPTED and the ground
station is told what will happen (STATUSTEXT, severity INFO), e.g. the delta asked to land
while wing-borne lands after its back-transition (docs/mavlink.md).

The service is a stand-in that answers ``land_now`` as the real one does for the delta
wing-borne (a flight status with ``notice``); the command handler and the vehicle are the
real ones.
"""

from __future__ import annotations

from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as mav

from server.mavlink.commands import CommandHandler
from server.mavlink.frames import Home
from server.mavlink.vehicle import Vehicle
from server.service import ConflictError

NOTE = "landing after the back-transition, at t = 23.4 s"


class _Service:
    def __init__(self, notice: str | None, refuse: bool = False) -> None:
        self.notice, self.refuse, self.calls = notice, refuse, 0

    def land_now(self, flight_id: str) -> dict[str, Any]:
        self.calls += 1
        if self.refuse:
            raise ConflictError("the delta can land now only from hover, and ...")
        return {"id": flight_id, "state": "landing", "notice": self.notice}


def _land(svc: _Service) -> tuple[int, list[tuple[str, int]]]:
    v = Vehicle(svc, Home(47.0, 8.0, 400.0), airframe="delta")  # type: ignore[arg-type]
    v.flight_id = "f1"  # flying: a flight id and no telemetry saying it ended
    notes: list[tuple[str, int]] = []
    h = CommandHandler(v, lambda *_: True, lambda *_: True, lambda t, s: notes.append((t, s)))
    m = mav.MAVLink_command_long_message(1, 1, mav.MAV_CMD_NAV_LAND, 0, 0, 0, 0, 0, 0, 0, 0)
    return h.handle(m, None), notes


def test_land_accepted_later_says_when_in_a_statustext() -> None:
    svc = _Service(NOTE)
    code, notes = _land(svc)
    assert svc.calls == 1
    assert code == mav.MAV_RESULT_ACCEPTED
    assert notes == [(NOTE, mav.MAV_SEVERITY_INFO)]
    assert len(NOTE) <= 50  # fits STATUSTEXT's text field whole


def test_land_accepted_at_once_sends_no_statustext() -> None:
    code, notes = _land(_Service(None))
    assert code == mav.MAV_RESULT_ACCEPTED and notes == []


def test_land_refused_is_denied_with_the_reason_as_a_warning() -> None:
    code, notes = _land(_Service(None, refuse=True))
    assert code == mav.MAV_RESULT_DENIED
    assert len(notes) == 1 and notes[0][1] == mav.MAV_SEVERITY_WARNING
    assert notes[0][0].startswith("the delta can land now only from hover")
