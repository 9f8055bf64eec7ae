"""Explain: sparse forward selection of catalogue effects, validated on held-out time blocks,
with separability checks, fitted parameters and block-bootstrap 95 % intervals.

Data: residual and regressors are low-passed with the same linear filter (quadratic
Savitzky-Golay, ``FIT_WINDOW_S`` = 0.25 s; filtering both sides keeps ``r = Phi theta``) and
divided by each axis's noise floor, stacked over the six axes.

- **Held-out blocks.** The used samples are cut into contiguous chunks of ``CHUNK_S`` = 2 s
  (longer than any correlation of the noise), grouped into ``K_FOLDS`` = 5 contiguous folds.
  A candidate set is scored by the sum over folds of the squared error of each fold
  predicted from a fit on the other folds. Per-chunk normal equations make every fit a
  small solve.
- **Selection.** Greedy forward: the candidate with the lowest held-out score joins if it
  removes at least ``MIN_GAIN`` = 5 % of the remaining held-out sum of squares and
  makes at most two of the 5 folds worse (a short flight may have one fold holding most
  of the manoeuvre that shows the effect); at most ``MAX_EFFECTS`` = 4. Nothing is
  selected unless some axis residual is significant (``locate``).
- **Plausibility and size.** A candidate whose fitted magnitude is physically implausible
  (``Effect.bound``, e.g. a coefficient off by more than 50 %) or whose contribution is
  below ``Z_EFFECT`` times the low-passed noise level on every axis is skipped: it would be
  fitting something else.
- **Separability.** The selected contribution is regressed on every other candidate
  (jointly with the rest of the selected set); R^2 > 0.9 means this flight cannot tell
  them apart: the report says which manoeuvre would.
- **Intervals.** Moving-block bootstrap over the 2 s chunks (400 resamples, fixed seed),
  percentile 95 % intervals: chunks carry the time correlation that plain standard errors
  ignore.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.signal import savgol_filter

from sim.diagnosis.catalogue import BY_ID, CATALOGUE
from sim.diagnosis.context import Context
from sim.diagnosis.signals import sg_window
from sim.grid import bin_index

FIT_WINDOW_S = 0.25
CHUNK_S = 2.0
K_FOLDS = 5
MIN_GAIN = 0.05
MAX_EFFECTS = 4
R2_INSEPARABLE = 0.9
N_BOOT = 400
Z_EFFECT = 3.0  # an effect must carry a residual this many times the low-pass noise level


@dataclass
class Design:
    y: NDArray[np.float64]  # (N, 6) filtered, scaled residual
    X: dict[str, NDArray[np.float64]]  # id -> (N, 6, p) filtered, scaled regressors
    chunk: NDArray[np.int64]  # (N,) chunk index
    fold_of_chunk: NDArray[np.int64]
    aliases: dict[str, str] = field(default_factory=dict)
    bounds: dict[str, float] = field(default_factory=dict)  # per-recording bound overrides


def _filter(x: NDArray[np.float64], dt_s: float) -> NDArray[np.float64]:
    n = sg_window(dt_s, FIT_WINDOW_S, 2)
    if x.shape[0] <= n:
        return x
    return savgol_filter(x, n, 2, axis=0, mode="interp")


def build_design(ctx: Context, residual: NDArray[np.float64], scale: NDArray[np.float64]) -> Design:
    """Filtered, scaled residual and candidate regressors (applicable effects only)."""
    dt = ctx.dt_s
    y = _filter(residual, dt) / scale
    X: dict[str, NDArray[np.float64]] = {}
    for e in CATALOGUE:
        phi = e.regressor(ctx)
        if phi is None or not np.all(np.isfinite(phi)):
            continue
        xs = _filter(phi.reshape(phi.shape[0], -1), dt).reshape(phi.shape) / scale[None, :, None]
        if np.sqrt(np.mean(xs**2)) < 1e-9:
            continue
        X[e.id] = xs
    # gaps in time (ground segments) start new chunks
    t = ctx.t_s
    brk = np.concatenate([[0], np.cumsum(np.diff(t) > 3 * dt)])
    rel = np.zeros_like(t)
    for b in np.unique(brk):
        m = brk == b
        rel[m] = t[m] - t[m][0]
    chunk_raw = brk * 100000 + bin_index(rel, CHUNK_S)  # a sample on a chunk edge opens it
    _, chunk = np.unique(chunk_raw, return_inverse=True)
    nch = int(chunk.max()) + 1
    fold_of_chunk = np.minimum((np.arange(nch) * K_FOLDS) // max(nch, 1), K_FOLDS - 1)
    # rotor drag per unit of a normalised command (0..1) is ~600x larger than per rad/s
    bounds = {"rotor_drag": 10.0} if ctx.rotor_source == "rotor_cmd" else {}
    return Design(y, X, chunk.astype(np.int64), fold_of_chunk.astype(np.int64), bounds=bounds)


class Grams:
    """Per-chunk normal equations of every candidate column, computed once.

    Samples are time-ordered and chunks contiguous, so each chunk is a slice."""

    def __init__(self, d: Design):
        self.ids = list(d.X)
        self.cols: dict[str, NDArray[np.int64]] = {}
        i = 0
        for e in self.ids:
            p = d.X[e].shape[2]
            self.cols[e] = np.arange(i, i + p)
            i += p
        P = i
        N = d.y.shape[0]
        A = np.concatenate([d.X[e] for e in self.ids], axis=2) if self.ids else np.zeros((N, 6, 0))
        starts = np.flatnonzero(np.concatenate([[True], np.diff(d.chunk) != 0]))
        ends = np.concatenate([starts[1:], [N]])
        nch = len(starts)
        self.XtX = np.zeros((nch, P, P))
        self.Xty = np.zeros((nch, P))
        self.yty = np.zeros(nch)
        for c, (s0, s1) in enumerate(zip(starts, ends, strict=True)):
            Ac = A[s0:s1].reshape((s1 - s0) * 6, P)
            yc = d.y[s0:s1].reshape(-1)
            self.XtX[c] = Ac.T @ Ac
            self.Xty[c] = Ac.T @ yc
            self.yty[c] = yc @ yc


class Normal:
    """Normal equations of a subset of effects (fast refits from :class:`Grams`)."""

    def __init__(self, d: Design, ids: list[str], grams: Grams | None = None):
        g = grams or Grams(d)
        self.ids = ids
        self.sizes = [d.X[i].shape[2] for i in ids]
        idx = np.concatenate([g.cols[i] for i in ids]) if ids else np.zeros(0, dtype=np.int64)
        self.XtX = g.XtX[:, idx][:, :, idx]
        self.Xty = g.Xty[:, idx]
        self.yty = g.yty
        self.p = len(idx)

    def solve(self, w: NDArray[np.float64]) -> NDArray[np.float64]:
        """theta from the chunks weighted by ``w`` (counts)."""
        if self.p == 0:
            return np.zeros(0)
        G = np.tensordot(w, self.XtX, 1)
        b = np.tensordot(w, self.Xty, 1)
        lam = 1e-9 * np.trace(G) / max(self.p, 1) + 1e-300
        return np.linalg.solve(G + lam * np.eye(self.p), b)

    def sse(self, theta: NDArray[np.float64], w: NDArray[np.float64]) -> float:
        if self.p == 0:
            return float(w @ self.yty)
        G = np.tensordot(w, self.XtX, 1)
        b = np.tensordot(w, self.Xty, 1)
        return float(w @ self.yty - 2 * theta @ b + theta @ G @ theta)


def cv_scores(d: Design, ids: list[str], grams: Grams | None = None) -> NDArray[np.float64]:
    """Held-out SSE per fold."""
    ne = Normal(d, ids, grams)
    out = np.zeros(K_FOLDS)
    for k in range(K_FOLDS):
        test = (d.fold_of_chunk == k).astype(float)
        theta = ne.solve(1.0 - test)
        out[k] = ne.sse(theta, test)
    return out


def _flat(d: Design, ids: list[str]) -> NDArray[np.float64]:
    return np.concatenate([d.X[i] for i in ids], axis=2).reshape(
        -1, sum(d.X[i].shape[2] for i in ids)
    )


def r2_of(target: NDArray[np.float64], A: NDArray[np.float64]) -> float:
    if A.shape[1] == 0:
        return 0.0
    beta, *_ = np.linalg.lstsq(A, target, rcond=None)
    res = target - A @ beta
    return float(1.0 - float(res @ res) / max(float(target @ target), 1e-30))


def find_aliases(d: Design) -> None:
    """Drop candidates whose regressors are (almost) exactly those of an earlier one
    (R^2 > 0.9999 of the later one's summed columns on the earlier one's, via the Gram)."""
    g = Grams(d)
    G = g.XtX.sum(axis=0)
    ids = list(d.X)
    dropped: set[str] = set()
    for i, a in enumerate(ids):
        if a in dropped:
            continue
        ia = g.cols[a]
        Gaa = G[np.ix_(ia, ia)]
        for b in ids[i + 1 :]:
            if b in dropped or len(g.cols[b]) != len(ia):
                continue
            ib = g.cols[b]
            u = np.ones(len(ib))
            gab = G[np.ix_(ia, ib)] @ u
            den = u @ G[np.ix_(ib, ib)] @ u
            if den <= 0:
                continue
            r2 = float(gab @ np.linalg.lstsq(Gaa, gab, rcond=None)[0] / den)
            if r2 > 0.9999:
                d.aliases[b] = a
                dropped.add(b)
    for b in dropped:
        del d.X[b]


@dataclass
class Selection:
    ids: list[str]
    steps: list[dict]
    score0: float
    score_final: float
    cv_theta_pred: NDArray[np.float64]  # (N, 6) held-out prediction of the filtered residual


def _acceptable(d: Design, grams: Grams, ids: list[str], lp_scaled: NDArray[np.float64]):
    """(plausible, significant, theta) of the newest effect in ``ids`` fitted on all data."""
    ne = Normal(d, ids, grams)
    th = ne.solve(np.ones(ne.XtX.shape[0]))
    e = ids[-1]
    th_e = th[-d.X[e].shape[2] :]
    canon = BY_ID[e].to_canonical(th_e)
    plausible = bool(np.all(np.abs(canon) <= d.bounds.get(e, BY_ID[e].bound)))
    contrib = d.X[e] @ th_e
    z = np.sqrt(np.mean(contrib**2, axis=0)) / lp_scaled
    return plausible, bool(np.max(z) > Z_EFFECT), th_e


def _swap_pass(d, grams, chosen, cur, steps, lp_scaled):
    """Replace a chosen effect by an unchosen one while that lowers the held-out score
    (greedy forward selection can lock in a first pick that a pair explains better)."""
    improved = True
    while improved and len(chosen) > 1:
        improved = False
        for i in range(len(chosen)):
            for c in d.X:
                if c in chosen:
                    continue
                trial_ids = [*chosen[:i], *chosen[i + 1 :], c]
                sc = cv_scores(d, trial_ids, grams)
                if sc.sum() < cur.sum() * (1.0 - 1e-3):
                    ok, sig, _ = _acceptable(d, grams, trial_ids, lp_scaled)
                    if ok and sig:
                        steps.append({"swap_out": chosen[i], "swap_in": c,
                                      "heldout_score_ratio": float(sc.sum() / cur.sum())})  # fmt: skip  # noqa: E501
                        chosen[:] = trial_ids
                        cur = sc
                        improved = True
                        break
            if improved:
                break
    return cur


def select(
    d: Design, any_significant: bool, lp_scaled: NDArray[np.float64] | None = None
) -> Selection:
    """Greedy forward selection on held-out folds (module docstring). ``lp_scaled``: noise
    level of the low-passed residual per axis in the scaled units of ``d``."""
    lp_scaled = np.ones(6) if lp_scaled is None else lp_scaled
    grams = Grams(d)
    base = cv_scores(d, [], grams)
    score0 = float(base.sum())
    chosen: list[str] = []
    steps: list[dict] = []
    cur = base
    if any_significant:
        for _ in range(MAX_EFFECTS):
            trials = {}
            for e in d.X:
                if e in chosen:
                    continue
                trials[e] = cv_scores(d, [*chosen, e], grams)
            if not trials:
                break
            ranked = sorted(trials, key=lambda e: trials[e].sum())
            rejected = []
            while ranked:
                plausible, significant, th_e = _acceptable(
                    d, grams, [*chosen, ranked[0]], lp_scaled
                )
                if plausible and significant:
                    break
                rejected.append({"effect": ranked[0], "plausible": plausible,
                                 "significant": significant, "theta": th_e.tolist()})  # fmt: skip
                ranked.pop(0)
            if not ranked:
                steps.append({"effect": None, "accepted": False, "rejected": rejected})
                break
            best = ranked[0]
            gain = (cur.sum() - trials[best].sum()) / cur.sum()
            folds_better = int(np.sum(trials[best] <= cur * (1.0 + 1e-3)))  # not worse
            step = {
                "effect": best,
                "heldout_gain": float(gain),
                "folds_improved": folds_better,
                "rejected_before": rejected,
                "runner_up": ranked[1] if len(ranked) > 1 else None,
                "runner_up_gain": float((cur.sum() - trials[ranked[1]].sum()) / cur.sum())
                if len(ranked) > 1 else None,
            }  # fmt: skip
            if gain < MIN_GAIN or folds_better < K_FOLDS - 2:
                step["accepted"] = False
                steps.append(step)
                break
            step["accepted"] = True
            steps.append(step)
            chosen.append(best)
            cur = trials[best]
            cur = _swap_pass(d, grams, chosen, cur, steps, lp_scaled)
    # backward pass: drop effects the final set no longer needs
    dropping = True
    while dropping and len(chosen) > 1:
        dropping = False
        without = {e: cv_scores(d, [x for x in chosen if x != e], grams) for e in chosen}
        e_min = min(without, key=lambda e: without[e].sum())
        if without[e_min].sum() <= cur.sum() * (1.0 + MIN_GAIN):
            steps.append({"dropped": e_min,
                          "heldout_score_ratio": float(without[e_min].sum() / cur.sum())})  # fmt: skip  # noqa: E501
            chosen.remove(e_min)
            cur = without[e_min]
            dropping = True
    # order by how much each effect is needed (held-out score without it)
    if len(chosen) > 1:
        need = {e: cv_scores(d, [x for x in chosen if x != e], grams).sum() for e in chosen}
        chosen.sort(key=lambda e: -need[e])
    # held-out prediction with the chosen set
    pred = np.zeros_like(d.y)
    if chosen:
        ne = Normal(d, chosen, grams)
        A = np.concatenate([d.X[i] for i in chosen], axis=2)
        for k in range(K_FOLDS):
            test_chunks = d.fold_of_chunk == k
            theta = ne.solve((~test_chunks).astype(float))
            m = test_chunks[d.chunk]
            pred[m] = A[m] @ theta
    return Selection(chosen, steps, score0, float(cur.sum()), pred)


def fit_with_ci(d: Design, ids: list[str], seed: int = 0):
    """theta (full data) and block-bootstrap 95 % intervals, per effect id."""
    ne = Normal(d, ids)
    nch = ne.XtX.shape[0]
    theta = ne.solve(np.ones(nch))
    rng = np.random.default_rng(seed)
    boots = np.empty((N_BOOT, ne.p))
    for b in range(N_BOOT):
        w = np.bincount(rng.integers(0, nch, nch), minlength=nch).astype(float)
        boots[b] = ne.solve(w)
    lo = np.percentile(boots, 2.5, axis=0)
    hi = np.percentile(boots, 97.5, axis=0)
    out = {}
    i = 0
    for e, sz in zip(ids, ne.sizes, strict=True):
        out[e] = (theta[i : i + sz], lo[i : i + sz], hi[i : i + sz], boots[:, i : i + sz])
        i += sz
    return out


def separability(d: Design, ids: list[str], theta: dict[str, NDArray[np.float64]]) -> list[dict]:
    """For each selected effect, the candidates this flight cannot tell it apart from:
    R^2 of its fitted contribution regressed on (the other selected effects + candidate)."""
    g = Grams(d)
    G = g.XtX.sum(axis=0)
    warnings = []
    for e in ids:
        ie = g.cols[e]
        th = theta[e]
        cc = float(th @ G[np.ix_(ie, ie)] @ th)
        if cc <= 0:
            continue
        others = [g.cols[o] for o in ids if o != e]
        for c in d.X:
            if c in ids:
                continue
            ia = np.concatenate([*others, g.cols[c]])
            Ac = G[np.ix_(ia, ie)] @ th
            r2 = float(Ac @ np.linalg.lstsq(G[np.ix_(ia, ia)], Ac, rcond=None)[0] / cc)
            if r2 > R2_INSEPARABLE:
                warnings.append({
                    "effect": e, "confused_with": c, "r2": round(r2, 4),
                    "manoeuvre": f"{BY_ID[e].separate_by}; for {c}: {BY_ID[c].separate_by}",
                })  # fmt: skip
    return warnings
