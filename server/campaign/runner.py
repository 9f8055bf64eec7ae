"""Run a campaign: skip finished runs, fly the rest on a backend, aggregate, report.

Layout of the output directory: ``campaign.json`` (spec and fingerprint), ``runs.jsonl``
(one line per finished run, see :mod:`server.campaign.store`), ``aggregate.json``,
``rms_distribution.png``, ``worst_runs.png`` and ``report.html``.
"""

from __future__ import annotations

import importlib
import json
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from server.campaign.backends import LocalBackend, Replays, make_backend
from server.campaign.process_clock import process_start_perf_counter
from server.campaign.spec import CampaignSpec
from server.campaign.stats import aggregate, crash_verdicts, paired
from server.campaign.store import RunStore

N_WORST = 3
REPORT_NAME = "report.html"


class CampaignMismatchError(ValueError):
    """The output directory holds a different campaign."""


def prepare(spec: CampaignSpec, out_dir: Path) -> RunStore:
    """Create or reopen ``out_dir`` for ``spec``; refuse a directory of another campaign."""
    out_dir.mkdir(parents=True, exist_ok=True)
    meta = out_dir / "campaign.json"
    if meta.exists():
        old = json.loads(meta.read_text())
        if old.get("fingerprint") != spec.fingerprint():
            raise CampaignMismatchError(
                f"field 'out': directory {str(out_dir)!r} holds another campaign "
                f"(fingerprint {old.get('fingerprint')} != {spec.fingerprint()}); "
                "choose another --out"
            )
    meta.write_text(json.dumps(spec.to_json(), indent=2, default=str) + "\n")
    return RunStore(out_dir / "runs.jsonl")


def _import_report_modules() -> None:
    for name in ("server.campaign.report", "scipy.stats"):
        importlib.import_module(name)


