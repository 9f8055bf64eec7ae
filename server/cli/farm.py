"""``twin farm MISSION [--airframe A] [--wind S] [--seed N] [--out DIR] [--plan-only] [--json]``:
plan a ``farm_inspection`` mission for a fleet (:mod:`sim.turbine.farm_planner`: allocation,
sorties within the pack, transit layers, separation proved on the plan), fly every sortie
offline (:mod:`missions.farm_flight`) and write the fleet report
(:mod:`sim.turbine.fleet_report`): ``fleet_report.json``, ``fleet_report.html`` and its PNGs
in ``--out`` (default ``out/farm/<mission name>``). A plan that cannot keep the clearance,
the pack or the separation is refused before any flight (one line naming the field, exit 2).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from server.cli.output import bad_mission, finish, human_console, json_text


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``farm`` to the ``twin`` sub-parsers; its parser."""
    f = sub.add_parser("farm", help="a farm inspected by a fleet: plan, fly, fleet report")
    f.add_argument("mission", help="farm_inspection mission file (.json or .yaml)")
    f.add_argument("--airframe", default="white", help="annular wing: white | blue")
    f.add_argument("--wind", default=None, help="wind scenario name or file (default: calm)")
    f.add_argument("--seed", type=int, default=0, help="seed of the noise and wind RNGs")
    f.add_argument("--out", default=None, help="report directory (default out/farm/<name>)")
    f.add_argument("--plan-only", action="store_true", help="plan and prove, do not fly")
    f.add_argument("--json", action="store_true")
    return f


def command(args: argparse.Namespace) -> int:
    """Check the input (one line and exit 2 if bad), plan, fly, report."""
    from missions.errors import MissionError
    from missions.farm_plan import plan_farm_mission
    from missions.farm_schema import load_farm_mission
    from server.cli.options import checked_airframe, checked_seed_and_wind

    checked_airframe(args.airframe)
    wind = checked_seed_and_wind(args.seed, args.wind)
    con = human_console(args.json)
    try:
        mission = load_farm_mission(args.mission)
        t0 = time.perf_counter()
        plan = plan_farm_mission(mission, args.airframe, args.mission)
    except MissionError as e:
        bad_mission(e, args.mission)
    plan_s = time.perf_counter() - t0
    con.print(
        f"{mission.name}: {len(plan.vehicles)} vehicles, {len(plan.farm.turbines)} turbines, "
        f"{sum(len(v.sorties) for v in plan.vehicles)} sorties planned in {plan_s:.1f} s; "
        f"separation proved >= {plan.separation.min_m:.1f} m "
        f"(required {plan.fleet.required_separation_m:g} m), planned farm time "
        f"{plan.makespan_s:.0f} s vs one vehicle {plan.single_vehicle_time_s:.0f} s (est.)"
    )
    if args.plan_only:
        return finish(plan_summary(plan, plan_s), args.json)
    from missions.farm_flight import fly_farm
    from sim.turbine.fleet_report import fleet_report

    t1 = time.perf_counter()
    flown = fly_farm(plan, args.airframe, seed=args.seed, wind=wind, progress=con.print)
    fly_s = time.perf_counter() - t1
    rep = fleet_report(plan, flown)
    rep.update(
        {
            "mission": str(args.mission),
            "airframe": args.airframe,
            "wind": args.wind,
            "seed": args.seed,
            "plan_wall_s": plan_s,
            "fly_wall_s": fly_s,
        }
    )
    out = Path(args.out) if args.out else Path("out") / "farm" / mission.name
    write_report(plan, flown, rep, out)
    rep["report_dir"] = str(out)
    con.print(
        f"flown: {rep['crashes']} crashes, min separation {rep['min_separation_flown_m']:.1f} m, "
        f"min clearance {rep['min_clearance_m']:.2f} m, min blade coverage "
        f"{rep['min_coverage_fraction']:.3f}, largest sortie "
        f"{max(v['max_sortie_energy_Wh'] for v in rep['vehicles']):.1f} Wh of "
        f"{rep['pack_Wh']:g} Wh; farm time {rep['farm_time_s']:.0f} s vs one vehicle "
        f"{rep['single_vehicle_time_s']:.0f} s; requirements "
        f"{'met' if rep['requirement_met'] else 'NOT met: ' + str(rep['requirements'])}; "
        f"report in {out}"
    )
    return finish(rep, args.json)


