"""Every live flight of the server as its own full MAVLink system (ids 2, 3, ...).

System 1 is the endpoint's own vehicle. Any other live flight (started by REST, the
console, or by a system of this registry) is *adopted* by a
:class:`~server.mavlink.system.VehicleSystem` with the lowest free id
(:meth:`SystemRegistry.sync`, every :data:`SYNC_PERIOD_S`): it streams HEARTBEAT and its
telemetry (:data:`~server.mavlink.system.FLEET_RATES_HZ`), takes the commands of system 1
(land, pause/continue, return, reposition, orbit, arm/disarm, message intervals) on its own
flight only, and has its own mission protocol: once its flight has ended, a plan uploaded
to it and started flies a new flight of that system alone. ``mavlink_systems`` (setting)
systems 2..N also exist from the start, idle, to be flown from a ground station. An
adopted system whose flight has ended streams "landed" for :data:`RELEASE_S`, then its id
is freed (unless it is one of the standing systems, or it flies again).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Final

from server.mavlink.frames import Home
from server.mavlink.system import FLEET_RATES_HZ, VehicleSystem
from server.mavlink.vehicle import Vehicle
from server.realtime.clock import WALL_CLOCK, Clock
from server.service import ServiceError, TwinService

MAX_SYSTEMS: Final = 250
SYNC_PERIOD_S: Final = 0.5
"""How often the registry looks for new and ended flights, s."""
RELEASE_S: Final = 10.0
"""An adopted system stays this long after its flight ended, s."""

MakeSystem = Callable[[Vehicle], VehicleSystem]


class SystemRegistry:
    """Systems 2.. of the endpoint, one per live flight (plus the standing ones).

    Parameters
    ----------
    service : TwinService
        Where the flights live.
    home : Home
        Geodetic origin.
    own_flight : callable
        The flight id system 1 flies (not adopted), or ``None``.
    make_system : callable
        Wraps a :class:`Vehicle` into a :class:`VehicleSystem` on the endpoint's socket.
    airframe : str
        Airframe of the standing systems.
    standing : int
        Systems 2..``standing`` + 1 that exist from the start, idle.
    clock : Clock, optional
        The endpoint's clock.
    """

    def __init__(
        self,
        service: TwinService,
        home: Home,
        own_flight: Callable[[], str | None],
        make_system: MakeSystem,
        airframe: str = "white",
        standing: int = 0,
        clock: Clock = WALL_CLOCK,
    ) -> None:
        self.service = service
        self.home = home
        self.clock = clock
        self.own_flight = own_flight
        self.make_system = make_system
        self.systems: dict[int, VehicleSystem] = {}
        self.standing = frozenset(range(2, 2 + max(0, min(standing, MAX_SYSTEMS))))
        self._ended_s: dict[int, float] = {}
        self._next_sync_s = -1.0
        for sid in sorted(self.standing):
            self.systems[sid] = make_system(Vehicle(service, home, sid, airframe, clock=clock))

    @property
    def members(self) -> dict[str, VehicleSystem]:
        """Flight id -> the system flying it (adopted or started from a ground station)."""
        return {
            s.vehicle.flight_id: s
            for s in self.systems.values()
            if s.vehicle.flight_id is not None and s.vehicle.flying
        }

    def _free_id(self) -> int | None:
        return next((i for i in range(2, 2 + MAX_SYSTEMS) if i not in self.systems), None)

    def sync(self, force: bool = False) -> None:
        """Adopt new live flights, release systems whose flight ended long enough ago."""
        now = self.clock.now()
        if not force and now < self._next_sync_s:
            return
        self._next_sync_s = now + SYNC_PERIOD_S
        own = self.own_flight()
        owned = {s.vehicle.flight_id for s in self.systems.values()}
        for run in self.service.loop.active():
            fid = run.run_id
            if getattr(run, "kind", "") != "flight" or fid == own or fid in owned:
                continue
            sid = self._free_id()
            if sid is None:
                break
            try:
                st = self.service.flight_status(fid)
            except ServiceError:
                continue
            v = Vehicle(self.service, self.home, sid, str(st["airframe"]), clock=self.clock)
            v.adopt(fid, st.get("mission_id"))
            self.systems[sid] = self.make_system(v)
        for sid, s in list(self.systems.items()):
            if s.vehicle.flying or s.missions.upload is not None:
                self._ended_s.pop(sid, None)
                continue
            t_end = self._ended_s.setdefault(sid, now)
            if sid not in self.standing and now - t_end >= RELEASE_S:
                del self.systems[sid]
                del self._ended_s[sid]

    def get(self, system_id: int) -> VehicleSystem | None:
        return self.systems.get(system_id)

    def stream(self, now: float) -> None:
        """Every system's due messages."""
        for s in list(self.systems.values()):
            s.stream(now)


__all__ = ["FLEET_RATES_HZ", "MAX_SYSTEMS", "RELEASE_S", "SystemRegistry"]