def run_campaign(
    spec: CampaignSpec,
    out_dir: Path,
    *,
    backend: str = "local",
    workers: int = 2,
    scheduler: str | None = None,
    on_row: Callable[[int, int], None] | None = None,
    on_summary: Callable[[dict[str, Any]], None] | None = None,
    started_at: float | None = None,
    pool: LocalBackend | None = None,
    cancel: threading.Event | None = None,
    extra: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Fly every (variant, seed) of ``spec`` not yet in ``out_dir``; returns the summary.

    ``on_row(done, total)`` is called after each finished run (progress bars).
    ``on_summary(summary)`` is called with the result as soon as it is complete (the
    aggregates, the paired comparisons, the worst runs' replay check; ``aggregate.json``
    written), before the figures and ``report.html`` are drawn: the report does not hold
    the result. The returned summary (and ``aggregate.json``, rewritten) adds
    ``report_wall_s``, the time taken by the figures and the report after it.

    Timing, from ``started_at`` (a :func:`time.perf_counter` value; default: this
    process's start, so the interpreter and the command's imports count):
    ``startup_s`` until the first flight began in a worker (``pool_wait_s``: the part of it
    after this call, the workers' start); ``vehicle_seconds_per_wall_second``
    the new runs' simulated seconds over the wall time until the result;
    ``flights_vehicle_seconds_per_wall_second`` the same from the start of the workers to
    the last row (what this field meant before issue 22).

    ``pool``: fly on these already started workers (``twin pool``'s warm backend, which
    this call leaves open; ``backend`` and ``workers`` are then ignored); the summary
    says ``pool`` true and ``backend`` ``"local (pool)"``. ``cancel``: an event that, once
    set, stops the flights (:class:`~server.campaign.backends.CampaignCancelledError`;
    the finished runs are in ``runs.jsonl``). ``extra``: fields added to the summary
    (the pool's ``pool_client_s``, its client's own time from its start to its request).
    """
    if started_at is None:
        started_at = process_start_perf_counter()
    store = prepare(spec, out_dir)
    tasks = [t for t in spec.tasks() if not store.done(t["variant"], t["seed"])]
    total = len(spec.tasks())
    skipped = total - len(tasks)
    done = skipped
    if on_row:
        on_row(done, total)
    be = pool if pool is not None else make_backend(backend, workers, scheduler)
    # the report's modules (matplotlib, scipy.stats: ~0.8 s) load while the workers start
    threading.Thread(target=_import_report_modules, daemon=True).start()
    first_flight_at: float | None = None
    try:
        t0 = time.perf_counter()
        new_sim_s = 0.0
        rows: Iterator[dict[str, Any]] = be.rows(tasks, cancel)
        try:
            for row in rows:
                if first_flight_at is None:
                    first_flight_at = time.perf_counter() - float(row.get("wall_s") or 0.0)
                store.append(row)
                new_sim_s += float(row.get("flight_time_s") or 0.0)
                done += 1
                if on_row:
                    on_row(done, total)
        finally:
            close = getattr(rows, "close", None)
            if close is not None:
                close()
            store.close()
        wall = time.perf_counter() - t0
        summary, draw = summarise(spec, store, out_dir, replay=be.replay)
        t_result = time.perf_counter()
        t_from = started_at if started_at is not None else t0
        summary.update(
            {
                "resumed_runs": skipped,
                "new_runs": len(tasks),
                "wall_s": wall,
                "startup_s": (first_flight_at - t_from if first_flight_at is not None else None),
                "startup_from": "process start" if started_at is not None else "runner call",
                "pool_wait_s": first_flight_at - t0 if first_flight_at is not None else None,
                "result_wall_s": t_result - t_from,
                "vehicle_seconds_per_wall_second": (
                    new_sim_s / (t_result - t_from) if tasks else None
                ),
                "flights_vehicle_seconds_per_wall_second": (
                    new_sim_s / wall if tasks and wall > 0 else None
                ),
                "backend": "local (pool)" if pool is not None else backend,
                "pool": pool is not None,
                "workers": (
                    pool.workers if pool is not None else workers if backend == "local" else None
                ),
                **(extra or {}),
            }
        )
        _write_aggregate(out_dir, summary)
        if on_summary:
            on_summary(summary)
        draw()
    finally:
        if pool is None:
            be.close()
    summary["report_wall_s"] = time.perf_counter() - t_result
    _write_aggregate(out_dir, summary)
    return summary


def _write_aggregate(out_dir: Path, summary: dict[str, Any]) -> None:
    (out_dir / "aggregate.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")


def _task(spec: CampaignSpec, row: dict[str, Any]) -> dict[str, Any]:
    """The task that flew ``row``."""
    return {
        "mission": spec.mission,
        "wind": spec.wind,
        "airframe": row["airframe"],
        "allocation": row["allocation"],
        "variant": row["variant"],
        "seed": row["seed"],
    }


def summarise(
    spec: CampaignSpec,
    store: RunStore,
    out_dir: Path,
    replay: Callable[[list[dict[str, Any]]], Replays] | None = None,
) -> tuple[dict[str, Any], Callable[[], None]]:
    """Aggregates per variant, paired comparisons with the primary variant, and the check
    that the worst runs replay bit-identically; and the function that then draws the
    figures and writes ``report.html`` (the summary's ``report``) from that summary.

    ``replay`` re-flies the worst runs (:meth:`LocalBackend.replay`: on the campaign's
    warm workers, while this process aggregates); None: here."""
    seeds = set(spec.seeds)
    by_variant = {
        v.label: sorted(
            (r for (lab, s), r in store.rows.items() if lab == v.label and s in seeds),
            key=lambda r: r["seed"],
        )
        for v in spec.variants
    }
    primary = spec.variants[0].label
    worst = sorted(by_variant[primary], key=lambda r: -(r["rms_position_error_m"] or float("inf")))[
        :N_WORST
    ]
    replays = (replay or LocalBackend(1).replay)([_task(spec, r) for r in worst])
    variants = {lab: aggregate(rows) for lab, rows in by_variant.items()}
    comparisons = {
        f"{lab} vs {primary}": paired(by_variant[primary], rows)
        for lab, rows in by_variant.items()
        if lab != primary
    }
    flights = list(zip(worst, replays(), strict=True)) if worst else []
    replay_ok = (
        all(
            f["rms_position_error_m"] == r["rms_position_error_m"]
            or (r["rms_position_error_m"] is None)
            for r, f in flights
        )
        if flights
        else None
    )
    summary: dict[str, Any] = {
        "mission": spec.mission.get("name"),
        "mission_file": spec.mission_file,
        "wind": spec.wind.get("name"),
        "primary": primary,
        **variants[primary],
        "variants": variants,
        "comparisons": comparisons,
        "crash_verdicts": {lab: crash_verdicts(rows) for lab, rows in by_variant.items()},
        "worst_seeds": [r["seed"] for r in worst],
        "worst_replay_identical": replay_ok,
        "fingerprint": spec.fingerprint(),
        "out": str(out_dir),
        "report": str(out_dir / REPORT_NAME),
    }

    def draw() -> None:
        # matplotlib is imported here, not with the module: the local backend's forkserver
        # preloads the calling script, and the workers never draw
        from server.campaign.report import distribution_figure, worst_runs_figure, write_report

        figs: list[tuple[Path, str]] = []
        if any(by_variant.values()):
            figs.append(
                (
                    distribution_figure(by_variant, out_dir / "rms_distribution.png"),
                    "RMS position error over the airborne part of each flight: histogram and CDF.",
                )
            )
        if flights:
            tracks = [(r, f["columns"]) for r, f in flights]
            figs.append(
                (
                    worst_runs_figure(tracks, out_dir / "worst_runs.png"),
                    f"The {len(flights)} runs of {primary} with the largest RMS error, "
                    "re-flown from their seeds (bit-identical replay), against the reference.",
                )
            )
        title = f"Campaign: {summary['mission']} in {summary['wind']}, {len(spec.seeds)} seeds"
        write_report(out_dir, title, summary, figs)

    return summary, draw
