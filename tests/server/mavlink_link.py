"""Test helpers for the MAVLink endpoint: a started service + endpoint on loopback ports,
and a pymavlink ground station with bounded waits."""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

os.environ["MAVLINK20"] = "1"  # pymavlink's mavutil speaks MAVLink 2 only when told so

from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mav

from server.mavlink import EndpointConfig, Home, MavlinkEndpoint
from server.mavlink.system import Sink
from server.realtime.clock import ManualClock
from server.service import TwinService
from server.settings import TwinSettings

HOME = Home(47.397742, 8.545594, 488.0)


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextmanager
def twin_vehicle(
    tmp_path: Path,
    target_ports: tuple[int, ...] = (),
    signing_key: bytes | None = None,
    speed_factor: float = 1.0,
) -> Iterator[tuple[TwinService, MavlinkEndpoint]]:
    svc = TwinService(TwinSettings(data_dir=tmp_path / "data"))
    svc.start()
    assert svc.wait_ready(600), "the flight kernel did not load"  # numba: ~70 s when cold
    ep = MavlinkEndpoint(
        svc,
        EndpointConfig(
            bind_port=0,
            target_ports=target_ports,
            home=HOME,
            signing_key=signing_key,
            tlog_dir=tmp_path / "tlogs",
            speed_factor=speed_factor,
        ),
    ).start()
    try:
        yield svc, ep
    finally:
        ep.stop()
        svc.close()


@contextmanager
def manual_vehicle(
    tmp_path: Path, target_ports: tuple[int, ...] = (), settings: TwinSettings | None = None
) -> Iterator[tuple[TwinService, MavlinkEndpoint, ManualClock]]:
    """Service and endpoint on one manual clock, neither thread started: the test advances
    the clock and calls ``ep.tick()`` (and ``svc.loop.tick()``) itself. ``settings``: the
    service's (default: a data directory under ``tmp_path``)."""
    clock = ManualClock(1000.0)
    if settings is None:
        settings = TwinSettings(data_dir=tmp_path / "data")
    svc = TwinService(settings, clock=clock)
    svc.start(loop_thread=False)
    assert svc.wait_ready(600), "the flight kernel did not load"
    ep = MavlinkEndpoint(
        svc,
        EndpointConfig(bind_port=0, target_ports=target_ports, home=HOME, tlog_dir=None),
        clock=clock,
    )
    try:
        yield svc, ep, clock
    finally:
        ep.stop()
        svc.close()


def listener() -> socket.socket:
    """A UDP socket on a free loopback port (non-blocking), to receive the vehicle's stream."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
    s.bind(("127.0.0.1", 0))
    s.setblocking(False)
    return s


def drain(sock: socket.socket, parser: Any) -> list[Any]:
    """Every MAVLink message waiting on ``sock`` (loopback delivers within ``sendto``)."""
    out: list[Any] = []
    while True:
        try:
            data = sock.recv(65535)
        except BlockingIOError:
            return out
        out += parser.parse_buffer(data) or []


def gcs(port: int, source_system: int = 255) -> Any:
    """A pymavlink ground station talking to the vehicle on ``port`` (MAVLink 2)."""
    m = mavutil.mavlink_connection(
        f"udpout:127.0.0.1:{port}", source_system=source_system, dialect="ardupilotmega"
    )
    assert m.mavlink20(), "pymavlink is not speaking MAVLink 2"
    return m


def hello(m: Any, timeout_s: float = 5.0) -> Any:
    """Send heartbeats until the vehicle's heartbeat comes back; returns it."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        m.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        hb = m.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
        if hb is not None and hb.get_srcSystem() == 1:
            m.target_system, m.target_component = 1, 1
            return hb
    raise TimeoutError("no HEARTBEAT from the vehicle")


def wait(m: Any, mtype: str | list[str], timeout_s: float = 5.0, cond: Any = None) -> Any:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        msg = m.recv_match(
            type=mtype, blocking=True, timeout=max(0.01, deadline - time.monotonic())
        )
        if msg is not None and (cond is None or cond(msg)):
            return msg
    raise TimeoutError(f"no {mtype} within {timeout_s} s")


