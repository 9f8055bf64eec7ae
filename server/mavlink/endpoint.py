"""The MAVLink 2 UDP endpoint: one thread, one socket, many systems, many ground stations.

System 1 is the endpoint's own vehicle; every other live flight of the server is its own
full system (2, 3, ...; :mod:`server.mavlink.fleet`, :mod:`server.mavlink.system`): its
own HEARTBEAT, telemetry, mission protocol and commands. A message goes to the system its
``target_system`` names (0, a broadcast, to system 1 only; an unknown id is counted in
``unknown_target`` and dropped). Like PX4 SITL, the
vehicle binds a local UDP port and sends its telemetry to the ground station port (14550)
and the API-client port (14540) on the target host; any address that sends it a packet
becomes a peer too and gets the same stream and the answers to its requests (several
ground stations at once). Each peer that speaks is a *session*, logged
to its own ``.tlog`` (:mod:`server.mavlink.tlog`) under ``<data_dir>/mavlink/``.

Autopilot type ``MAV_AUTOPILOT_GENERIC``: the twin implements neither PX4's nor
ArduPilot's flight-mode and parameter conventions, and GENERIC keeps MAVSDK, MAVProxy and
QGroundControl from assuming them (field notes).

Security: with a signing key every incoming packet must be MAVLink 2 signed with it
(pymavlink's check of signature and timestamp); unsigned or badly signed packets are
dropped and counted, and the vehicle signs what it sends. Any packet that fails to parse,
any exception in a handler, is counted and dropped: the thread never dies of input.
"""

from __future__ import annotations

import contextlib
import logging
import select
import socket
import threading
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Final

from pymavlink.dialects.v20 import ardupilotmega as mav

from server.mavlink.fleet import SystemRegistry
from server.mavlink.frames import Home
from server.mavlink.mission_protocol import Peer
from server.mavlink.system import FLEET_RATES_HZ, FLEET_UPDATE_PERIOD_S, VehicleSystem
from server.mavlink.tlog import TlogWriter
from server.mavlink.vehicle import Vehicle
from server.realtime.clock import WALL_CLOCK, Clock
from server.service import TwinService

log = logging.getLogger("twin.mavlink")
TICK_S: Final = 0.01
"""Endpoint loop period (receive, timers, streaming), s."""
PEER_TIMEOUT_S: Final = 30.0
"""A peer silent this long ends its session (its tlog is closed)."""
SIGNING_EPOCH_UNIX_S: Final = 1_420_070_400
"""MAVLink 2 signing timestamps count 10 us units from 2015-01-01."""


@dataclass(frozen=True)
class EndpointConfig:
    """Where the endpoint listens and sends, and as whom."""

    bind_host: str = "127.0.0.1"
    bind_port: int = 14580
    target_host: str = "127.0.0.1"
    target_ports: tuple[int, ...] = (14550, 14540)
    system_id: int = 1
    home: Home = field(default_factory=lambda: Home(47.397742, 8.545594, 488.0))
    signing_key: bytes | None = None
    tlog_dir: Path | None = None
    airframe: str = "white"
    speed_factor: float = 1.0
    standing_systems: int = 0
    """Idle systems 2..N+1 that exist from the start (flown from a ground station)."""


@dataclass
class _Session:
    parser: Any
    last_s: float
    tlog: TlogWriter | None


