"""Every other live flight of the server as its own MAVLink system (ids 2, 3, ...).

The endpoint's own vehicle (system 1) is the one ground stations fly. Flights started
elsewhere (REST, the browser console) are shown too, one system per live flight, so a
ground station sees everything that flies: HEARTBEAT (1 Hz) and the position and attitude
stream (:data:`RATES_HZ`), built from the flight's telemetry snapshot with the same
builders as system 1. They take no commands (a ground station flies them through the REST
API). A system id is kept for its flight while it lives, then freed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Final

from pymavlink.dialects.v20 import ardupilotmega as mav

from server.mavlink.frames import Home
from server.mavlink.params import airframe_of
from server.mavlink.telemetry import BUILDERS, VehicleView
from server.realtime.clock import WALL_CLOCK, Clock
from server.service import ServiceError, TwinService

RATES_HZ: Final = {
    mav.MAVLINK_MSG_ID_HEARTBEAT: 1.0,
    mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 4.0,
    mav.MAVLINK_MSG_ID_ATTITUDE: 4.0,
    mav.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 1.0,
}
MAX_SYSTEMS: Final = 250


class Sink:
    """File-like object that collects what pymavlink's ``send`` writes."""

    def __init__(self) -> None:
        self.buf = b""

    def write(self, data: bytes) -> None:
        self.buf += bytes(data)


@dataclass
class _Member:
    system_id: int
    airframe: str
    encoder: Any
    sink: Sink
    next_s: dict[int, float] = field(default_factory=dict)


class Fleet:
    """Streams of the live flights that are not system 1's.

    Parameters
    ----------
    service : TwinService
        Where the flights live.
    home : Home
        Geodetic origin.
    own_flight : callable
        Returns the flight id flown by system 1 (excluded), or ``None``.
    clock : Clock, optional
        Time source of the stream schedule (the endpoint's).
    """

    def __init__(
        self,
        service: TwinService,
        home: Home,
        own_flight: Callable[[], str | None],
        clock: Clock = WALL_CLOCK,
    ) -> None:
        self.service = service
        self.clock = clock
        self.home = home
        self.own_flight = own_flight
        self.members: dict[str, _Member] = {}
        self._boot = clock.now()

    def _live_flights(self) -> list[str]:
        own = self.own_flight()
        runs = self.service.loop.active()
        return [r.run_id for r in runs if getattr(r, "kind", "") == "flight" and r.run_id != own]

    def _system_id(self) -> int | None:
        used = {m.system_id for m in self.members.values()}
        return next((i for i in range(2, 2 + MAX_SYSTEMS) if i not in used), None)

    def packets(self) -> list[bytes]:
        """Packets due now for every other live flight (and membership bookkeeping)."""
        live = self._live_flights()
        for fid in list(self.members):
            if fid not in live:
                del self.members[fid]
        out: list[bytes] = []
        now = self.clock.now()
        for fid in live:
            m = self.members.get(fid)
            if m is None:
                sid = self._system_id()
                if sid is None:
                    continue
                try:
                    airframe = str(self.service.flight_status(fid)["airframe"])
                except ServiceError:
                    continue
                sink = Sink()
                m = _Member(sid, airframe, mav.MAVLink(sink, srcSystem=sid, srcComponent=1), sink)
                self.members[fid] = m
            due = [k for k, hz in RATES_HZ.items() if now >= m.next_s.get(k, 0.0)]
            if not due:
                continue
            try:
                snap = self.service.telemetry(fid)
            except ServiceError:
                continue
            view = self._view(m, snap)
            for k in due:
                m.next_s[k] = now + 1.0 / RATES_HZ[k]
                m.sink.buf = b""
                m.encoder.send(BUILDERS[k](view))
                out.append(m.sink.buf)
        return out

    def _view(self, m: _Member, snap: dict[str, Any]) -> VehicleView:
        af = airframe_of(m.airframe)
        return VehicleView(
            time_boot_ms=int((self.clock.now() - self._boot) * 1e3) & 0xFFFFFFFF,
            snap=snap,
            home=self.home,
            mav_type=af.mavlink().mav_type,
            armed=True,
            flying_mission=True,
            n_rotors=af.n_rotors,
            battery_V=af.battery_V,
            battery_remaining=1.0,
            consumed_mAh=0.0,
            mission_seq=0,
            mission_total=0,
            rest_height_m=float(af.envelope.rest_height_m),
        )
