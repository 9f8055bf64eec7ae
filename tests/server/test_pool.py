"""``twin pool``: campaigns flown by a warm pool are the campaigns the command flies itself
(same rows, same errors), and the command falls back to its own workers whenever the pool
cannot be used (stale socket, other code); the pool survives its clients' Ctrl-C and kill.

One pool (one worker, its own socket and working directory) serves the module's
campaigns; every campaign is a short still-air line over a few seeds. No test asserts a
time (docs/testing.md): the start-up figures are measured in docs/performance.md.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from multiprocessing.connection import Listener
from pathlib import Path

import pytest

from server.campaign.pool_protocol import key_path, message, write_key
from server.campaign.source_stamp import identity_mismatch, source_identity, sources_hash
from tests.waiting import wait_until

ROOT = Path(__file__).resolve().parents[2]
TWIN = [sys.executable, "-m", "server.cli"]
METRICS_EXCLUDED = ("wall_s",)  # the only key of a row that is not a function of its task


@dataclass
class Pool:
    socket: Path
    log: Path
    proc: subprocess.Popen
    env: dict[str, str]

    def lines(self) -> list[str]:
        return self.log.read_text().splitlines()


def _start_pool(d: Path, *extra: str) -> Pool:
    sock = d / "run" / "pool.sock"
    log = d / "pool.log"
    env = {**os.environ, "TWIN_POOL_SOCKET": str(sock)}
    with open(log, "w") as f:
        # the pool's own directory is not the clients': their relative paths must
        # resolve against theirs
        proc = subprocess.Popen(
            [*TWIN, "pool", "--workers", "1", "--socket", str(sock), *extra],
            stdout=f, stderr=subprocess.STDOUT, cwd=d, env=env, start_new_session=True,
        )  # fmt: skip

    def ready() -> bool:
        if "ready" in log.read_text():
            return True
        assert proc.poll() is None, log.read_text()
        return False

    wait_until(ready, 600, "twin pool to be ready", poll_s=0.1)
    return Pool(sock, log, proc, env)


@pytest.fixture(scope="module")
def pool(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Pool]:
    p = _start_pool(tmp_path_factory.mktemp("pool"))
    yield p
    # SIGTERM stops it cleanly: exit 0, its socket and key removed
    p.proc.send_signal(signal.SIGTERM)
    assert p.proc.wait(timeout=120) == 0, p.log.read_text()
    assert not p.socket.exists() and not key_path(p.socket).exists()


def _interruptible() -> None:
    """SIGINT back to its default in the child (see tests/server/test_campaign.py)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _campaign_args(out: str | Path, seeds: int, *extra: str, mission: str) -> list[str]:
    return [*TWIN, "campaign", mission, "--airframe", "white", "--wind", "calm",
            "--seeds", str(seeds), "--json", "--out", str(out), *extra]  # fmt: skip


def _campaign(
    env: dict[str, str], out: str | Path, seeds: int = 2, *extra: str,
    cwd: Path = ROOT, mission: str = "missions/line.json",
) -> subprocess.CompletedProcess:  # fmt: skip
    return subprocess.run(
        _campaign_args(out, seeds, *extra, mission=mission),
        capture_output=True, text=True, timeout=600, cwd=cwd, env=env,
    )  # fmt: skip


def _summary(r: subprocess.CompletedProcess) -> dict:
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def _rows(out: Path) -> dict[int, dict]:
    rows = [json.loads(ln) for ln in (out / "runs.jsonl").read_text().splitlines()]
    return {r["seed"]: {k: v for k, v in r.items() if k not in METRICS_EXCLUDED} for r in rows}


def _served(pool: Pool, needle: str) -> list[str]:
    return [ln for ln in pool.lines() if "campaign" in ln and needle in ln]


