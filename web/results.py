"""Campaign results and diagnosis reports in the console's Records tab.

- **Campaigns**: pick one; its summary from ``TwinService.campaign_results`` (median and
  95th percentile of the RMS position error over the runs that did not crash, the crash
  rate with its Clopper-Pearson 95 % interval; :func:`server.service.campaigns.summarise`)
  and the distribution of the per-run RMS position error as a histogram (uPlot).
- **Diagnoses**: the diagnoses of ``TwinService.list_diagnoses`` (``<data dir>/diagnoses``,
  also those written there by ``twin diagnose --out``), each with its state, one-line
  summary and a link that opens its HTML report from the REST API
  (``GET /api/v1/diagnoses/<id>/report``) in a new browser tab; *Diagnose recording*
  diagnoses the recording picked above (``TwinService.start_diagnosis``).
"""

from __future__ import annotations

import html
import math
from typing import Any

import numpy as np
import viser
import viser.uplot as up

from server.service.errors import ServiceError

NO_CAMPAIGN = "(none)"
HIST_BINS_MAX = 20
BOX_STYLE = "font-size:0.85em; padding:0 0.75em"


def histogram_steps(values: np.ndarray, bins_max: int = HIST_BINS_MAX) -> tuple[np.ndarray, ...]:
    """Outline of the histogram of ``values`` as a step line ``(x, counts)``: each bin's
    left and right edge at its count, closed to zero at both ends (x non-decreasing, as
    uPlot needs). Empty input gives empty arrays."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return np.zeros(0), np.zeros(0)
    n_bins = int(min(bins_max, max(1, math.ceil(math.sqrt(v.size)))))
    counts, edges = np.histogram(v, bins=n_bins)
    x = np.concatenate([[edges[0]], np.repeat(edges, 2)[1:-1], [edges[-1]]])
    y = np.concatenate([[0.0], np.repeat(counts.astype(float), 2), [0.0]])
    return x, y


def _fmt(x: Any, spec: str = ".3f") -> str:
    return "-" if x is None else format(float(x), spec)


class ResultsPanel:
    """The campaign and diagnosis widgets (built inside the Records tab).

    Parameters
    ----------
    server : viser.ViserServer
        The console's server.
    svc : TwinService
        The service layer.
    base_url : str
        Prefix of the report links; ``""`` (the console): links relative to the page,
        which the API port serves (``/viewer``), so they reach the API from wherever the
        browser reached the console (a remapped Docker port, another machine).
    """

    def __init__(self, server: viser.ViserServer, svc: Any, base_url: str) -> None:
        self.svc = svc
        self.base_url = base_url
        gui = server.gui
        self.diagnose = gui.add_button("Diagnose recording")
        self.diagnoses = gui.add_html(self.diagnoses_html([]))
        self.campaign = gui.add_dropdown("Campaign", (NO_CAMPAIGN,))
        self.campaign_summary = gui.add_markdown("**Campaigns**: none yet (POST /api/v1/campaigns)")
        z = np.zeros(1)
        self.campaign_plot = gui.add_uplot(
            (z, z),
            (up.Series(label="RMS error (m)"),
             up.Series(label="runs", stroke="#1f77b4", width=1.5, fill="rgba(31,119,180,0.25)")),
            title="RMS position error per run", aspect=2.2,
            scales={"x": up.Scale(time=False)},
        )  # fmt: skip
        self._campaign_ids: dict[str, str] = {}
        self._shown: tuple[str, int] | None = None

        @self.campaign.on_update
        def _(_: viser.GuiEvent) -> None:
            self._shown = None
            self.refresh_campaign()

    # ------------------------------------------------------------------ diagnoses
    def diagnoses_html(self, items: list[dict[str, Any]]) -> str:
        """The diagnoses table (newest first) with links to the reports."""
        head = "<b>Diagnoses</b>"
        if not items:
            return (f"<div style='{BOX_STYLE}'>{head}: none yet - pick a recording and "
                    "press <i>Diagnose recording</i> (or <code>twin diagnose REC --out "
                    "&lt;data dir&gt;/diagnoses/NAME</code>)</div>")  # fmt: skip
        rows = []
        for d in reversed(items[-8:]):
            ident = html.escape(d["id"])
            if d["report_available"]:
                url = html.escape(f"{self.base_url}/api/v1/diagnoses/{d['id']}/report")
                link = f"<a href='{url}' target='_blank' rel='noopener'>open report</a>"
            else:
                link = html.escape(d["state"])
            text = d.get("summary") or d.get("error") or ""
            found = ", ".join(f for f in d.get("findings") or [] if f)
            detail = html.escape(f"{found}: {text}" if found else text)
            rows.append(f"<tr><td>{ident}</td><td>{link}</td></tr>"
                        f"<tr><td colspan='2' style='color:#666'>{detail}</td></tr>")  # fmt: skip
        return (f"<div style='{BOX_STYLE}'>{head}<table style='width:100%'>"
                f"{''.join(rows)}</table></div>")  # fmt: skip

    def refresh_diagnoses(self) -> None:
        text = self.diagnoses_html(self.svc.list_diagnoses())
        if self.diagnoses.content != text:
            self.diagnoses.content = text

    # ------------------------------------------------------------------ campaigns
    def refresh_campaigns(self) -> None:
        cs = self.svc.list_campaigns()
        ids = {f"{c['id']} ({c['state']}, {c['runs_done']}/{c['n_runs']})": c["id"]
               for c in reversed(cs)}  # fmt: skip
        opts = tuple(ids) or (NO_CAMPAIGN,)
        self._campaign_ids = ids
        if tuple(self.campaign.options) != opts:
            current = self._campaign_of(self.campaign.value)
            self.campaign.options = opts
            keep = [k for k, v in ids.items() if v == current]
            self.campaign.value = keep[0] if keep else opts[0]  # type: ignore[misc]
        self.refresh_campaign()

    def _campaign_of(self, label: str) -> str | None:
        if label in self._campaign_ids:
            return self._campaign_ids[label]
        return label.split(" ", 1)[0] if label != NO_CAMPAIGN else None

    def refresh_campaign(self) -> None:
        """Summary and histogram of the picked campaign (redrawn when its runs change)."""
        cid = self._campaign_of(self.campaign.value)
        if cid is None:
            return
        try:
            res = self.svc.campaign_results(cid)
        except ServiceError:
            return
        key = (cid, len(res["runs"]))
        if key == self._shown:
            return
        self._shown = key
        s = res["summary"]
        rms = np.array([r.get("rms_position_error_m") for r in res["runs"]
                        if not r.get("crashed") and r.get("rms_position_error_m") is not None],
                       dtype=float)  # fmt: skip
        crash = s.get("crash_rate")
        crash_txt = "-" if crash is None else (
            f"{100 * crash:.1f} % [{100 * s['crash_rate_ci95_low']:.1f}, "
            f"{100 * s['crash_rate_ci95_high']:.1f}]")  # fmt: skip
        self.campaign_summary.content = (
            f"**Campaign {cid}** ({res['state']}, {res['runs_done']}/{res['n_runs']} runs, "
            f"{res.get('wind_scenario', 'calm')}): RMS error median "
            f"{_fmt(s.get('rms_position_error_median_m'))} m, p95 "
            f"{_fmt(s.get('rms_position_error_p95_m'))} m; max error p95 "
            f"{_fmt(s.get('max_position_error_p95_m'))} m; crashes {crash_txt}"
        )
        x, y = histogram_steps(rms)
        if len(x):
            self.campaign_plot.data = (x, y)
