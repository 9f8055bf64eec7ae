"""The open CSV contract: a plain CSV + JSON sidecar written by another tool."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sim.importers import ContractError, check_contract, load_any


def _write(tmp: Path, drop: str | None = None) -> Path:
    t = np.arange(0, 2.0, 0.01)
    cols = {"t_s": t}
    for g in ("p_W_m", "v_W_mps", "w_B_radps", "acc_B_mps2"):
        for c in "xyz":
            cols[f"{g}_{c}"] = np.zeros_like(t)
    cols["acc_B_mps2_z"] += 9.81
    for c in "wxyz":
        cols[f"q_WB_{c}"] = np.ones_like(t) if c == "w" else np.zeros_like(t)
    for i in range(4):
        cols[f"rotor_radps_{i}"] = np.full_like(t, 270.0)
    if drop:
        cols.pop(drop)
    path = tmp / "flight.csv"
    names = list(cols)
    with path.open("w") as fh:  # what any tool's CSV writer produces: header + rows
        fh.write(",".join(names) + "\r\n")
        for k in range(len(t)):
            fh.write(",".join(f"{cols[n][k]:.6f}" for n in names) + "\r\n")
    meta = {"format": "twin-recording", "format_version": 1, "airframe": "white",
            "mission": None, "wind_scenario": None, "wind_seed": None, "seed": None,
            "allocation": None, "physics_rate_hz": None, "control_rate_hz": None,
            "record_rate_hz": 100, "n_rotors": 4, "phase_names": {},
            "software_version": "other-tool 1.0", "extra": {}}  # fmt: skip
    (tmp / "flight.meta.json").write_text(json.dumps(meta))
    return path


def test_plain_csv_with_sidecar_is_accepted(tmp_path: Path) -> None:
    rec = load_any(_write(tmp_path))
    assert check_contract(rec) == "rotor_radps"
    assert rec.n_samples == 200


def test_missing_contract_field_is_named(tmp_path: Path) -> None:
    with pytest.raises(ContractError, match="field 'w_B_radps_y': missing"):
        load_any(_write(tmp_path, drop="w_B_radps_y"))


def test_plain_csv_in_the_wrong_frame_is_refused(tmp_path: Path) -> None:
    """Another tool's CSV with the specific force in FRD (z down, -9.81 at rest) is refused
    naming the column, not diagnosed as a 2 g thrust error."""
    path = _write(tmp_path)
    text = path.read_text().replace(",9.810000,", ",-9.810000,")
    path.write_text(text)
    with pytest.raises(ContractError, match="field 'acc_B_mps2_z'"):
        load_any(path)