def test_a_pooled_campaign_has_the_rows_of_the_commands_own(pool: Pool, tmp_path: Path):
    # GIVEN a working directory of the client's own (not the pool's) with a mission file
    work = tmp_path / "work"
    work.mkdir()
    shutil.copy(ROOT / "missions/line.json", work / "line.json")
    # WHEN the same campaign runs through the pool and with --no-pool, relative paths
    r_pool = _campaign(pool.env, "pooled", 2, cwd=work, mission="line.json")
    r_own = _campaign(pool.env, "own", 2, "--no-pool", cwd=work, mission="line.json")
    s_pool, s_own = _summary(r_pool), _summary(r_own)
    # THEN the pool says it served the first, and only the first
    assert s_pool["pool"] is True and s_pool["backend"] == "local (pool)"
    assert s_pool["workers"] == 1 and s_pool["new_runs"] == 2
    assert s_own["pool"] is False and s_own["backend"] == "local"
    assert len(_served(pool, "pooled")) == 1 and not _served(pool, "own")
    # AND both wrote into the client's directory, with bit-identical rows
    assert _rows(work / "pooled") == _rows(work / "own")
    assert sorted(_rows(work / "pooled")) == [0, 1]
    assert s_pool["rms_position_error_m_p95"] == s_own["rms_position_error_m_p95"]
    # AND the client printed the report line as the command does
    assert f"report: {Path('pooled') / 'report.html'}" in r_pool.stderr
    assert (work / "pooled" / "report.html").exists()


def test_the_client_imports_no_numerics_when_the_pool_flies(pool: Pool, tmp_path: Path):
    # GIVEN `twin campaign` run in-process by a fresh interpreter, through the pool
    code = (
        "import sys; from server.cli import main\n"
        f"code = main({_campaign_args(tmp_path / 'o', 1, mission='missions/line.json')[3:]!r})\n"
        "heavy = ('numpy', 'numba', 'scipy', 'pydantic', 'sim', 'missions', 'matplotlib')\n"
        "print(code, sorted(m for m in heavy if m in sys.modules))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=600, cwd=ROOT, env=pool.env)  # fmt: skip
    # THEN the campaign succeeded in the pool and the client never loaded the twin
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout.strip().splitlines()[-2])
    assert summary["pool"] is True
    assert r.stdout.strip().splitlines()[-1] == "0 []"


@pytest.mark.parametrize("extra", [["--seeds", "0"], ["--wind", "BADFILE"]])
def test_bad_input_through_the_pool_is_the_same_line_and_exit_2(
    pool: Pool, tmp_path: Path, extra: list[str]
):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "version: 1\nname: b\ngusts:\n  - {amplitude_mps: -2, length_m: 5, start_s: 1}\n"
    )
    extra = [str(bad) if a == "BADFILE" else a for a in extra]
    before = len(pool.lines())
    r_pool = _campaign(pool.env, tmp_path / "o", 2, *extra)
    r_own = _campaign(pool.env, tmp_path / "o", 2, *extra, "--no-pool")
    # THEN both exit 2 with one and the same line, and the pool did check the first
    assert r_pool.returncode == r_own.returncode == 2, (r_pool.stderr, r_own.stderr)
    lines = [ln for ln in r_pool.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), r_pool.stderr
    assert lines == [ln for ln in r_own.stderr.splitlines() if ln.strip()]
    assert any("bad input" in ln for ln in pool.lines()[before:]), pool.lines()
    assert not (tmp_path / "o").exists()  # refused before anything was written


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_the_pool_serves_on_after_its_client_is_interrupted(pool: Pool, tmp_path: Path, sig):
    out = tmp_path / "o"
    runs = out / "runs.jsonl"
    p = subprocess.Popen(
        _campaign_args(out, 16, mission="missions/line.json"), cwd=ROOT, env=pool.env,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True, preexec_fn=_interruptible,
    )  # fmt: skip

    def three_rows() -> bool:
        assert p.poll() is None, p.communicate()
        return runs.exists() and len(runs.read_text().splitlines()) >= 3

    wait_until(three_rows, 600, "3 rows", poll_s=0.05)
    # WHEN the client is interrupted (Ctrl-C) or killed mid-campaign
    os.killpg(p.pid, sig)
    _, err = p.communicate(timeout=120)
    if sig == signal.SIGINT:
        # THEN Ctrl-C exits 130 with the resume line, the pool having stopped the flights
        assert p.returncode == 130, err
        assert "resume" in err
    wait_until(lambda: _served(pool, f"--out {out} "), 120, "the pool to end the campaign")
    assert "cancelled" in _served(pool, f"--out {out} ")[0]
    kept = [json.loads(ln) for ln in runs.read_text().splitlines()]  # complete rows only
    assert 3 <= len(kept) < 16
    # AND the pool flies the same command again, resuming: only the missing seeds
    s = _summary(_campaign(pool.env, out, 16))
    assert s["pool"] is True and s["resumed_runs"] == len(kept)
    assert s["new_runs"] == 16 - len(kept)
    assert sorted(_rows(out)) == list(range(16))


