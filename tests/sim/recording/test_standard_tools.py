"""A recording opens with standard tools (csv module, numpy, pandas if installed)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from sim.recording import MAGIC, write_recording
from tests.tools import require_tool

from .builders import sample_columns, sample_meta


@pytest.fixture
def recording(tmp_path: Path) -> tuple[Path, dict[str, np.ndarray]]:
    from sim.recording import standard_column_names

    cols = sample_columns(standard_column_names(4), n=20)
    return write_recording(tmp_path / "f.csv", sample_meta(4), cols), cols


def test_numpy_genfromtxt(recording: tuple[Path, dict[str, np.ndarray]]) -> None:
    path, cols = recording
    data = np.genfromtxt(path, delimiter=",", names=True, skip_header=1)
    np.testing.assert_allclose(data["p_W_m_z"], cols["p_W_m_z"], rtol=5e-9)


def test_csv_module_and_json(recording: tuple[Path, dict[str, np.ndarray]]) -> None:
    path, cols = recording
    with path.open(newline="") as fh:
        first = fh.readline()
        meta = json.loads(first[len(MAGIC) :])
        rows = list(csv.DictReader(fh))
    assert meta["n_rotors"] == 4
    assert len(rows) == 20
    assert float(rows[3]["rotor_radps_2"]) == pytest.approx(cols["rotor_radps_2"][3], rel=5e-9)


def test_pandas_read_csv_with_comment(recording: tuple[Path, dict[str, np.ndarray]]) -> None:
    pd = require_tool("pandas")
    path, cols = recording
    df = pd.read_csv(path, comment="#")
    np.testing.assert_allclose(df["v_W_mps_y"].to_numpy(), cols["v_W_mps_y"], rtol=5e-9)
