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
Z_ACTS = 2.0  # an effect acts on the axes where its contribution exceeds this x the noise
NRMSE_WORSE = 1.02  # no finding may raise any axis's held-out NRMSE by more than 2 %
REF_FRACTION = 0.2  # "too small to see": an effect at this share of its plausibility bound
MAX_TRIES = 4  # plausible, significant candidates tried per step before it stops
OFFSET_FORCE = "offset_force"
OFFSET_MOMENT = "offset_moment"
Z_SIGNIFICANT = 3.0  # as sim.diagnosis.locate
AXES_SHORT = ("force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z")


@dataclass
class Design:
    y: NDArray[np.float64]  # (N, 6) filtered, scaled residual
    X: dict[str, NDArray[np.float64]]  # id -> (N, 6, p) filtered, scaled regressors
    chunk: NDArray[np.int64]  # (N,) chunk index
    fold_of_chunk: NDArray[np.int64]
    aliases: dict[str, str] = field(default_factory=dict)
    bounds: dict[str, float] = field(default_factory=dict)  # per-recording bound overrides
    nuisance: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    """Unnamed body-fixed offsets (:func:`add_offsets`): candidates that are never findings."""

    def cols(self, e: str) -> NDArray[np.float64]:
        """Regressor of a catalogue candidate or a nuisance offset."""
        return self.X[e] if e in self.X else self.nuisance[e]


def savgol_smooth(x: NDArray[np.float64], dt_s: float) -> NDArray[np.float64]:
    """``x`` (rows sampled every ``dt_s`` s) smoothed by the fit's Savitzky-Golay window."""
    n = sg_window(dt_s, FIT_WINDOW_S, 2)
    if x.shape[0] <= n:
        return x
    return savgol_filter(x, n, 2, axis=0, mode="interp")


def add_offsets(d: Design) -> None:
    """The constant body-fixed offsets (force x, y, z and moment x, y, z, in the scaled units
    of ``d``), candidates the selection fits like any effect but never names (module
    docstring): a constant on one axis is what many causes look like."""
    N = d.y.shape[0]
    for name, axes in ((OFFSET_FORCE, range(3)), (OFFSET_MOMENT, range(3, 6))):
        X = np.zeros((N, 6, 3))
        for j, a in enumerate(axes):
            X[:, a, j] = 1.0
        d.nuisance[name] = X


def build_design(ctx: Context, residual: NDArray[np.float64], scale: NDArray[np.float64]) -> Design:
    """Filtered, scaled residual and candidate regressors (applicable effects only)."""
    dt = ctx.dt_s
    y = savgol_smooth(residual, dt) / scale
    X: dict[str, NDArray[np.float64]] = {}
    for e in CATALOGUE:
        phi = e.regressor(ctx)
        if phi is None or not np.all(np.isfinite(phi)):
            continue
        xs = (
            savgol_smooth(phi.reshape(phi.shape[0], -1), dt).reshape(phi.shape)
            / scale[None, :, None]
        )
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
    d = Design(y, X, chunk.astype(np.int64), fold_of_chunk.astype(np.int64), bounds=bounds)
    add_offsets(d)
    return d


class Grams:
    """Per-chunk, per-axis normal equations of every candidate column, computed once, and
    their sums per fold.

    Samples are time-ordered and chunks contiguous, so each chunk is a slice."""

    def __init__(self, d: Design):
        self.ids = [*d.X, *d.nuisance]
        self.cols: dict[str, NDArray[np.int64]] = {}
        i = 0
        for e in self.ids:
            p = d.cols(e).shape[2]
            self.cols[e] = np.arange(i, i + p)
            i += p
        P = i
        N = d.y.shape[0]
        A = (
            np.concatenate([d.cols(e) for e in self.ids], axis=2)
            if self.ids
            else np.zeros((N, 6, 0))
        )
        starts = np.flatnonzero(np.concatenate([[True], np.diff(d.chunk) != 0]))
        ends = np.concatenate([starts[1:], [N]])
        nch = len(starts)
        self.XtX = np.zeros((nch, 6, P, P))  # per chunk and axis
        self.Xty = np.zeros((nch, 6, P))
        self.yty = np.zeros((nch, 6))
        for c, (s0, s1) in enumerate(zip(starts, ends, strict=True)):
            Ac = A[s0:s1]
            yc = d.y[s0:s1]
            self.XtX[c] = np.einsum("nap,naq->apq", Ac, Ac)
            self.Xty[c] = np.einsum("nap,na->ap", Ac, yc)
            self.yty[c] = np.sum(yc**2, axis=0)
        fold = d.fold_of_chunk[:nch]
        self.fXtX = np.stack([self.XtX[fold == k].sum(axis=0) for k in range(K_FOLDS)])
        self.fXty = np.stack([self.Xty[fold == k].sum(axis=0) for k in range(K_FOLDS)])
        self.fyty = np.stack([self.yty[fold == k].sum(axis=0) for k in range(K_FOLDS)])

    def index(self, ids: list[str]) -> NDArray[np.int64]:
        return np.concatenate([self.cols[i] for i in ids]) if ids else np.zeros(0, np.int64)


