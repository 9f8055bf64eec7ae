"""The data directory's layout and the only way to turn a stored name into a path.

Recording files are addressed by an id of the form ``[A-Za-z0-9_-]{1,64}``; any other id
is refused before a path is built, and the resolved path is checked to lie inside the
recordings directory, so a download can never escape the data directory.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

_ID = re.compile(r"^[A-Za-z0-9_-]{1,64}$")


class PathEscapeError(ValueError):
    """A name that would resolve outside the data directory (or is not a valid id)."""


@dataclass(frozen=True)
class DataDir:
    """Paths under one data directory (created on :meth:`ensure`)."""

    root: Path

    @property
    def database(self) -> Path:
        return self.root / "twin.sqlite3"

    @property
    def recordings(self) -> Path:
        return self.root / "recordings"

    @property
    def diagnoses(self) -> Path:
        """Diagnosis outputs, one directory per diagnosis (``twin diagnose --out``)."""
        return self.root / "diagnoses"

    def ensure(self) -> DataDir:
        """Create the directories; returns ``self`` with an absolute root."""
        root = self.root.expanduser().resolve()
        (root / "recordings").mkdir(parents=True, exist_ok=True)
        (root / "diagnoses").mkdir(parents=True, exist_ok=True)
        return DataDir(root)

    def diagnosis_dir(self, diagnosis_id: str) -> Path:
        """Directory of diagnosis ``diagnosis_id`` (``<root>/diagnoses/<id>``); the same id
        rule and containment check as :meth:`recording_path`."""
        if not isinstance(diagnosis_id, str) or not _ID.match(diagnosis_id):
            raise PathEscapeError(f"diagnosis id {diagnosis_id!r} is not a valid id")
        base = self.diagnoses.resolve()
        path = (base / diagnosis_id).resolve()
        if path.parent != base:
            raise PathEscapeError(f"diagnosis id {diagnosis_id!r} escapes the data directory")
        return path

    def recording_path(self, recording_id: str) -> Path:
        """Path of recording ``recording_id`` (``<root>/recordings/<id>.csv``).

        Raises
        ------
        PathEscapeError
            If the id has other characters than letters, digits, ``_`` and ``-``, or the
            path would lie outside the recordings directory.
        """
        if not isinstance(recording_id, str) or not _ID.match(recording_id):
            raise PathEscapeError(f"recording id {recording_id!r} is not a valid id")
        base = self.recordings.resolve()
        path = (base / f"{recording_id}.csv").resolve()
        if path.parent != base:
            raise PathEscapeError(f"recording id {recording_id!r} escapes the data directory")
        return path
