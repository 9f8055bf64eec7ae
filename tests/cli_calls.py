"""Calling ``twin`` in-process from a test: the one check of the bad-input contract."""

from __future__ import annotations

import pytest

from server.cli import main
from server.cli.output import EXIT_BAD_INPUT


def twin_bad_input(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    """Run ``twin argv``, which must refuse its input: exit code 2 and exactly one line on
    stderr with no traceback (docs/cli.md, the output contract). Returns that line."""
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    return err
