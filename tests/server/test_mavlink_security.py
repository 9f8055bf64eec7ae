"""Signing, fuzzing and .tlog sessions of the MAVLink endpoint (pymavlink on loopback)."""

from __future__ import annotations

import random
import socket
import subprocess
import sys
from pathlib import Path

import pytest
from pymavlink import mavutil

from tests.waiting import wait_until

from .mavlink_link import command, download, gcs, hello, item, mav, twin_vehicle, upload, wait
from .test_mavlink import circle_plan

pytestmark = pytest.mark.slow
KEY = bytes(range(32))
N_FUZZ = 100_000


def test_signing_refuses_unsigned_and_badly_signed_commands(tmp_path: Path) -> None:
    with twin_vehicle(tmp_path, signing_key=KEY) as (_svc, ep):
        plain = gcs(ep.port, source_system=250)
        for _ in range(5):
            plain.mav.command_long_send(
                1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
            )
        wrong = gcs(ep.port, source_system=251)
        wrong.setup_signing(bytes(32), sign_outgoing=True)
        for _ in range(5):
            wrong.mav.command_long_send(
                1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
            )
        # all 10 arrived (a bounded wait on the count, not a sleep), none was obeyed
        wait_until(lambda: ep.stats["rejected_signature"] >= 10, 30, "10 rejected packets")
        assert not ep.vehicle.armed
        assert ep.stats["rejected_signature"] == 10 and ep.stats["commands"] == 0
        assert plain.recv_match(type="COMMAND_ACK", blocking=True, timeout=0.5) is None
        good = gcs(ep.port, source_system=252)
        good.setup_signing(KEY, sign_outgoing=True)
        hb = hello(good)
        assert hb.get_signed()  # the vehicle signs what it sends
        assert command(good, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
        assert ep.vehicle.armed


def _corpus() -> list[bytes]:
    enc = mav.MAVLink(None, srcSystem=255, srcComponent=190)
    msgs = [
        mav.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3),
        mav.MAVLink_command_long_message(
            1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
        ),
        mav.MAVLink_command_long_message(1, 1, mav.MAV_CMD_MISSION_START, 0, 0, 0, 0, 0, 0, 0, 0),
        mav.MAVLink_command_int_message(1, 1, 6, mav.MAV_CMD_NAV_LAND, 0, 0, 0, 0, 0, 0, 1, 2, 3.0),
        mav.MAVLink_mission_count_message(1, 1, 3, 0),
        mav.MAVLink_mission_clear_all_message(1, 1, 0),
        mav.MAVLink_param_set_message(1, 1, b"TWIN_SEED", 7.0, mav.MAV_PARAM_TYPE_REAL32),
        mav.MAVLink_param_request_list_message(1, 1),
        mav.MAVLink_mission_request_list_message(1, 1, 0),
        item(0, mav.MAV_CMD_NAV_TAKEOFF, 1, 2, 5.0),
        mav.MAVLink_mission_set_current_message(1, 1, 2),
    ]
    return [bytes(m.pack(enc)) for m in msgs]


def _mutate(rng: random.Random, pkt: bytes) -> bytes:
    b = bytearray(pkt)
    op = rng.randrange(6)
    if op == 0:  # bit flips (CRC not recomputed)
        for _ in range(rng.randint(1, 8)):
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
    elif op == 1:  # truncation
        b = b[: rng.randrange(len(b))]
    elif op == 2:  # garbage appended / length byte changed
        b[1] = rng.randrange(256)
        b += bytes(rng.randrange(256) for _ in range(rng.randrange(40)))
    elif op == 3:  # random bytes replaced
        for _ in range(rng.randint(1, 20)):
            b[rng.randrange(len(b))] = rng.randrange(256)
    elif op == 4:  # two packets glued, the first cut
        b = b[: rng.randrange(1, len(b))] + bytearray(pkt)[::-1]
    else:  # header of one, body of random
        b = b[:10] + bytearray(rng.randrange(256) for _ in range(rng.randrange(300)))
    if pkt in bytes(b):  # the mutation left the valid packet whole (e.g. same byte written)
        i = rng.randrange(1, len(pkt) - 2)
        b = bytearray(pkt)
        b[i] ^= 1 << rng.randrange(8)
    return bytes(b)


def _fuzz_packets(rng: random.Random, n: int) -> list[bytes]:
    corpus = _corpus()
    out = []
    for _ in range(n):
        k = rng.random()
        if k < 0.3:
            pkt = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300)))
        elif k < 0.4:  # random bytes behind a MAVLink 2 magic
            pkt = b"\xfd" + bytes(rng.randrange(256) for _ in range(rng.randrange(300)))
        else:
            pkt = _mutate(rng, rng.choice(corpus))
        out.append(pkt or b"\x00")
    return out


