"""Campaign statistics: quantiles, Clopper-Pearson intervals and paired comparisons.

Monte Carlo conventions of the field notes: >= 100 seeds, the same seeds for every
compared configuration, mean / median / 95th percentile of RMS and max error, and the
failure rate with its exact (Clopper-Pearson) 95 % interval: for k failures in n runs
``[B(0.025; k, n - k + 1), B(0.975; k + 1, n - k)]`` with B the beta quantile (0 failures
in n bound the rate near 3.7 / n).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

METRICS = ("rms_position_error_m", "max_position_error_m", "max_tilt_deg", "energy_Wh")


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact binomial interval of a rate with ``k`` events in ``n`` trials."""
    if n <= 0:
        return (0.0, 1.0)
    from scipy import stats  # here, not at import: ~0.5 s the workers' forkserver skips

    a = 1.0 - confidence
    lo = 0.0 if k == 0 else float(stats.beta.ppf(a / 2.0, k, n - k + 1))
    hi = 1.0 if k == n else float(stats.beta.ppf(1.0 - a / 2.0, k + 1, n - k))
    return (lo, hi)


def _finite(rows: list[dict[str, Any]], key: str) -> np.ndarray:
    v = np.array([r[key] if r.get(key) is not None else np.nan for r in rows], dtype=float)
    return v[np.isfinite(v)]


def aggregate(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Aggregate of one variant's rows (keys with units)."""
    n = len(rows)
    k = sum(1 for r in rows if r["crashed"])
    out: dict[str, Any] = {
        "runs": n,
        "crashes": k,
        "crash_rate": k / n if n else math.nan,
        "crash_rate_ci95": list(clopper_pearson(k, n)),
        # verdicts against the wind envelope (sim.envelope.verdict); rows stored before
        # verdicts existed count in neither
        "crashes_inside_envelope": sum(
            1 for r in rows if r["crashed"] and r.get("envelope_verdict") == "inside_envelope"
        ),
        "crashes_outside_envelope": sum(
            1 for r in rows if r["crashed"] and r.get("envelope_verdict") == "outside_envelope"
        ),
        # not crashed but still in the air at the end of a mission that ends landed (a
        # landing that waited out the gusts too long); rows stored before the key existed
        # count as landed
        "runs_ended_in_air": sum(
            1 for r in rows if not r["crashed"] and r.get("ended_on_ground") is False
        ),
    }
    clear = _finite([r for r in rows if r.get("min_clearance_m") is not None], "min_clearance_m")
    if clear.size:  # turbine inspections: the worst clearance of any run, and how many broke it
        out["min_clearance_m_min"] = float(clear.min())
        out["min_clearance_m_median"] = float(np.median(clear))
        out["clearance_violations"] = sum(1 for r in rows if r.get("clearance_violation"))
    for m in METRICS:
        v = _finite(rows, m)
        out[f"{m}_mean"] = float(v.mean()) if v.size else math.nan
        out[f"{m}_median"] = float(np.median(v)) if v.size else math.nan
        out[f"{m}_p95"] = float(np.percentile(v, 95)) if v.size else math.nan
        out[f"{m}_max"] = float(v.max()) if v.size else math.nan
    out["vehicle_seconds"] = float(sum(r.get("flight_time_s") or 0.0 for r in rows))
    return out


CRASH_VERDICT_KEYS = (
    "seed",
    "crash_reason",
    "envelope_verdict",
    "envelope_exceeded_at_s",
    "envelope_exceeded_by",
    "envelope_first_exceeded_at_s",
    "saturated_limit",
    "saturated_fraction",
    "peak_wind_mps",
    "peak_wind_t_s",
    "peak_gust_mps",
    "peak_gust_t_s",
    "crash_t_s",
    "crash_phase",
)
"""Keys of a crashed row shown run by run in the summary and the report."""


def crash_verdicts(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One entry per crashed row: why it crashed (verdict, limit, air), see
    :data:`CRASH_VERDICT_KEYS`."""
    return [{k: r.get(k) for k in CRASH_VERDICT_KEYS} for r in rows if r["crashed"]]


def paired(rows_a: list[dict[str, Any]], rows_b: list[dict[str, Any]]) -> dict[str, Any]:
    """Compare variant B with A on the seeds both flew: RMS-error differences (B - A),
    Wilcoxon signed-rank p-value, and crash discordance (McNemar counts)."""
    a = {r["seed"]: r for r in rows_a}
    b = {r["seed"]: r for r in rows_b}
    seeds = sorted(set(a) & set(b))
    d = np.array(
        [
            (b[s]["rms_position_error_m"] or math.nan) - (a[s]["rms_position_error_m"] or math.nan)
            for s in seeds
        ]
    )
    d = d[np.isfinite(d)]
    p = math.nan
    if d.size >= 5 and np.any(d != 0):
        from scipy import stats

        p = float(stats.wilcoxon(d).pvalue)
    return {
        "paired_seeds": len(seeds),
        "rms_diff_m_mean": float(d.mean()) if d.size else math.nan,
        "rms_diff_m_median": float(np.median(d)) if d.size else math.nan,
        "fraction_b_worse": float(np.mean(d > 0)) if d.size else math.nan,
        "wilcoxon_p": p,
        "crash_only_a": sum(1 for s in seeds if a[s]["crashed"] and not b[s]["crashed"]),
        "crash_only_b": sum(1 for s in seeds if b[s]["crashed"] and not a[s]["crashed"]),
    }
