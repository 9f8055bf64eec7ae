"""``twin campaign MISSION --airframe A --wind SCENARIO --seeds N``: argument parsing, the
input checks and the progress bar; the logic is in :mod:`server.campaign.runner`.

With the local backend the command first looks for a running ``twin pool`` (warm workers
that outlive the command, :mod:`server.campaign.pool_server`): if one answers and flies
this very code, the campaign runs there and this process only draws it
(:mod:`server.cli.campaign_client`); else (no pool, a stale socket, other code,
``--no-pool``, ``--backend dask``) it runs here as it always did.

Ctrl-C stops the campaign after cancelling the queued runs; every finished run is already
in ``runs.jsonl`` and the same command resumes where it stopped.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from server.cli.options import (
    EVERY_AIRFRAME_HELP,
    add_controller_option,
    add_mission_options,
    add_wind_observer_option,
)
from server.cli.output import (
    EXIT_INTERRUPTED,
    BadInputError,
    bad_input,
    finish,
    human_console,
    mission_error_line,
    progress_bar,
)

if TYPE_CHECKING:
    from rich.console import Console

    from server.campaign.spec import CampaignSpec


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``campaign`` to the ``twin`` sub-parsers; its parser."""
    c = sub.add_parser("campaign", help="Monte Carlo flights over seeds (local or Dask)")
    add_mission_options(c, EVERY_AIRFRAME_HELP)
    c.add_argument("--wind", default="calm", help="wind scenario name or file")
    c.add_argument("--seeds", type=int, default=100, help="number of seeds")
    c.add_argument("--first-seed", type=int, default=0, help="seeds first..first+N-1")
    c.add_argument(
        "--compare-airframe", default=None, help="also fly this airframe on the same seeds"
    )
    c.add_argument(
        "--compare-allocation", default=None, help="also fly this allocation on the same seeds"
    )
    add_wind_observer_option(c)
    add_controller_option(c)
    c.add_argument(
        "--compare-controller",
        default=None,
        help="also fly this controller (paper | thesis | twin) on the same seeds",
    )
    c.add_argument(
        "--compare-still-air",
        action="store_true",
        help="also fly the paper's still-air allocation (wind observer off) on the same seeds",
    )
    c.add_argument("--workers", type=int, default=None, help="local worker processes")
    c.add_argument("--backend", default="local", help="local | dask")
    c.add_argument("--scheduler", default=None, help="Dask scheduler address (tcp://host:port)")
    c.add_argument(
        "--out",
        default=None,
        help="output directory (default out/campaign-<mission>-<wind>-<airframe>-<allocation>-"
        "<fingerprint of mission, wind, variants and source code>: the same command resumes it)",
    )
    c.add_argument("--json", action="store_true", help="last stdout line is the aggregate")
    c.add_argument(
        "--no-pool",
        action="store_true",
        help="do not use a running 'twin pool' (fly on this command's own workers)",
    )
    return c


def checked_campaign(
    args: argparse.Namespace, sources: str | None = None
) -> tuple[CampaignSpec, Path, int]:
    """The campaign ``args`` ask for: its spec, output directory and local worker count,
    after checking every input (relative paths against the current directory).

    ``sources``: the :func:`~server.campaign.source_stamp.sources_hash` of the code that
    will fly, when the caller already has it (a ``twin pool`` flies the code it hashed at
    its start); None hashes the sources on disk.

    Raises
    ------
    BadInputError
        One line naming the field (the mission, the wind, an airframe, a compared
        variant, the seeds, the backend, the scheduler, the workers).
    """
    import sim
    from missions.compile import check_envelope
    from missions.errors import MissionError
    from missions.scenarios import load_scenario
    from missions.schema import load_any_mission
    from server.campaign.backends import BACKENDS, default_workers
    from server.campaign.source_stamp import package_dirs, sources_hash
    from server.campaign.spec import CampaignSpec, Variant
    from sim import airframes
    from sim.flight import AirframeError, check_allocation, check_controller

    try:
        mission = load_any_mission(args.mission)  # the Chapter 5 scenarios too (delta)
        wind = load_scenario(args.wind)
        wo = args.wind_observer == "on"
        ctrl = check_controller(args.controller, args.airframe)
        variants = [Variant(args.airframe, check_allocation(args.allocation), wo, ctrl)]
        if args.compare_airframe:
            variants.append(Variant(args.compare_airframe, args.allocation, wo, ctrl))
        if args.compare_allocation:
            alloc = check_allocation(args.compare_allocation)
            variants.append(Variant(args.airframe, alloc, wo, ctrl))
        if args.compare_still_air:
            variants.append(Variant(args.airframe, args.allocation, False, ctrl))
        if args.compare_controller:
            other = check_controller(args.compare_controller, args.airframe)
            variants.append(Variant(args.airframe, args.allocation, wo, other))
        for v in variants:
            af = airframes.get_airframe(v.airframe)
            if mission.kind not in af.mission_kinds:
                raise ValueError(
                    f"field 'airframe': airframe {v.airframe!r} does not fly missions of kind "
                    f"{mission.kind!r} (it flies {', '.join(af.mission_kinds)})"
                )
            check_envelope(mission, af.envelope)
    except MissionError as e:
        raise BadInputError(mission_error_line(e, args.mission)) from e
    except (AirframeError, ValueError) as e:
        raise BadInputError(str(e)) from e
    if len(set(variants)) != len(variants):
        raise BadInputError("field 'compare-*': the compared variant equals the primary one")
    if not 1 <= args.seeds <= 1_000_000:
        raise BadInputError(f"field 'seeds': value {args.seeds} must be within [1, 1000000]")
    if args.first_seed < 0:
        raise BadInputError(f"field 'first-seed': value {args.first_seed} must be >= 0")
    if args.backend not in BACKENDS:
        raise BadInputError(
            f"field 'backend': value {args.backend!r} must be one of {', '.join(BACKENDS)}"
        )
    if args.backend == "dask" and not args.scheduler:
        raise BadInputError(
            "field 'scheduler': required with --backend dask (e.g. tcp://host:8786)"
        )
    workers = args.workers if args.workers is not None else default_workers()
    if not 1 <= workers <= 512:
        raise BadInputError(f"field 'workers': value {workers} must be within [1, 512]")
    spec = CampaignSpec(
        mission=mission.model_dump(mode="json"),
        mission_file=str(args.mission),
        wind=wind.model_dump(mode="json"),
        variants=tuple(variants),
        seeds=tuple(range(args.first_seed, args.first_seed + args.seeds)),
        # the code flown is part of the experiment: a resumed campaign never mixes rows of
        # an edited twin with the old ones (the version string alone does not change)
        software_version=f"{sim.__version__}+src.{sources or sources_hash(package_dirs())}",
    )
    # the default directory is the experiment's own (mission, wind, variants, code): the
    # same command resumes it, another one (or the same after an edit) gets a fresh one
    out = (
        Path(args.out)
        if args.out
        else Path("out")
        / (
            f"campaign-{mission.name}-{wind.name}-{args.airframe}-{args.allocation}"
            f"-{spec.fingerprint()[:8]}"
        )
    )
    return spec, out, workers


