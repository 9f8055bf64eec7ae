"""Plain-language lines for what the selection did beside its findings (docs/diagnosis.md,
Outputs): offsets fitted beside the findings, demoted and refused effects with the reason and
the missing candidate that would take the residual, lever-arm notes, and the catalogue
effects this flight is too small to show (with the manoeuvre that would). Shared by the
terminal (``twin diagnose``) and the HTML report."""

from __future__ import annotations

from typing import Any


def verdict_lines(r: dict[str, Any]) -> list[str]:
    """What happened beside the findings: offsets fitted beside them, demoted and refused
    effects (why, and which missing candidate would take the residual), lever-arm notes,
    and the catalogue effects this flight is too small to show."""
    out = []
    for o in r.get("offsets", []):
        out.append(o["statement"])
    for dm in r.get("demoted", []):
        who = dm.get("candidate_taking_it")
        take = (f"; the candidate that would take it: {who['effect']} (held-out R^2 "
                f"{who['heldout_r2']})" if who else "; no candidate in the catalogue takes it")  # fmt: skip  # noqa: E501
        out.append(f"demoted: {dm['effect']} - {dm.get('reason', 'moves with ' + dm['moves_with_unexplained'])}"  # noqa: E501
                   f"; missing: {dm.get('missing', '')}{take}")  # fmt: skip
    for rf in r.get("refused", []):
        out.append(f"refused: {rf['effect']} would raise the {rf['axis']} held-out NRMSE "
                   f"x{rf['nrmse_ratio']:.3f} ({rf['data']}; limit x1.02)")  # fmt: skip
    for n in r.get("moves_with", []):
        out.append(f"note: {n['note']}")
    small = r.get("too_small", [])
    if small:
        out.append("too small to see on this flight:")
        out.extend("  " + t["statement"] for t in small)
    return out
