"""The MAVLink 2 UDP endpoint: one thread, one socket, one vehicle, many ground stations.

System 1 is the vehicle ground stations fly; every other live flight of the server is
shown as its own system (2, 3, ...; :mod:`server.mavlink.fleet`). Like PX4 SITL, the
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

from server.mavlink.commands import CommandHandler
from server.mavlink.fleet import Fleet, Sink
from server.mavlink.frames import Home
from server.mavlink.mission_protocol import MissionProtocol, Peer
from server.mavlink.protocol_version import MSG_ID as PROTOCOL_VERSION_ID
from server.mavlink.protocol_version import protocol_version
from server.mavlink.telemetry import BUILDERS, DEFAULT_RATES_HZ
from server.mavlink.tlog import TlogWriter
from server.mavlink.vehicle import Vehicle
from server.realtime.clock import WALL_CLOCK, Clock
from server.service import TwinService

log = logging.getLogger("twin.mavlink")
TICK_S: Final = 0.01
"""Endpoint loop period (receive, timers, streaming), s."""
PEER_TIMEOUT_S: Final = 30.0
"""A peer silent this long ends its session (its tlog is closed)."""
CAPABILITIES: Final = (
    mav.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mav.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | mav.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
    | mav.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
)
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
        self._sink = Sink()
        self.mav = mav.MAVLink(self._sink, srcSystem=config.system_id, srcComponent=1)
        if config.signing_key is not None:
            self._setup_signing(self.mav, sign=True)
        self.missions = MissionProtocol(self.vehicle, self._send_to, self.note, clock)
        self.commands = CommandHandler(self.vehicle, self.set_interval, self.send_now, self.note)
        self.fleet = Fleet(service, config.home, lambda: self.vehicle.flight_id, clock)
        self.intervals_s: dict[int, float] = {k: 1.0 / hz for k, hz in DEFAULT_RATES_HZ.items()}
        self._next_s: dict[int, float] = {}
        self.sessions: dict[Peer, _Session] = {}
        self.targets: list[Peer] = [(config.target_host, p) for p in config.target_ports]
        self.stats = {
            "packets": 0,
            "messages": 0,
            "bad": 0,
            "rejected_signature": 0,
            "errors": 0,
            "commands": 0,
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
    def _encode(self, msg: Any) -> bytes:
        self._sink.buf = b""
        self.mav.send(msg)
        return self._sink.buf

    def _send_raw(self, data: bytes, peers: Iterable[Peer]) -> None:
        for peer in peers:
            try:
                self._sock.sendto(data, peer)
            except OSError:
                continue  # nobody listening there (ICMP refused) or buffer full
            s = self.sessions.get(peer)
            if s is not None and s.tlog is not None:
                s.tlog.write(data)

    def _send_to(self, msg: Any, peer: Peer) -> None:
        self._send_raw(self._encode(msg), [peer])

    def _peers(self) -> list[Peer]:
        return list(dict.fromkeys([*self.targets, *self.sessions]))

    def broadcast(self, msg: Any) -> None:
        self._send_raw(self._encode(msg), self._peers())

    def note(self, text: str, severity: int = mav.MAV_SEVERITY_INFO) -> None:
        """STATUSTEXT to every peer."""
        self.broadcast(mav.MAVLink_statustext_message(severity, text[:50].encode(), 0, 0))

    def set_interval(self, msg_id: int, interval_us: float) -> bool:
        if msg_id not in BUILDERS:
            return False
        if interval_us == -1:
            self.intervals_s.pop(msg_id, None)
        elif interval_us == 0:
            hz = DEFAULT_RATES_HZ.get(msg_id)
            if hz is None:
                self.intervals_s.pop(msg_id, None)
            else:
                self.intervals_s[msg_id] = 1.0 / hz
        elif interval_us > 0:
            self.intervals_s[msg_id] = max(0.01, interval_us * 1e-6)
        else:
            return False
        self._next_s.pop(msg_id, None)
        return True

    def send_now(self, msg_id: int, peer: Peer) -> bool:
        if msg_id == mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            self._send_to(self._autopilot_version(), peer)
        elif msg_id == PROTOCOL_VERSION_ID:
            self._send_to(protocol_version(), peer)
        elif msg_id in BUILDERS:
            self._send_to(BUILDERS[msg_id](self.vehicle.view()), peer)
        else:
            return False
        return True

    def _autopilot_version(self) -> Any:
        return mav.MAVLink_autopilot_version_message(
            CAPABILITIES,
            0x01000000,
            0,
            0,
            0,
            [0] * 8,
            [0] * 8,
            [0] * 8,
            0,
            0,
            self.config.system_id,
            [0] * 18,
        )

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

    def _for_us(self, m: Any) -> bool:
        ts = getattr(m, "target_system", 0)
        tc = getattr(m, "target_component", 0)
        return ts in (0, self.config.system_id) and tc in (0, 1)

    def _dispatch(self, m: Any, peer: Peer) -> None:
        t = m.get_type()
        if t in ("HEARTBEAT", "RADIO_STATUS", "SYSTEM_TIME", "TIMESYNC"):
            return
        if not self._for_us(m):
            return
        if t in ("COMMAND_LONG", "COMMAND_INT"):
            self.stats["commands"] += 1
            try:
                result = self.commands.handle(m, peer)
            except Exception:  # still one ACK per command
                self.stats["errors"] += 1
                log.exception("command %s failed", m.command)
                result = mav.MAV_RESULT_FAILED
            self._send_to(
                mav.MAVLink_command_ack_message(
                    m.command, result, 0, 0, m.get_srcSystem(), m.get_srcComponent()
                ),
                peer,
            )
        elif self.missions.handle(m, peer):
            return
        elif t == "PARAM_REQUEST_LIST":
            p = self.vehicle.params
            for i in range(len(p)):
                self._send_param(i, peer)
        elif t == "PARAM_REQUEST_READ":
            self._param_read(m, peer)
        elif t == "PARAM_SET":
            name = _param_name(m.param_id)
            p = self.vehicle.params
            if p.get(name) is None or (self.vehicle.flying and name.startswith("TWIN_AIRFRAME")):
                return  # unknown parameter: no PARAM_VALUE (the protocol's "no such id")
            if not p.set(name, float(m.param_value)):
                self.note(f"param {name}: value refused", mav.MAV_SEVERITY_WARNING)
            self._send_param_all(p.index(name))
        elif t == "REQUEST_DATA_STREAM":
            pass  # superseded by SET_MESSAGE_INTERVAL; the default stream is always on

    def _param_read(self, m: Any, peer: Peer) -> None:
        p = self.vehicle.params
        if m.param_index >= 0:
            if p.by_index(int(m.param_index)) is not None:
                self._send_param(int(m.param_index), peer)
            return
        name = _param_name(m.param_id)
        if p.get(name) is not None:
            self._send_param(p.index(name), peer)

    def _param_msg(self, i: int) -> Any:
        p = self.vehicle.params
        row = p.by_index(i)
        assert row is not None
        return mav.MAVLink_param_value_message(
            row.name.encode(), row.value, mav.MAV_PARAM_TYPE_REAL32, len(p), i
        )

    def _send_param(self, i: int, peer: Peer) -> None:
        self._send_to(self._param_msg(i), peer)

    def _send_param_all(self, i: int) -> None:
        self.broadcast(self._param_msg(i))

    def _timers(self) -> None:
        now = self.clock.now()
        self.missions.poll()
        for seq in self.vehicle.update():
            self.broadcast(mav.MAVLink_mission_item_reached_message(seq))
        view = self.vehicle.view()
        for msg_id, period in self.intervals_s.items():
            due = self._next_s.get(msg_id, 0.0)
            if now >= due:
                self.broadcast(BUILDERS[msg_id](view))
                self._next_s[msg_id] = max(due + period, now) if due else now + period
        for pkt in self.fleet.packets():  # the other live flights, systems 2, 3, ...
            self._send_raw(pkt, self._peers())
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


def _param_name(raw: Any) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", errors="replace")
    return str(raw).split("\0", 1)[0]