def command(args: argparse.Namespace) -> int:
    """Run the campaign in a running ``twin pool`` if one answers (and flies this code);
    else check the input (one line and exit 2 if bad), run or resume the campaign here,
    print the aggregate; Ctrl-C exits 130 with every finished run kept."""
    if args.backend == "local" and not args.no_pool:
        from server.cli.campaign_client import run_through_pool

        code = run_through_pool(args)  # stdlib only until a pool has answered
        if code is not None:
            return code
    if args.backend == "local":  # the workers' imports overlap this command's own
        from server.campaign.backends import start_forkserver

        start_forkserver()
    from server.campaign.runner import CampaignMismatchError, run_campaign

    try:
        spec, out, workers = checked_campaign(args)
    except BadInputError as e:
        bad_input(str(e))
    try:
        with progress_bar("campaign") as update:
            update(0, len(spec.tasks()))
            summary = run_campaign(
                spec,
                out,
                backend=args.backend,
                workers=workers,
                scheduler=args.scheduler,
                on_row=update,
                # the result is printed as soon as it is complete, before the report
                on_summary=lambda s: deliver(s, args.json),
            )
    except CampaignMismatchError as e:
        bad_input(str(e))
    except KeyboardInterrupt:
        print_interrupted(out)
        return EXIT_INTERRUPTED
    human_console(args.json).print(f"report: {summary['report']}")
    return 0


def print_interrupted(out: Path | str) -> None:
    """The Ctrl-C line: where the finished runs are, and how to resume."""
    human_console(True).print(
        f"interrupted: finished runs are in {Path(out) / 'runs.jsonl'}; "
        "run the same command again to resume"
    )


def deliver(summary: dict[str, Any], as_json: bool) -> None:
    """The result, printed as soon as it is complete (before the report is drawn)."""
    _print_summary(human_console(as_json), summary)
    finish(summary, as_json)


def _print_summary(con: Console, s: dict[str, Any]) -> None:
    from rich.table import Table

    for label, a in s["variants"].items():
        lo, hi = a["crash_rate_ci95"]
        tab = Table(title=f"{s['mission']} / {s['wind']} / {label}: {a['runs']} runs")
        tab.add_column("quantity")
        for col in ("mean", "median", "p95", "max"):
            tab.add_column(col, justify="right")
        for m in ("rms_position_error_m", "max_position_error_m", "max_tilt_deg", "energy_Wh"):
            tab.add_row(m, *(f"{a[f'{m}_{c}']:.4g}" for c in ("mean", "median", "p95", "max")))
        con.print(tab)
        con.print(f"crashes {a['crashes']}/{a['runs']} (95 % CI {100 * lo:.1f}-{100 * hi:.1f} %)")
        if a.get("runs_ended_in_air"):
            con.print(
                f"  not landed: {a['runs_ended_in_air']} runs did not crash but were still in "
                "the air when the recording ended"
            )
        if a["crashes"]:
            con.print(
                f"  against the wind envelope: {a['crashes_inside_envelope']} inside "
                f"(controller), {a['crashes_outside_envelope']} outside (the air)"
            )
    for label, c in s["comparisons"].items():
        con.print(
            f"paired {label}: RMS diff mean {c['rms_diff_m_mean']:+.4f} m, "
            f"median {c['rms_diff_m_median']:+.4f} m, worse in "
            f"{100 * c['fraction_b_worse']:.0f} % of {c['paired_seeds']} seeds, "
            f"Wilcoxon p = {c['wilcoxon_p']:.3g}"
        )
    rate = s.get("vehicle_seconds_per_wall_second")
    if rate:
        con.print(
            f"{rate:.0f} simulated vehicle-seconds per wall second ({s['backend']}, from the "
            f"{s['startup_from']} to the result; start-up {s['startup_s']:.2f} s to the 1st "
            f"flight, {s['pool_wait_s']:.2f} s of it waiting for the workers)"
        )