class Normal:
    """Normal equations of a subset of effects (fast refits from :class:`Grams`)."""

    def __init__(self, d: Design, ids: list[str], grams: Grams | None = None):
        g = grams or Grams(d)
        self.ids = ids
        self.sizes = [d.cols(i).shape[2] for i in ids]
        idx = g.index(ids)
        self.XtX = g.XtX[:, :, idx][:, :, :, idx].sum(axis=1)
        self.Xty = g.Xty[:, :, idx].sum(axis=1)
        self.yty = g.yty.sum(axis=1)
        self.p = len(idx)

    def solve(self, w: NDArray[np.float64]) -> NDArray[np.float64]:
        """theta from the chunks weighted by ``w`` (counts)."""
        if self.p == 0:
            return np.zeros(0)
        G = np.tensordot(w, self.XtX, 1)
        b = np.tensordot(w, self.Xty, 1)
        return _solve(G, b)

    def sse(self, theta: NDArray[np.float64], w: NDArray[np.float64]) -> float:
        if self.p == 0:
            return float(w @ self.yty)
        G = np.tensordot(w, self.XtX, 1)
        b = np.tensordot(w, self.Xty, 1)
        return float(w @ self.yty - 2 * theta @ b + theta @ G @ theta)


def _solve(G: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    p = G.shape[0]
    lam = 1e-9 * np.trace(G) / max(p, 1) + 1e-300
    return np.linalg.solve(G + lam * np.eye(p), b)


def cv_axes(
    d: Design, ids: list[str], grams: Grams | None = None, predict: list[str] | None = None
) -> NDArray[np.float64]:
    """Held-out SSE per fold and axis, (K_FOLDS, 6): each fold predicted from a fit of
    ``ids`` on the other folds. ``predict``: the subset of ``ids`` whose contribution is
    subtracted (default all; e.g. the findings without the offsets fitted beside them)."""
    g = grams or Grams(d)
    idx = g.index(ids)
    out = np.array(g.fyty, copy=True)
    if len(idx) == 0:
        return out
    keep = (
        np.ones(len(idx))
        if predict is None
        else np.concatenate([np.full(len(g.cols[i]), float(i in predict)) for i in ids])
    )
    fG = g.fXtX[:, :, idx][:, :, :, idx]  # (K, 6, p, p)
    fb = g.fXty[:, :, idx]  # (K, 6, p)
    G_all = fG.sum(axis=(0, 1))
    b_all = fb.sum(axis=(0, 1))
    for k in range(K_FOLDS):
        th = _solve(G_all - fG[k].sum(axis=0), b_all - fb[k].sum(axis=0)) * keep
        out[k] = g.fyty[k] - 2.0 * fb[k] @ th + np.einsum("p,apq,q->a", th, fG[k], th)
    return out


def cv_scores(d: Design, ids: list[str], grams: Grams | None = None) -> NDArray[np.float64]:
    """Held-out SSE per fold (all axes)."""
    return cv_axes(d, ids, grams).sum(axis=1)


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
    G = g.XtX.sum(axis=(0, 1))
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
    ids: list[str]  # the findings, most needed first
    steps: list[dict]
    score0: float
    score_final: float
    cv_theta_pred: NDArray[np.float64]  # (N, 6) held-out prediction of the findings
    offsets: list[str] = field(default_factory=list)  # nuisance offsets fitted beside them
    refused: list[dict] = field(default_factory=list)  # findings a held-out axis refused
    acting: dict[str, list[int]] = field(default_factory=dict)  # axes each finding acts on

    @property
    def fitted(self) -> list[str]:
        """Everything in the fit: the offsets first, then the findings."""
        return [*self.offsets, *self.ids]


def _fit_all(d: Design, grams: Grams, ids: list[str]) -> NDArray[np.float64]:
    ne = Normal(d, ids, grams)
    return ne.solve(np.ones(ne.XtX.shape[0]))


def _theta_of(d: Design, ids: list[str], th: NDArray[np.float64], e: str) -> NDArray[np.float64]:
    i = 0
    for x in ids:
        p = d.cols(x).shape[2]
        if x == e:
            return th[i : i + p]
        i += p
    raise KeyError(e)


def acting_axes(
    d: Design, e: str, th_e: NDArray[np.float64], lp_scaled: NDArray[np.float64]
) -> list[int]:
    """Axes on which ``e``'s fitted contribution exceeds ``Z_ACTS`` x the low-pass noise
    level (at least its largest axis)."""
    z = np.sqrt(np.mean((d.cols(e) @ th_e) ** 2, axis=0)) / lp_scaled
    act = [a for a in range(6) if z[a] > Z_ACTS]
    return act or [int(np.argmax(z))]


def _acceptable(d: Design, grams: Grams, ids: list[str], lp_scaled: NDArray[np.float64]):
    """(plausible, significant, theta, acting axes) of the newest effect in ``ids`` fitted on
    all data. Offsets are always plausible (they are never named)."""
    th = _fit_all(d, grams, ids)
    e = ids[-1]
    th_e = _theta_of(d, ids, th, e)
    if e in d.nuisance:
        plausible = True
    else:
        canon = BY_ID[e].to_canonical(th_e)
        plausible = bool(np.all(np.abs(canon) <= d.bounds.get(e, BY_ID[e].bound)))
    contrib = d.cols(e) @ th_e
    z = np.sqrt(np.mean(contrib**2, axis=0)) / lp_scaled
    return plausible, bool(np.max(z) > Z_EFFECT), th_e, acting_axes(d, e, th_e, lp_scaled)


def worst_axis(
    trial: NDArray[np.float64], ref: NDArray[np.float64], hidden: NDArray[np.float64] | None = None
) -> tuple[int, float]:
    """(axis, ratio) of the largest held-out NRMSE ratio trial / ref over the six axes
    (NRMSE ~ sqrt(held-out SSE)). ``hidden`` (6,): the SSE increase per axis the noise can
    hide (:func:`noise_sse`); an axis whose increase stays under it counts as not worse
    (ratio capped at 1): a change at the noise floor is not a worse fit."""
    t, r0 = trial.sum(axis=0), ref.sum(axis=0)
    r = np.sqrt(t / np.maximum(r0, 1e-300))
    if hidden is not None:
        r = np.where(t - r0 > hidden, r, np.minimum(r, 1.0))
    a = int(np.argmax(r))
    return a, float(r[a])


def noise_sse(d: Design, lp_scaled: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per axis, the held-out SSE increase of an added error of RMS ``Z_SIGNIFICANT`` x the
    low-pass noise level over all samples: below it the added error is not significant."""
    return d.y.shape[0] * (Z_SIGNIFICANT * lp_scaled) ** 2


def _gain_on(trial, cur, act) -> tuple[float, int]:
    """Held-out gain on the axes ``act`` and the number of folds not worse there."""
    c = cur[:, act].sum()
    gain = float((c - trial[:, act].sum()) / max(c, 1e-300))
    folds = int(np.sum(trial[:, act].sum(axis=1) <= cur[:, act].sum(axis=1) * (1.0 + 1e-3)))
    return gain, folds


def _swap_pass(d, grams, chosen, cur, steps, lp_scaled, candidates):
    """Replace a chosen effect by an unchosen one while that lowers the held-out score
    without raising any axis's held-out NRMSE by more than ``NRMSE_WORSE`` (greedy forward
    selection can lock in a first pick that a pair explains better)."""
    hid = noise_sse(d, lp_scaled)
    improved = True
    while improved and len(chosen) > 1:
        improved = False
        for i in range(len(chosen)):
            for c in candidates:
                if c in chosen:
                    continue
                trial_ids = [*chosen[:i], *chosen[i + 1 :], c]
                sc = cv_axes(d, trial_ids, grams)
                if (
                    sc.sum() < cur.sum() * (1.0 - 1e-3)
                    and worst_axis(sc, cur, hid)[1] <= NRMSE_WORSE
                ):
                    ok, sig, _, _ = _acceptable(d, grams, trial_ids, lp_scaled)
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


def _candidates(d: Design) -> list[str]:
    """Catalogue candidates, then the offsets; the force offset only where ``imu_bias`` (the
    same regressor, named) is not a candidate or has been found implausible."""
    return [*d.X, *d.nuisance]


def select(
    d: Design, any_significant: bool, lp_scaled: NDArray[np.float64] | None = None
) -> Selection:
    """Forward selection judged per axis on held-out folds (module docstring). ``lp_scaled``:
    noise level of the low-passed residual per axis in the scaled units of ``d``."""
    lp_scaled = np.ones(6) if lp_scaled is None else lp_scaled
    hid = noise_sse(d, lp_scaled)
    grams = Grams(d)
    base = cv_axes(d, [], grams)
    score0 = float(base.sum())
    chosen: list[str] = []
    steps: list[dict] = []
    cur = base
    cands = _candidates(d)
    imu_implausible = False
    if any_significant:
        for _ in range(MAX_EFFECTS + len(d.nuisance)):
            trials = {e: cv_axes(d, [*chosen, e], grams) for e in cands if e not in chosen}
            if not trials:
                break
            ranked = sorted(trials, key=lambda e: trials[e].sum())
            rejected = []
            best = None
            step: dict = {}
            tries = 0
            for e in ranked:
                if e == OFFSET_FORCE and "imu_bias" in d.X and not imu_implausible:
                    continue  # the same regressor as imu_bias, which is tried by name
                plausible, significant, th_e, act = _acceptable(d, grams, [*chosen, e], lp_scaled)
                gain, folds = _gain_on(trials[e], cur, act)
                a_w, r_w = worst_axis(trials[e], cur, hid)
                why = None
                if not plausible:
                    why = "implausible magnitude"
                    imu_implausible |= e == "imu_bias"
                elif not significant:
                    why = "contribution below 3x the noise level"
                elif gain < MIN_GAIN:
                    why = f"held-out gain {gain:.3f} < {MIN_GAIN} on its axes"
                elif folds < K_FOLDS - 2:
                    why = f"only {folds} of {K_FOLDS} folds better on its axes"
                elif r_w > NRMSE_WORSE:
                    why = f"raises held-out {AXES_SHORT[a_w]} NRMSE x{r_w:.3f}"
                if why is not None:
                    rejected.append({"effect": e, "plausible": plausible,
                                     "significant": significant, "heldout_gain": gain,
                                     "axes": [AXES_SHORT[a] for a in act],
                                     "reason": why, "theta": th_e.tolist()})  # fmt: skip
                    if plausible and significant:
                        tries += 1
                        if tries >= MAX_TRIES:
                            break
                    continue
                best = e
                step = {"effect": e, "heldout_gain": gain, "folds_improved": folds,
                        "axes": [AXES_SHORT[a] for a in act],
                        "worst_axis_ratio": r_w, "accepted": True}  # fmt: skip
                break
            n_named = sum(1 for x in chosen if x not in d.nuisance)
            if best is None or (best not in d.nuisance and n_named >= MAX_EFFECTS):
                steps.append({"effect": None, "accepted": False, "rejected": rejected})
                break
            step["rejected_before"] = rejected
            steps.append(step)
            chosen.append(best)
            cur = trials[best]
            cur = _swap_pass(d, grams, chosen, cur, steps, lp_scaled,
                             [c for c in cands if c not in d.nuisance])  # fmt: skip
    # backward pass: drop what the final set no longer needs on the axes it acts on
    dropping = True
    while dropping and len(chosen) > 1:
        dropping = False
        th = _fit_all(d, grams, chosen)
        costs = {}
        for e in chosen:
            act = acting_axes(d, e, _theta_of(d, chosen, th, e), lp_scaled)
            without = cv_axes(d, [x for x in chosen if x != e], grams)
            c = cur[:, act].sum()
            costs[e] = (float((without[:, act].sum() - c) / max(c, 1e-300)), without)
        e_min = min(costs, key=lambda e: costs[e][0])
        if costs[e_min][0] <= MIN_GAIN:
            steps.append({"dropped": e_min, "heldout_cost_on_its_axes": costs[e_min][0]})
            chosen.remove(e_min)
            cur = costs[e_min][1]
            dropping = True
    # the final guard: no finding may raise a held-out axis above the nominal (the offsets
    # are fitted beside the findings but are not findings: judged without them)
    refused: list[dict] = []
    while True:
        named = [x for x in chosen if x not in d.nuisance]
        if not named:
            break
        a_w, r_w = worst_axis(cv_axes(d, chosen, grams, predict=named), base, hid)
        if r_w <= NRMSE_WORSE:
            break
        # an offset collinear with a finding can bend it (hover: mass error ~ a constant):
        # the offset goes first if that alone fixes the axis
        off_r = {
            o: worst_axis(cv_axes(d, [x for x in chosen if x != o], grams, predict=named),
                          base, hid)[1]
            for o in chosen if o in d.nuisance
        }  # fmt: skip
        if off_r and min(off_r.values()) <= NRMSE_WORSE:
            o_out = min(off_r, key=lambda o: off_r[o])
            steps.append({"dropped": o_out, "why": "bends a finding: held-out "
                          f"{AXES_SHORT[a_w]} NRMSE x{r_w:.3f} with it"})  # fmt: skip
            chosen.remove(o_out)
            continue
        worst = {
            e: worst_axis(
                cv_axes(
                    d, [x for x in chosen if x != e], grams, predict=[x for x in named if x != e]
                ),
                base,
                hid,
            )[1]
            for e in named
        }
        e_out = min(worst, key=lambda e: worst[e])
        refused.append({"effect": e_out, "axis": AXES_SHORT[a_w], "nrmse_ratio": r_w,
                        "data": "held-out folds"})  # fmt: skip
        chosen.remove(e_out)
    named = [x for x in chosen if x not in d.nuisance]
    offsets = [x for x in chosen if x in d.nuisance]
    # order by how much each finding is needed (held-out score without it)
    if len(named) > 1:
        need = {e: cv_axes(d, [x for x in chosen if x != e], grams).sum() for e in named}
        named.sort(key=lambda e: -need[e])
    fitted = [*offsets, *named]
    acting: dict[str, list[int]] = {}
    if named:
        th = _fit_all(d, grams, fitted)
        acting = {e: acting_axes(d, e, _theta_of(d, fitted, th, e), lp_scaled) for e in named}
    pred = cv_prediction(d, fitted, named, grams)
    final = cv_axes(d, fitted, grams).sum() if fitted else score0
    return Selection(named, steps, score0, float(final), pred, offsets, refused, acting)


def cv_prediction(
    d: Design, fitted: list[str], named: list[str], grams: Grams | None = None
) -> NDArray[np.float64]:
    """(N, 6) held-out prediction of the findings ``named`` (fitted with ``fitted``, which
    also holds the offsets): each fold from a fit on the others."""
    pred = np.zeros_like(d.y)
    if not named:
        return pred
    ne = Normal(d, fitted, grams)
    A = np.concatenate([d.cols(i) for i in fitted], axis=2)
    keep = np.concatenate([np.full(d.cols(i).shape[2], float(i in named)) for i in fitted])
    for k in range(K_FOLDS):
        test_chunks = d.fold_of_chunk == k
        theta = ne.solve((~test_chunks).astype(float)) * keep
        m = test_chunks[d.chunk]
        pred[m] = A[m] @ theta
    return pred


def fit_theta(d: Design, ids: list[str]) -> dict[str, NDArray[np.float64]]:
    """theta per effect id (offsets too), least squares on all data."""
    th = _fit_all(d, Grams(d), ids)
    return {e: _theta_of(d, ids, th, e) for e in ids}


def fit_with_ci(d: Design, ids: list[str], seed: int = 0):
    """theta (full data) and block-bootstrap 95 % intervals, per effect id (offsets too)."""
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


def separability(
    d: Design,
    ids: list[str],
    theta: dict[str, NDArray[np.float64]],
    offsets: list[str] | None = None,
) -> list[dict]:
    """For each selected effect, the candidates this flight cannot tell it apart from:
    R^2 of its fitted contribution regressed on (the other selected effects, the offsets
    fitted beside them, and the candidate)."""
    g = Grams(d)
    G = g.XtX.sum(axis=(0, 1))
    warnings = []
    for e in ids:
        ie = g.cols[e]
        th = theta[e]
        cc = float(th @ G[np.ix_(ie, ie)] @ th)
        if cc <= 0:
            continue
        others = [g.cols[o] for o in [*(offsets or []), *ids] if o != e]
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