def test_a_second_client_is_queued_and_then_served(pool: Pool, tmp_path: Path):
    first = subprocess.Popen(
        _campaign_args(tmp_path / "a", 20, mission="missions/line.json"), cwd=ROOT,
        env=pool.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    runs = tmp_path / "a" / "runs.jsonl"
    wait_until(lambda: runs.exists() and runs.read_text(), 600, "a first row", poll_s=0.05)
    # WHEN a second campaign comes while the first flies
    second = _campaign(pool.env, tmp_path / "b", 2)
    out, err = first.communicate(timeout=600)
    # THEN it was told it is queued, and both were flown by the pool
    assert "queued" in second.stderr, second.stderr
    assert _summary(second)["pool"] is True
    assert first.returncode == 0, err
    assert json.loads(out.strip().splitlines()[-1])["runs"] == 20


def _stale_socket(d: Path) -> Path:
    """A socket file nobody listens on (a pool that was killed), with its key."""
    d.mkdir(mode=0o700)
    sock = d / "pool.sock"
    s = socket.socket(socket.AF_UNIX)
    s.bind(str(sock))
    s.close()
    write_key(key_path(sock))
    return sock


def test_a_stale_socket_falls_back_to_the_commands_own_workers(tmp_path: Path):
    sock = _stale_socket(tmp_path / "run")
    env = {**os.environ, "TWIN_POOL_SOCKET": str(sock)}
    r = _campaign(env, tmp_path / "o", 2)
    # THEN the command flew the campaign itself, without a word about the pool
    s = _summary(r)
    assert s["pool"] is False and s["runs"] == 2
    assert "pool" not in r.stderr


class FakePool:
    """A listener that says hello as a pool of other code would, and records requests."""

    def __init__(self, sock: Path, identity: dict[str, str]) -> None:
        sock.parent.mkdir(mode=0o700)
        self.listener = Listener(str(sock), family="AF_UNIX", authkey=write_key(key_path(sock)))
        self.identity = identity
        self.requests: list[dict] = []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        with self.listener.accept() as conn:
            conn.send(message("hello", protocol=1, identity=self.identity, workers=1, pid=1))
            try:
                if conn.poll(30):
                    self.requests.append(conn.recv())
            except EOFError:
                pass


def test_a_pool_of_other_code_is_refused_and_the_command_flies_itself(tmp_path: Path):
    # GIVEN a pool whose sources differ from this checkout's (a file edited since it started)
    theirs = {**source_identity(), "sources": "0123456789abcdef"}
    sock = tmp_path / "run" / "pool.sock"
    fake = FakePool(sock, theirs)
    env = {**os.environ, "TWIN_POOL_SOCKET": str(sock)}
    r = _campaign(env, tmp_path / "o", 2)
    # THEN the command says so in one line and flies the campaign itself
    s = _summary(r)
    assert s["pool"] is False and s["runs"] == 2
    notes = [ln for ln in r.stderr.splitlines() if ln.startswith("note:")]
    assert len(notes) == 1 and "source file" in notes[0] and "changed" in notes[0], r.stderr
    fake.thread.join(60)
    assert fake.requests == []  # the campaign was never handed to it


def test_the_identity_follows_the_python_sources(tmp_path: Path):
    # GIVEN a package of two modules and a data file
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "a.py").write_text("x = 1\n")
    (pkg / "sub" / "b.py").write_text("y = 2\n")
    (pkg / "data.json").write_text("{}")
    h0 = sources_hash([str(pkg)])
    # WHEN a data file or a byte-identical rewrite changes THEN the hash does not
    (pkg / "data.json").write_text('{"changed": 1}')
    (pkg / "a.py").write_text("x = 1\n")
    assert sources_hash([str(pkg)]) == h0
    # WHEN a module's bytes change, or a module is added THEN it does
    (pkg / "sub" / "b.py").write_text("y = 3\n")
    h1 = sources_hash([str(pkg)])
    assert h1 != h0
    (pkg / "c.py").write_text("")
    assert sources_hash([str(pkg)]) != h1
    # AND a mismatch of any part of the identity names what differs
    me = source_identity()
    assert identity_mismatch(me, dict(me)) is None
    assert "another checkout" in str(identity_mismatch(me, {**me, "root": "/elsewhere"}))
    assert "changed" in str(identity_mismatch(me, {**me, "sources": "x"}))


