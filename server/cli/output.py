"""What every ``twin`` command prints: the JSON result, the one-line bad-input error, the
human console and the progress bar.

- With ``--json`` the last line of stdout is one JSON object (non-finite floats as ``null``,
  arrays as lists, paths as strings); the human text then goes to stderr.
- Bad input (a file, an airframe, an option value) is one line ``error: field 'F': ...`` on
  stderr and exit code :data:`EXIT_BAD_INPUT`, without a traceback; argparse's usage errors
  are one line too (:class:`TwinParser`).
- Progress bars draw on stderr, so they never mix with the JSON line.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, TypeVar

if TYPE_CHECKING:
    from rich.console import Console

    from missions.errors import MissionError

EXIT_BAD_INPUT = 2
"""Exit code of a command refused for its input."""
EXIT_FAILED = 1
"""Exit code of a command that failed after its input was accepted."""
EXIT_INTERRUPTED = 130
"""Exit code of a command stopped by Ctrl-C (128 + SIGINT), its finished work kept."""

T = TypeVar("T")


class TwinParser(argparse.ArgumentParser):
    """argparse whose usage errors are one line and exit :data:`EXIT_BAD_INPUT`."""

    def error(self, message: str) -> NoReturn:
        print(f"twin {self.prog.split()[-1]}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


class BadInputError(Exception):
    """Bad input found by a check whose caller reports it: ``str(e)`` is the one line
    after ``error: `` (``twin campaign`` exits 2 with it through :func:`bad_input`; a
    ``twin pool`` sends it to its client, which does the same)."""


def bad_input(message: str) -> NoReturn:
    """Print ``error: <message>`` (one line naming the field) and exit with code 2."""
    print(f"error: {message}", file=sys.stderr)
    raise SystemExit(EXIT_BAD_INPUT)


def mission_error_line(e: MissionError, mission_file: str) -> str:
    """The one line of a mission error, naming ``mission_file`` if the error does not."""
    return str(e) if e.source is not None else str(e.with_source(mission_file))


def bad_mission(e: MissionError, mission_file: str) -> NoReturn:
    """:func:`bad_input` for a mission error, naming ``mission_file`` if the error does not."""
    bad_input(mission_error_line(e, mission_file))


def _json_default(o: Any) -> Any:
    if hasattr(o, "tolist"):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(type(o).__name__)


def _finite(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_finite(x) for x in v]
    return v


def json_text(obj: dict[str, Any], indent: int | None = None) -> str:
    """``obj`` as JSON text (NaN and infinities as ``null``, arrays as lists, paths as text)."""
    return json.dumps(_finite(obj), default=_json_default, sort_keys=False, indent=indent)


def plain(obj: dict[str, Any]) -> dict[str, Any]:
    """``obj`` as plain Python data (dicts, lists, str, int, float, bool, None: arrays and
    numpy scalars as lists and numbers, paths as text), non-finite floats kept: what
    ``twin pool`` sends its client, which prints it as ``obj`` would have printed."""
    out: dict[str, Any] = json.loads(json.dumps(obj, default=_json_default, allow_nan=True))
    return out


def print_json(obj: dict[str, Any]) -> None:
    """Print ``obj`` as one JSON line (NaN and infinities as ``null``)."""
    print(json_text(obj))


def finish(result: dict[str, Any], as_json: bool) -> int:
    """End a command: print ``result`` as the JSON line if ``as_json``; exit code 0."""
    if as_json:
        print_json(result)
    return 0


def human_console(as_json: bool) -> Console:
    """The console of the human summary: stdout, or stderr when stdout carries the JSON."""
    from rich.console import Console

    return Console(stderr=as_json)


@contextmanager
def progress_bar(label: str, *, transient: bool = False) -> Iterator[Callable[[int, int], None]]:
    """A progress bar on stderr; yields ``update(done, total)``."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    columns = (TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=Console(stderr=True), transient=transient) as prog:
        task = prog.add_task(label, total=None)
        yield lambda done, total: prog.update(task, completed=done, total=total)


def tracked(label: str, total: int) -> Callable[[Iterable[T]], Iterable[T]]:
    """A wrapper of an iterable of ``total`` items that advances a :func:`progress_bar`."""

    def wrap(items: Iterable[T]) -> Iterable[T]:
        with progress_bar(label) as update:
            for i, x in enumerate(items):
                yield x
                update(i + 1, total)

    return wrap
