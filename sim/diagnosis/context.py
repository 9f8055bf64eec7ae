"""Everything the catalogue's regressors need, computed once per recording."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray


@dataclass
class Context:
    """Per-sample quantities of the samples the diagnosis uses (all in SI, body frame B).

    Attributes
    ----------
    t_s : (N,) sample times.
    dt_s : sample period.
    C : (N, NC, 6) nominal load components (:mod:`sim.diagnosis.components`).
    weights : (NC,) nominal weights: ``pred = C . weights``.
    pred : (N, 6) nominal loads; ``implied`` (N, 6) the loads the data imply.
    dpred_domega : (N, 6) -d(pred)/dt due to the rotor inputs alone (latency/lag regressor).
    dpred_dwind : (N, 6, 3) derivative of pred w.r.t. the wind in W.
    battery_V, battery_A : recorded terminal voltage (V) and battery current (A), if any;
    battery_V_ref : the model's nominal (no-load) battery voltage, V.
    R_WB : (N, 3, 3) recorded attitude (body -> world), if the caller provides it.
    v_AB_B : (N, 3) air velocity relative to the body in B (m/s), if provided.
    """

    t_s: NDArray[np.float64]
    dt_s: float
    mass_kg: float
    J_B: NDArray[np.float64]
    w_B: NDArray[np.float64]
    dw_B: NDArray[np.float64]
    C: NDArray[np.float64]
    weights: NDArray[np.float64]
    pred: NDArray[np.float64]
    implied: NDArray[np.float64]
    rotor_rate_term: NDArray[np.float64]
    dpred_dwind: NDArray[np.float64]
    alpha_dot: NDArray[np.float64]
    battery_V: NDArray[np.float64] | None
    battery_A: NDArray[np.float64] | None
    battery_V_ref: float | None
    rotor_source: str
    has_wing: bool
    has_hforce: bool
    force_source: str
    envelope: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    R_WB: NDArray[np.float64] | None = None
    v_AB_B: NDArray[np.float64] | None = None

    @property
    def n(self) -> int:
        return int(self.t_s.shape[0])

    def comp(self, c: int) -> NDArray[np.float64]:
        return self.C[:, c, :]
