"""Closing the service while a kernel compile runs (server/service/twin_service.py).

On a fresh machine the first ``twin serve`` compiles every airframe's kernels on the
warm-up thread after the default one is ready; a Ctrl-C then finalised the interpreter
under LLVM (which compiles without the GIL) and the process died on an LLVM assertion.
``close()`` now waits for the compile in progress and warms no further airframe."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import pytest

from server.service import TwinService
from server.settings import TwinSettings
from sim import airframes


class _Compiling:
    """The real airframe, whose warm-up blocks until the test lets the compile end."""

    def __init__(self, real: Any, log: list[str], started: threading.Event,
                 release: threading.Event) -> None:  # fmt: skip
        self._real, self._log, self._started, self._release = real, log, started, release

    def warm_up(self) -> None:
        self._log.append(f"warm {self._real.name}")
        self._started.set()
        assert self._release.wait(60)
        self._log.append(f"compiled {self._real.name}")

    def __getattr__(self, name: str) -> Any:
        return getattr(self._real, name)


def test_close_waits_for_the_compile_in_progress_and_warms_no_other_airframe(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """GIVEN a service whose warm-up thread is inside the default airframe's compile WHEN
    close() is called THEN it has not returned while the compile runs, returns once the
    compile ends, and no other airframe's warm-up starts after it."""
    log: list[str] = []
    started, release = threading.Event(), threading.Event()
    real_get = airframes.get_airframe
    monkeypatch.setattr(
        airframes, "get_airframe", lambda name: _Compiling(real_get(name), log, started, release)
    )
    svc = TwinService(TwinSettings(data_dir=tmp_path / "data", viewer=False))
    svc.start(loop_thread=False)
    assert started.wait(60)
    closer = threading.Thread(target=lambda: (svc.close(), log.append("closed")))
    closer.start()
    closer.join(0.5)
    assert closer.is_alive() and "closed" not in log  # still waiting for the compile
    release.set()
    closer.join(60)
    assert not closer.is_alive()
    assert log == ["warm white", "compiled white", "closed"]