def test_twin_pool_refuses_bad_options_in_one_line(pool: Pool, tmp_path: Path):
    open_dir = tmp_path / "open"
    open_dir.mkdir(mode=0o755)
    open_dir.chmod(0o755)
    cases = [
        (["--workers", "0"], "field 'workers'"),
        (["--idle-exit-s", "-1"], "field 'idle-exit-s'"),
        (["--socket", str(open_dir / "pool.sock")], "field 'socket'"),
        (["--socket", str(pool.socket)], "already serves"),  # the module's pool
    ]
    for extra, needle in cases:
        r = subprocess.run([*TWIN, "pool", *extra], capture_output=True, text=True,
                           timeout=120, cwd=ROOT)  # fmt: skip
        lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
        assert r.returncode == 2 and len(lines) == 1, (extra, r.stderr)
        assert lines[0].startswith("error: ") and needle in lines[0], lines[0]
    assert pool.socket.exists()  # the refused second pool left the first one's socket


def test_twin_pool_stops_by_itself_when_idle(tmp_path: Path):
    p = _start_pool(tmp_path, "--idle-exit-s", "1")
    assert p.proc.wait(timeout=120) == 0, p.log.read_text()
    assert "no client" in p.log.read_text() and not p.socket.exists()


def test_a_pool_stopped_mid_campaign_keeps_the_rows_and_removes_its_socket(tmp_path: Path):
    (tmp_path / "p").mkdir()
    p = _start_pool(tmp_path / "p")
    out = tmp_path / "o"
    runs = out / "runs.jsonl"
    client = subprocess.Popen(
        _campaign_args(out, 16, mission="missions/line.json"), cwd=ROOT, env=p.env,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    wait_until(lambda: runs.exists() and len(runs.read_text().splitlines()) >= 2, 600,
               "2 rows", poll_s=0.05)  # fmt: skip
    # WHEN the pool is stopped (SIGTERM) while it flies the campaign
    p.proc.send_signal(signal.SIGTERM)
    _, err = client.communicate(timeout=120)
    # THEN the client says so and exits 130, the finished rows kept; the pool exits 0
    # having removed its socket and key
    assert client.returncode == 130, err
    assert "stopped during the campaign" in err and "resume" in err
    assert p.proc.wait(timeout=120) == 0, p.log.read_text()
    assert not p.socket.exists() and not key_path(p.socket).exists()
    kept = [json.loads(ln) for ln in runs.read_text().splitlines()]
    assert 2 <= len(kept) < 16