class MavlinkEndpoint:
    """The vehicle's UDP endpoint and its thread.

    Parameters
    ----------
    service : TwinService
        Service layer the vehicle flies through.
    config : EndpointConfig
        Ports, home, key, log directory.
    clock : Clock, optional
        Time source of the message schedule, the mission-protocol timeouts and the
        sessions (the wall clock by default; tests pass a
        :class:`~server.realtime.clock.ManualClock` and call :meth:`tick` themselves
        instead of :meth:`start`).
    """

    def __init__(
        self, service: TwinService, config: EndpointConfig, clock: Clock = WALL_CLOCK
    ) -> None:
        self.config = config
        self.clock = clock
        self.vehicle = Vehicle(
            service, config.home, config.system_id, config.airframe, config.speed_factor, clock
        )
        signing = (lambda m: self._setup_signing(m, sign=True)) if config.signing_key else None
        self.system = VehicleSystem(
            self.vehicle, self._send_raw, self._peers, clock, setup_signing=signing
        )
        self.mav = self.system.mav
        self.missions = self.system.missions
        self.commands = self.system.commands
        self.intervals_s = self.system.intervals_s

        def make_system(v: Vehicle) -> VehicleSystem:
            return VehicleSystem(
                v, self._send_raw, self._peers, clock, FLEET_RATES_HZ, signing,
                FLEET_UPDATE_PERIOD_S,
            )  # fmt: skip

        self.fleet = SystemRegistry(
            service, config.home, lambda: self.vehicle.flight_id, make_system,
            config.airframe, config.standing_systems, clock,
        )  # fmt: skip
        self.sessions: dict[Peer, _Session] = {}
        self.targets: list[Peer] = [(config.target_host, p) for p in config.target_ports]
        self.stats = {
            "packets": 0,
            "messages": 0,
            "bad": 0,
            "rejected_signature": 0,
            "errors": 0,
            "commands": 0,
            "unknown_target": 0,
        }
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        with contextlib.suppress(OSError):  # room for bursts (mission uploads, floods)
            self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self._sock.bind((config.bind_host, config.bind_port))
        self._sock.setblocking(False)
        self.port = int(self._sock.getsockname()[1])
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.lock = threading.Lock()

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> MavlinkEndpoint:
        self._thread = threading.Thread(target=self._main, name="twin-mavlink", daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout_s: float = 3.0) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
            self._thread = None
        for s in self.sessions.values():
            if s.tlog is not None:
                s.tlog.close()
        self.sessions.clear()
        with contextlib.suppress(OSError):
            self._sock.close()

    @property
    def alive(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _setup_signing(self, m: Any, sign: bool) -> None:
        m.signing.secret_key = self.config.signing_key
        m.signing.link_id = 0
        m.signing.timestamp = int((time.time() - SIGNING_EPOCH_UNIX_S) * 1e5)
        m.signing.sign_outgoing = sign

    # ------------------------------------------------------------------ sending
    def _send_raw(self, data: bytes, peers: Iterable[Peer]) -> None:
        for peer in peers:
            try:
                self._sock.sendto(data, peer)
            except OSError:
                continue  # nobody listening there (ICMP refused) or buffer full
            s = self.sessions.get(peer)
            if s is not None and s.tlog is not None:
                s.tlog.write(data)

    def _peers(self) -> list[Peer]:
        return list(dict.fromkeys([*self.targets, *self.sessions]))

    def broadcast(self, msg: Any) -> None:
        """A message from system 1 to every peer."""
        self.system.broadcast(msg)

    def note(self, text: str, severity: int = mav.MAV_SEVERITY_INFO) -> None:
        """STATUSTEXT from system 1 to every peer."""
        self.system.note(text, severity)

    def set_interval(self, msg_id: int, interval_us: float) -> bool:
        """SET_MESSAGE_INTERVAL of system 1."""
        return self.system.set_interval(msg_id, interval_us)

    def send_now(self, msg_id: int, peer: Peer) -> bool:
        """REQUEST_MESSAGE to system 1."""
        return self.system.send_now(msg_id, peer)

    def systems(self) -> dict[int, VehicleSystem]:
        """Every system on the socket by id (1 first)."""
        return {self.config.system_id: self.system, **self.fleet.systems}

    # ------------------------------------------------------------------ thread
    def _main(self) -> None:
        while not self._stop.is_set():
            self.tick(TICK_S)

    def tick(self, wait_s: float = 0.0) -> None:
        """One pass of the endpoint: receive what arrived (waiting up to ``wait_s`` of wall
        time for the first datagram), then the timers (retries, streams, sessions) at the
        endpoint clock's current time. The thread calls it in a loop; tests on a manual
        clock call it directly, with ``wait_s = 0``."""
        try:
            r, _, _ = select.select([self._sock], [], [], wait_s)
            if r:
                self._receive_all()
            with self.lock:
                self._timers()
        except Exception:  # never die: count and go on
            self.stats["errors"] += 1
            log.exception("MAVLink endpoint tick failed")

    def feed(self, data: bytes, peer: Peer) -> None:
        """Handle one datagram from ``peer`` as if it had arrived on the socket."""
        self.stats["packets"] += 1
        with self.lock:
            self._datagram(data, peer)

    def _receive_all(self) -> None:
        for _ in range(256):
            try:
                data, peer = self._sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                return
            self.feed(data, (str(peer[0]), int(peer[1])))

    def _session(self, peer: Peer) -> _Session:
        s = self.sessions.get(peer)
        if s is None:
            parser = mav.MAVLink(None, srcSystem=self.config.system_id, srcComponent=1)
            parser.robust_parsing = True
            if self.config.signing_key is not None:
                self._setup_signing(parser, sign=False)
            tlog = None
            if self.config.tlog_dir is not None:
                stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%S%fZ")
                tlog = TlogWriter(self.config.tlog_dir / f"{stamp}-{peer[0]}_{peer[1]}.tlog")
            s = _Session(parser, self.clock.now(), tlog)
        return s

    def _datagram(self, data: bytes, peer: Peer) -> None:
        s = self._session(peer)
        try:
            msgs = s.parser.parse_buffer(data) or []
        except Exception:
            self.stats["bad"] += 1
            return
        good = [m for m in msgs if not _unusable(m)]
        for m in msgs:
            if _unusable(m):  # corrupt, badly signed, or an id no dialect knows (no CRC check)
                self.stats["bad"] += 1
                if "signature" in str(getattr(m, "reason", "")).lower():
                    self.stats["rejected_signature"] += 1
        if not good:
            return
        if peer not in self.sessions:
            self.sessions[peer] = s
        s.last_s = self.clock.now()
        for m in good:
            if s.tlog is not None:
                s.tlog.write(bytes(m.get_msgbuf()))
            self.stats["messages"] += 1
            try:
                self._dispatch(m, peer)
            except Exception:
                self.stats["errors"] += 1
                log.exception("handling %s failed", m.get_type())

    def _target(self, m: Any) -> VehicleSystem | None:
        """The system a message is for (component 0 or 1); ``None`` if not ours."""
        ts = getattr(m, "target_system", 0)
        tc = getattr(m, "target_component", 0)
        if tc not in (0, 1):
            return None
        if ts in (0, self.config.system_id):
            return self.system
        s = self.fleet.get(int(ts))
        if s is None:
            self.stats["unknown_target"] += 1
        return s

    def _dispatch(self, m: Any, peer: Peer) -> None:
        t = m.get_type()
        if t in ("HEARTBEAT", "RADIO_STATUS", "SYSTEM_TIME", "TIMESYNC"):
            return
        system = self._target(m)
        if system is None:
            return
        if t in ("COMMAND_LONG", "COMMAND_INT"):
            self.stats["commands"] += 1
            try:
                system.handle(m, peer)
            except Exception:  # the ACK went out (FAILED)
                self.stats["errors"] += 1
                log.exception("command %s failed", m.command)
        elif t == "REQUEST_DATA_STREAM":
            pass  # superseded by SET_MESSAGE_INTERVAL; the default stream is always on
        else:
            system.handle(m, peer)

    def _timers(self) -> None:
        now = self.clock.now()
        self.system.stream(now)
        self.fleet.sync()
        self.fleet.stream(now)  # the other live flights, systems 2, 3, ...
        for peer, s in list(self.sessions.items()):
            if now - s.last_s > PEER_TIMEOUT_S:
                if s.tlog is not None:
                    s.tlog.close()
                del self.sessions[peer]
            elif s.tlog is not None:
                s.tlog.flush()


def _unusable(m: Any) -> bool:
    t = str(m.get_type())
    return t == "BAD_DATA" or t.startswith("UNKNOWN_")
