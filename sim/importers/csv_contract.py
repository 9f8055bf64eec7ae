"""The open CSV contract for the diagnosis tool (docs/diagnosis.md §Inputs).

Any tool can hand the twin a flight as a plain CSV plus a JSON sidecar
(``flight.csv`` + ``flight.meta.json``, docs/recording-format.md §1), or as a native
twin recording. The diagnosis needs at least:

- ``t_s`` (s), ``p_W_m_{x,y,z}`` (m, ENU), ``v_W_mps_{x,y,z}`` (m/s, ENU),
  ``q_WB_{w,x,y,z}`` (Hamilton, body FLU / ``k_B`` = thrust axis to ENU),
  ``w_B_radps_{x,y,z}`` (rad/s, body);
- per rotor either ``rotor_radps_<i>`` (measured speed, rad/s) or ``rotor_cmd_<i>``
  (normalised command in [0, 1]) or ``rotor_cmd_radps_<i>`` (commanded speed, rad/s).

Optional: ``acc_B_mps2_{x,y,z}`` (specific force, m/s^2, +g along k_B at hover),
``battery_V``, ``battery_A``, ``elevon_rad_<i>``, ``wind_W_mps_{x,y,z}``, ``contact``.

Quaternions must be unit: a norm off by more than :data:`QUAT_REFUSE` (0.05) is refused
naming the column (a wrong convention or a scaled export, not rounding); off by more than
:data:`QUAT_RENORMALISE` (1e-3) it is renormalised, with a warning naming the norm (an
unnormalised q scales every rotation by |q|^2: a norm of 1.013 scales them by 1.026).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from sim.recording import MAGIC, Recording, read_recording

CONTRACT_REQUIRED: tuple[str, ...] = (
    "t_s",
    "p_W_m_x", "p_W_m_y", "p_W_m_z",
    "v_W_mps_x", "v_W_mps_y", "v_W_mps_z",
    "q_WB_w", "q_WB_x", "q_WB_y", "q_WB_z",
    "w_B_radps_x", "w_B_radps_y", "w_B_radps_z",
)  # fmt: skip
ROTOR_GROUPS: tuple[str, ...] = ("rotor_radps", "rotor_cmd_radps", "rotor_cmd")
"""Per-rotor input groups, in order of preference (measured speed first)."""


QUAT_RENORMALISE = 1e-3
QUAT_REFUSE = 0.05


class ContractError(ValueError):
    """A recording does not satisfy the CSV contract; the message names the field."""


class ContractWarning(UserWarning):
    """A recording was repaired on import (e.g. quaternions renormalised)."""


def check_quaternion(rec: Recording, group: str = "q_WB") -> str | None:
    """Refuse (|1 - |q|| > 0.05) or renormalise in place (> 1e-3) ``group``; returns the
    warning line when renormalised (also issued as :class:`ContractWarning` and kept in
    ``rec.meta["extra"]["import_warnings"]``), else None."""
    names = [f"{group}_{c}" for c in "wxyz"]
    q = np.stack([rec.columns[n] for n in names], axis=1)
    norm = np.linalg.norm(q, axis=1)
    if not np.all(np.isfinite(norm)):
        i = int(np.argmax(~np.isfinite(norm)))
        raise ContractError(f"field {names[0]!r}: row {i} is not a finite quaternion")
    dev = np.abs(norm - 1.0)
    i = int(np.argmax(dev))
    if dev[i] > QUAT_REFUSE:
        raise ContractError(
            f"field {names[0]!r}: quaternion norm {norm[i]:.4f} at row {i} (t_s = "
            f"{rec.t_s[i]:.3f}) is not 1 (> {QUAT_REFUSE} off): refused, check the "
            "quaternion convention and scaling"
        )
    if dev[i] > QUAT_RENORMALISE:
        for k, n in enumerate(names):
            rec.columns[n] = q[:, k] / norm
        msg = (f"field {names[0]!r}: quaternion norm up to {norm[i]:.4f} (row {i}); "
               "renormalised to 1")  # fmt: skip
        warnings.warn(msg, ContractWarning, stacklevel=2)
        extra = rec.meta.setdefault("extra", {})
        if isinstance(extra, dict):
            extra.setdefault("import_warnings", []).append(msg)
        return msg
    return None


def rotor_group(rec: Recording) -> str:
    """The per-rotor input group the diagnosis will use (see :data:`ROTOR_GROUPS`)."""
    n = rec.n_rotors
    for g in ROTOR_GROUPS:
        if all(f"{g}_{i}" in rec.columns for i in range(n)):
            return g
    raise ContractError(
        f"field 'rotor_radps_0': missing in {rec.source}; the contract needs rotor_radps_<i>, "
        f"rotor_cmd_radps_<i> or rotor_cmd_<i> for i = 0..{n - 1}"
    )


def check_contract(rec: Recording) -> str:
    """Raise :class:`ContractError` naming the first missing or bad field; return the
    per-rotor input group."""
    for name in CONTRACT_REQUIRED:
        if name not in rec.columns:
            raise ContractError(
                f"field {name!r}: missing in {rec.source} (required by the contract)"
            )
    if rec.n_samples < 50:
        raise ContractError(
            f"field 't_s': {rec.n_samples} samples in {rec.source}; need at least 50"
        )
    dt = np.diff(rec.t_s)
    if not np.all(dt > 0):
        i = int(np.argmax(~(dt > 0)))
        raise ContractError(
            f"field 't_s': value {rec.t_s[i + 1]!r} at row {i + 1} is not after the previous"
            " sample (times must increase)"
        )
    check_quaternion(rec)
    return rotor_group(rec)


def load_contract_csv(path: str | Path) -> Recording:
    """Read a native recording or a plain CSV + sidecar and check the contract; a plain CSV
    written by another tool also gets the frame and unit checks of
    :func:`sim.importers.checks.check_conversion` (gravity, velocity vs position)."""
    rec = read_recording(path)
    check_contract(rec)
    with Path(path).open(encoding="utf-8-sig", errors="replace") as fh:
        native = fh.readline().startswith(MAGIC.rstrip())
    if not native:
        from sim.importers.checks import check_conversion

        check_conversion(rec)
    return rec
