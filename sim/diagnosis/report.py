"""HTML report of a diagnosis: residuals over time and over the envelope, before / after.

Figures (matplotlib Agg, embedded as base64 PNGs in the style of :mod:`sim.report.html`):
the six low-passed residuals against time, before and after the fitted effects, with the
noise level; each significant axis's residual against the envelope variable it
concentrates on; implied vs modelled load on the most significant axis, before and after;
and, for twin recordings, the re-flown trajectory with the nominal and the corrected model.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from sim.diagnosis.catalogue import BY_ID
from sim.diagnosis.diagnose import Diagnosis
from sim.diagnosis.locate import AXES, AXIS_UNITS
from sim.diagnosis.signals import lowpass
from sim.diagnosis.verdict import verdict_lines
from sim.report.html import EmbeddedFigure, TextSection, render_report_html
from sim.report.summary_table import SummaryRow


def _after(D: Diagnosis) -> np.ndarray:
    """Residual after the findings, each 2 s block predicted by a fit on the other folds
    (held out); the full-data fit where no held-out prediction is stored."""
    if D.heldout_pred is not None:
        return D.located.residual - D.heldout_pred
    ctx = D.located.ctx
    delta = np.zeros_like(D.located.residual)
    for e in D.ids:
        phi = BY_ID[e].regressor(ctx)
        if phi is not None:
            th = D.theta[e]
            if e == "steady_wind" and D.located is not None:
                th = np.zeros_like(th)  # already in the re-linearised residual
            delta += phi @ th
    return D.located.residual - delta


def write_report(D: Diagnosis, out_dir: Path, resim: dict[str, Any] | None = None) -> Path:
    """Write ``report.html`` (and its PNGs) into ``out_dir``; returns the HTML path."""
    out_dir.mkdir(parents=True, exist_ok=True)
    L = D.located
    ctx = L.ctx
    r = D.result
    t = ctx.t_s
    figs: list[EmbeddedFigure] = []
    r0 = (D.located0 or L).residual_lp
    r1 = lowpass(_after(D), ctx.dt_s)
    fig, axs = plt.subplots(6, 1, figsize=(10, 11), sharex=True)
    for a in range(6):
        axs[a].plot(t, r0[:, a], ".", ms=1, label="before (nominal model)")
        axs[a].plot(t, r1[:, a], ".", ms=1, label="after (findings, held-out folds)")
        axs[a].axhspan(-L.lp_noise[a], L.lp_noise[a], color="0.85", label="noise level")
        axs[a].set_ylabel(f"{AXES[a]}\n[{AXIS_UNITS[a]}]", fontsize=8)
    axs[0].legend(loc="upper right", fontsize=7, markerscale=8)
    axs[-1].set_xlabel("t [s]")
    fig.suptitle("Residual loads (implied - model), low-passed over 1 s")
    p = out_dir / "residuals_time.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    figs.append(EmbeddedFigure(p, "Residual loads per body axis before and after the fitted "
                                  "effects; grey band: noise level of the low-passed residual. "
                                  "Held-out measure: 'after' is each 2 s block predicted by a "
                                  "fit on the other folds (5 contiguous folds), low-passed "
                                  "over 1 s."))  # fmt: skip
    sig = [a for a in range(6) if L.z[a] > 3.0] or [int(np.argmax(L.z))]
    fig, axs = plt.subplots(len(sig), 1, figsize=(8, 3 * len(sig)), squeeze=False)
    for i, a in enumerate(sig):
        conc = L.where[a]["concentration"]
        var = conc[0]["variable"] if conc else "airspeed_mps"
        x = ctx.envelope[var]
        axs[i, 0].plot(x, r0[:, a], ".", ms=1, label="before")
        axs[i, 0].plot(x, r1[:, a], ".", ms=1, label="after")
        axs[i, 0].set_xlabel(var)
        axs[i, 0].set_ylabel(f"{AXES[a]} [{AXIS_UNITS[a]}]")
    axs[0, 0].legend(fontsize=7, markerscale=8)
    fig.tight_layout()
    p = out_dir / "residuals_envelope.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    figs.append(
        EmbeddedFigure(
            p,
            "Residual against the envelope variable it concentrates on; "
            "'after': held-out folds, 1 s low-pass.",
        )
    )
    a = int(np.argmax(L.z))
    fig, ax = plt.subplots(figsize=(10, 3.5))
    imp = lowpass(ctx.implied, ctx.dt_s)[:, a]
    ax.plot(t, imp, "k.", ms=1, label="implied by the recording")
    ax.plot(t, imp - r0[:, a], ".", ms=1, label="nominal model")
    ax.plot(t, imp - r1[:, a], ".", ms=1, label="model + findings")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"{AXES[a]} [{AXIS_UNITS[a]}]")
    ax.legend(fontsize=7, markerscale=8)
    fig.tight_layout()
    p = out_dir / "overlay.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    figs.append(
        EmbeddedFigure(
            p,
            f"Before/after overlay on the most significant axis ({AXES[a]}); "
            "'model + findings': held-out folds, 1 s low-pass.",
        )
    )
    if resim and "t_s" in resim:
        fig, ax = plt.subplots(figsize=(8, 4))
        ax.plot(resim["rec_xy"][:, 0], resim["rec_xy"][:, 1], "k-", lw=2, label="recording")
        ax.plot(resim["nom_xy"][:, 0], resim["nom_xy"][:, 1], "--", label="re-flown, nominal")
        ax.plot(resim["cor_xy"][:, 0], resim["cor_xy"][:, 1], "-", label="re-flown, corrected")
        ax.set_aspect("equal")
        ax.set_xlabel("x east [m]")
        ax.set_ylabel("y north [m]")
        ax.legend(fontsize=7)
        fig.tight_layout()
        p = out_dir / "resim.png"
        fig.savefig(p, dpi=90)
        plt.close(fig)
        figs.append(EmbeddedFigure(p, "Same mission, wind scenario and seed re-flown with the "
                                      "nominal and the corrected airframe."))  # fmt: skip
    fig_h = _heldout_figure(r, out_dir)
    if fig_h is not None:
        figs.append(fig_h)
    summary = [SummaryRow("samples used", str(r["samples_used"]), ""),
               SummaryRow("force from", r["force_source"], "")]  # fmt: skip
    for ax_name in AXES:
        summary.append(SummaryRow(f"NRMSE {ax_name} before / after (held-out)",
                                  f"{r['nrmse_before'][ax_name]:.3f} / {r['nrmse_after'][ax_name]:.3f}", ""))  # fmt: skip  # noqa: E501
    sections = [
        TextSection(
            "Where the model and the recording disagree",
            "\n\n".join(r["statements"]) or "No significant residual on any axis.",
        ),
        TextSection(
            "Findings",
            r["summary"],
            ("effect", "axes", "parameters", "95 % interval", "variance explained", "why"),
            tuple(
                (
                    f["effect"],
                    ", ".join(f["axes"]),
                    ", ".join(f"{k}={v:.4g}" for k, v in f["parameters"].items()),
                    ", ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in f["ci95"].values()),
                    f"{f['variance_explained']:.2f}",
                    f["explanation"],
                )
                for f in r["findings"]
            ),
        ),
        TextSection(
            "Unexplained", "\n\n".join(u["statement"] for u in r["unexplained"]) or "None."
        ),
        TextSection(
            "What else happened (offsets, demoted, refused, too small to see)",
            "\n\n".join(verdict_lines(r)) or "Nothing demoted or refused.",
        ),
        TextSection(
            "Held-out results",
            "Per held-out data set and body axis: RMS of the residual low-passed at 0.25 s "
            "before (nominal model) and after (with the findings), in m/s^2 of specific force "
            "(force axes) and rad/s^2 of angular acceleration (moment axes), and the NRMSE "
            "(over the pooled std of the implied forces or moments). 'folds': each 2 s block "
            "of the fitted recording predicted by a fit on the other folds; --heldout files: "
            "the parameters of the fitted recording, never fitted on them.",
            (
                "held-out data",
                "axis",
                "RMS before",
                "RMS after",
                "unit",
                "NRMSE before",
                "NRMSE after",
            ),
            tuple(_heldout_rows(r)),
        ),
        TextSection(
            "Separability",
            "\n\n".join(
                f"{s['effect']} vs {s['confused_with']} (R^2 {s['r2']}): {s['manoeuvre']}"
                for s in r["separability"]
            )
            or "Every selected effect is separable on this flight.",
        ),
    ]
    html = render_report_html(
        f"Model-mismatch diagnosis: {Path(r['source']).name}",
        [(Path(r["source"]).name, r["airframe"])], ("recording", "airframe"),
        summary, figs, [], sections,
    )  # fmt: skip
    out = out_dir / "report.html"
    out.write_text(html)
    return out


def _heldout_sets(r: dict[str, Any]) -> list[tuple[str, dict, dict, list, list]]:
    h = r["heldout"]
    sets = [("folds of " + Path(r["source"]).name, h["folds"]["rms_before"],
             h["folds"]["rms_after"], [r["nrmse_before"][a] for a in AXES],
             [r["nrmse_after"][a] for a in AXES])]  # fmt: skip
    for f in h["files"]:
        sets.append((Path(f["source"]).name, f["rms_before"], f["rms_after"],
                     f["nrmse_before"], f["nrmse_after"]))  # fmt: skip
    return sets


def _heldout_rows(r: dict[str, Any]):
    for name, rb, ra, nb, na in _heldout_sets(r):
        for i, a in enumerate(AXES):
            yield (name if i == 0 else "", a, f"{rb[a]:.4g}", f"{ra[a]:.4g}",
                   "m/s^2" if i < 3 else "rad/s^2", f"{nb[i]:.3f}", f"{na[i]:.3f}")  # fmt: skip


def _heldout_figure(r: dict[str, Any], out_dir: Path) -> EmbeddedFigure | None:
    """Bars per held-out data set: RMS before / after per body axis in physical units."""
    sets = _heldout_sets(r)
    fig, axs = plt.subplots(len(sets), 2, figsize=(10, 2.8 * len(sets)), squeeze=False)
    x = np.arange(3)
    for i, (name, rb, ra, _nb, _na) in enumerate(sets):
        for j, (lo, unit) in enumerate(((0, "m/s^2"), (3, "rad/s^2"))):
            ax = axs[i, j]
            names = AXES[lo : lo + 3]
            ax.bar(x - 0.2, [rb[a] for a in names], 0.4, label="before (nominal)")
            ax.bar(x + 0.2, [ra[a] for a in names], 0.4, label="after (findings)")
            ax.set_xticks(x, names, fontsize=8)
            ax.set_ylabel(f"RMS [{unit}]", fontsize=8)
            ax.set_title(name, fontsize=8)
    axs[0, 0].legend(fontsize=7)
    fig.tight_layout()
    p = out_dir / "heldout.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    return EmbeddedFigure(p, "Held-out residual per body axis, before and after the findings: "
                             "specific force (m/s^2) and angular acceleration (rad/s^2), RMS of "
                             "the 0.25 s low-passed residual; 'folds': the fitted recording's "
                             "2 s blocks predicted by fits on the other folds; other panels: "
                             "--heldout files the fit never saw.")  # fmt: skip
