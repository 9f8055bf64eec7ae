"""Summary of the estimator in a flight: estimation error and NEES consistency."""

from __future__ import annotations

from typing import Any

import numpy as np

NAV_DOF = 9  # position, velocity, attitude error states in the NEES


def nees_bounds(dof: int = NAV_DOF, level: float = 0.95) -> tuple[float, float]:
    """Two-sided chi-square bounds of a single NEES sample."""
    from scipy.stats import chi2  # imported here: scipy.stats costs ~0.5 s to import, and
    # every campaign worker imports this module but only flights with an EKF need it

    a = 0.5 * (1.0 - level)
    return float(chi2.ppf(a, dof)), float(chi2.ppf(1.0 - a, dof))


def estimation_metrics(c: dict[str, np.ndarray]) -> dict[str, Any]:
    """``rms_estimation_error_m`` (truth vs EKF position), ``nees_in_bounds_fraction``
    (fraction of samples with the 9-state NEES inside its 95 % two-sided chi-square bounds)
    and ``nees_mean``; empty when the flight ran on the true state."""
    if "est_p_W_m_x" not in c:
        return {}
    p = np.stack([c[f"p_W_m_{a}"] for a in "xyz"], 1)
    pe = np.stack([c[f"est_p_W_m_{a}"] for a in "xyz"], 1)
    err = np.linalg.norm(p - pe, axis=1)
    nees = c["nees_nav"]
    ok = np.isfinite(nees)
    lo, hi = nees_bounds()
    inside = (nees[ok] > lo) & (nees[ok] < hi)
    return {
        "rms_estimation_error_m": float(np.sqrt(np.mean(err**2))),
        "max_estimation_error_m": float(err.max()),
        "nees_in_bounds_fraction": float(np.mean(inside)) if ok.any() else float("nan"),
        "nees_mean": float(np.mean(nees[ok])) if ok.any() else float("nan"),
        "nees_dof": NAV_DOF,
    }