def test_fuzz_100k_packets_no_crash_no_state_change(tmp_path: Path) -> None:
    """100 000 corrupt packets handed to the endpoint's datagram handler (``feed``, what
    the socket thread calls for each datagram): every one is counted, none raises, none
    changes the plan, the parameters, arming or the stored missions and flights. The
    socket path is then checked with normal traffic (UDP may drop a flood on a loaded
    machine, so the flood itself does not go through it)."""
    with twin_vehicle(tmp_path) as (svc, ep):
        m = gcs(ep.port)
        hello(m)
        assert upload(m, circle_plan()) == mav.MAV_MISSION_ACCEPTED
        before = (
            list(ep.vehicle.items),
            ep.vehicle.mission_id,
            ep.vehicle.armed,
            {n: ep.vehicle.params.value(n) for n in ep.vehicle.params.names},
            len(svc.list_missions()),
            len(svc.list_flights()),
        )
        packets = _fuzz_packets(random.Random(20261215), N_FUZZ)
        n0, errors0 = ep.stats["packets"], ep.stats["errors"]
        peer = ("127.0.0.1", 9)  # a ground station that never listens (discard port)
        for pkt in packets:
            ep.feed(pkt, peer)
        print(f"fuzz: {len(packets)} fed, stats {ep.stats}")
        assert ep.stats["packets"] - n0 == N_FUZZ
        assert ep.alive and ep.stats["errors"] == errors0 == 0
        # still answering normal traffic, and nothing changed. First drop what the vehicle
        # streamed to this ground station meanwhile (a full socket buffer drops replies)
        while m.recv_match(blocking=False) is not None:
            pass
        hello(m)
        m.mav.param_request_read_send(1, 1, b"TWIN_SEED", -1)
        pv = wait(m, "PARAM_VALUE", cond=lambda p: p.param_id == "TWIN_SEED")
        assert pv.param_value == 0
        assert [it.seq for it in download(m)] == [it.seq for it in before[0]]
        after = (
            list(ep.vehicle.items),
            ep.vehicle.mission_id,
            ep.vehicle.armed,
            {n: ep.vehicle.params.value(n) for n in ep.vehicle.params.names},
            len(svc.list_missions()),
            len(svc.list_flights()),
        )
        assert after == before
        assert command(m, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED


def test_a_burst_over_udp_is_received_whole(tmp_path: Path) -> None:
    """The socket path under a burst: 2 000 corrupt datagrams sent in batches of 100, each
    batch waited for (bounded) before the next; loopback within the 1 MiB receive buffer
    delivers all of them, and every one is counted."""
    with twin_vehicle(tmp_path) as (_svc, ep):
        packets = _fuzz_packets(random.Random(7), 2_000)
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        n0 = ep.stats["packets"]
        for i in range(0, len(packets), 100):
            for pkt in packets[i : i + 100]:
                sock.sendto(pkt, ("127.0.0.1", ep.port))
            sent = i + 100
            wait_until(lambda s=sent: ep.stats["packets"] - n0 >= s, 60, f"{sent} packets")
        sock.close()
        assert ep.stats["packets"] - n0 == len(packets) and ep.stats["errors"] == 0
        assert ep.alive


def test_each_session_is_a_tlog_that_pymavlink_and_mavlogdump_open(tmp_path: Path) -> None:
    with twin_vehicle(tmp_path) as (_svc, ep):
        m = gcs(ep.port, source_system=254)
        hello(m)
        assert command(m, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mav.MAV_RESULT_ACCEPTED
        wait(m, "GLOBAL_POSITION_INT")
    logs = list((tmp_path / "tlogs").glob("*.tlog"))
    assert len(logs) == 1
    log = mavutil.mavlink_connection(str(logs[0]), dialect="ardupilotmega")
    seen: dict[tuple[int, str], int] = {}
    while True:
        msg = log.recv_match(blocking=False)
        if msg is None:
            break
        key = (msg.get_srcSystem(), msg.get_type())
        seen[key] = seen.get(key, 0) + 1
    assert seen.get((254, "HEARTBEAT")) and seen.get((254, "COMMAND_LONG"))
    assert seen.get((1, "HEARTBEAT")) and seen.get((1, "COMMAND_ACK"))
    assert seen.get((1, "GLOBAL_POSITION_INT"))
    dump = Path(sys.executable).with_name("mavlogdump.py")
    out = subprocess.run(
        [sys.executable, str(dump), "--types", "COMMAND_ACK", str(logs[0])],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 0 and "COMMAND_ACK" in out.stdout, out.stderr[-500:]