def plan_summary(plan: Any, plan_s: float) -> dict[str, Any]:
    """The plan's numbers (``--plan-only``)."""
    return {
        "plan_wall_s": plan_s,
        "reference_min_separation_m": plan.separation.min_m,
        "required_reference_separation_m": plan.fleet.required_separation_m,
        "start_delays_s": list(plan.delays_s),
        "planned_farm_time_s": plan.makespan_s,
        "estimated_farm_time_s": plan.estimated_makespan_s,
        "single_vehicle_time_s": plan.single_vehicle_time_s,
        "vehicles": [
            {
                "name": v.name,
                "layer_altitude_m": v.layer_altitude_m,
                "turbines": [plan.farm.turbines[i].name for i in v.turbines],
                "sorties": [
                    {
                        "start_s": s.start_s,
                        "duration_s": s.duration_s,
                        "planned_energy_Wh": s.energy_Wh,
                        "packages": [f"{plan.farm.turbines[t].name} {p}" for t, p in s.packages],
                        "reference_min_clearance_m": s.plan.proved_clearance_m,
                    }
                    for s in v.sorties
                ],
            }
            for v in plan.vehicles
        ],
    }


def write_report(plan: Any, flown: Any, rep: dict[str, Any], out: Path) -> None:
    """``fleet_report.json``, the two PNGs and ``fleet_report.html`` in ``out``."""
    from sim.report.fig_fleet import plot_fleet_paths, plot_fleet_timeline
    from sim.report.html import EmbeddedFigure, TextSection, render_report_html
    from sim.report.summary_table import SummaryRow

    out.mkdir(parents=True, exist_ok=True)
    (out / "fleet_report.json").write_text(json_text(rep, indent=1) + "\n")
    figs = []
    for name, fig, cap in (
        ("fleet_paths", plot_fleet_paths(plan, [[s.p_W_m for s in f] for f in flown]),
         "Top view: turbines (triangles), pads (squares) and the flown paths per vehicle."),
        ("fleet_timeline", plot_fleet_timeline(plan, rep),
         "Sorties on the fleet clock (flown energy on each bar), the farm time (dashed) and "
         "the planner's estimate for one vehicle doing every package (grey)."),
    ):  # fmt: skip
        path = out / f"{name}.png"
        fig.savefig(path, dpi=110)
        figs.append(EmbeddedFigure(path, cap))
    keys = (
        ("crashes", rep["crashes"], ""),
        ("min_separation_flown_m", f"{rep['min_separation_flown_m']:.2f}", "m"),
        ("reference_min_separation_m", f"{rep['reference_min_separation_m']:.2f}", "m"),
        ("min_clearance_m", f"{rep['min_clearance_m']:.2f}", "m"),
        ("min_coverage_fraction", f"{rep['min_coverage_fraction']:.4f}", ""),
        ("farm_time_s", f"{rep['farm_time_s']:.0f}", "s"),
        ("single_vehicle_time_s", f"{rep['single_vehicle_time_s']:.0f}", "s"),
        ("speed_up_vs_single_vehicle", f"{rep['speed_up_vs_single_vehicle']:.2f}", ""),
        ("requirement_met", rep["requirement_met"], ""),
    )
    summary = [SummaryRow(k, str(v), u) for k, v, u in keys]
    rows = tuple(
        (
            v["name"],
            str(s["index"] + 1),
            ", ".join(s["packages"]),
            f"{s['start_s']:.0f}",
            f"{s['flight_time_s']:.0f}",
            f"{s['energy_Wh']:.2f}",
            f"{s['planned_energy_Wh']:.2f}",
            f"{s['min_clearance_m']:.2f}",
            "yes" if s["crashed"] else "no",
        )
        for v in rep["vehicles"]
        for s in v["sorties"]
    )
    trows = tuple(
        (
            t["name"],
            t["vehicle"],
            f"{t['coverage_fraction']:.4f}",
            f"{t['coverage_tower_fraction']:.4f}",
        )
        for t in rep["turbines"]
    )
    secs = [
        TextSection(
            "Sorties",
            f"Pack {rep['pack_Wh']:g} Wh (usable {rep['usable_Wh']:.1f} Wh planned), battery "
            f"swap {rep['battery_swap_s']:g} s between sorties.",
            (
                "vehicle",
                "sortie",
                "packages",
                "start [s]",
                "time [s]",
                "energy [Wh]",
                "planned [Wh]",
                "min clearance [m]",
                "crashed",
            ),
            rows,
        ),
        TextSection(
            "Coverage per turbine",
            "Blade area imaged (the coverage metric) and the tower beside it, over every sortie.",
            ("turbine", "vehicle", "blade coverage", "tower coverage"),
            trows,
        ),
    ]
    html = render_report_html(
        f"Fleet report: {rep['mission']}",
        [(rep["airframe"], str(rep["wind"]), str(rep["seed"]))],
        ("airframe", "wind", "seed"),
        summary,
        figs,
        [],
        secs,
    )
    (out / "fleet_report.html").write_text(html)