def command(m: Any, cmd: int, *params: float, timeout_s: float = 5.0) -> int:
    """COMMAND_LONG; returns the result of its COMMAND_ACK."""
    p = [*params, 0, 0, 0, 0, 0, 0, 0][:7]
    m.mav.command_long_send(1, 1, cmd, 0, *p)
    ack = wait(m, "COMMAND_ACK", timeout_s, lambda a: a.command == cmd)
    return int(ack.result)


def item(
    seq: int,
    cmd: int,
    lat_e7: int = 0,
    lon_e7: int = 0,
    alt: float = 0.0,
    p1: float = 0,
    p2: float = 0,
    p3: float = 0,
    p4: float = 0,
    frame: int = mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
) -> Any:
    return mav.MAVLink_mission_item_int_message(
        1, 1, seq, frame, cmd, 0, 1, p1, p2, p3, p4, lat_e7, lon_e7, alt, 0
    )


def upload(m: Any, items: list[Any], timeout_s: float = 10.0) -> int:
    """Upload a plan by the mission protocol; returns the MISSION_ACK type."""
    m.mav.mission_count_send(1, 1, len(items), 0)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        msg = m.recv_match(
            type=["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"],
            blocking=True,
            timeout=0.5,
        )
        if msg is None:
            continue
        if msg.get_type() == "MISSION_ACK":
            return int(msg.type)
        m.mav.send(items[msg.seq])
    raise TimeoutError("upload did not finish")


def download(m: Any, timeout_s: float = 10.0) -> list[Any]:
    m.mav.mission_request_list_send(1, 1, 0)
    cnt = wait(m, "MISSION_COUNT", timeout_s)
    out = []
    for seq in range(cnt.count):
        m.mav.mission_request_int_send(1, 1, seq, 0)
        out.append(wait(m, "MISSION_ITEM_INT", timeout_s, lambda it, s=seq: it.seq == s))
    m.mav.mission_ack_send(1, 1, 0, 0)
    return out


TICK_S = 0.01
"""Step of :meth:`Gcs.run`: the loop and the endpoint tick every 10 ms of the clock."""


class Gcs:
    """A ground station (system 255) feeding a manually ticked endpoint (its ``feed``) and
    reading its replies; :meth:`run` advances the shared manual clock."""

    def __init__(self, ep: MavlinkEndpoint, sock: socket.socket, svc: TwinService,
                 clock: ManualClock) -> None:  # fmt: skip
        self.ep, self.sock, self.svc, self.clock = ep, sock, svc, clock
        self.peer = ("127.0.0.1", int(sock.getsockname()[1]))
        self.sink = Sink()
        self.enc = mav.MAVLink(self.sink, srcSystem=255, srcComponent=190)
        self.parser = mav.MAVLink(None)
        self.seen: list[Any] = []

    def send(self, msg: Any) -> list[Any]:
        self.sink.buf = b""
        self.enc.send(msg)
        self.ep.feed(self.sink.buf, self.peer)
        got = drain(self.sock, self.parser)
        self.seen += got
        return got

    def run(self, seconds: float) -> list[Any]:
        """Advance the shared clock; tick the loop and the endpoint every 10 ms."""
        got: list[Any] = []
        for _ in range(round(seconds / TICK_S)):
            self.clock.advance(TICK_S)
            self.svc.loop.tick()
            self.ep.tick()
            got += drain(self.sock, self.parser)
        self.seen += got
        return got

    def command(self, sysid: int, cmd: int, *p: float) -> int:
        params = [*p, 0, 0, 0, 0, 0, 0, 0][:7]
        got = self.send(mav.MAVLink_command_long_message(sysid, 1, cmd, 0, *params))
        acks = [m for m in got if m.get_type() == "COMMAND_ACK" and m.command == cmd]
        assert len(acks) == 1 and acks[0].get_srcSystem() == sysid
        return int(acks[0].result)

    def upload(self, sysid: int, items: list[Any]) -> int:
        got = self.send(mav.MAVLink_mission_count_message(sysid, 1, len(items), 0))
        for _ in range(len(items) + 1):
            for m in got:
                assert m.get_srcSystem() == sysid or m.get_type() == "HEARTBEAT"
                if m.get_type() == "MISSION_ACK" and m.get_srcSystem() == sysid:
                    return int(m.type)
            req = [m for m in got if m.get_type() == "MISSION_REQUEST_INT"]
            assert req and req[0].get_srcSystem() == sysid
            it = items[req[0].seq]
            it.target_system = sysid
            got = self.send(it)
        raise AssertionError("upload did not end")
