"""Figures of the fleet report of a farm inspection (:mod:`sim.turbine.fleet_report`): the
flown paths of every vehicle over the farm (top view), and the sorties on the fleet clock
against one vehicle doing every package."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from sim.report.canvas import new_figure
from sim.turbine.farm_planner import FarmPlan

FLEET_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
                 "tab:pink", "tab:olive")  # fmt: skip
"""Colour of vehicle V1, V2, ..."""


def plot_fleet_paths(plan: FarmPlan, paths: Sequence[Sequence[np.ndarray]]) -> Figure:
    """Top view (x east, y north, m): turbines, pads and every vehicle's flown paths."""
    fig, (ax,) = new_figure(1, 1, width_in=10.0, row_height_in=3.6)
    for t in plan.farm.turbines:
        ax.plot(t.base_W_m[0], t.base_W_m[1], "k^", ms=8)
        ax.annotate(t.name, (t.base_W_m[0], t.base_W_m[1]), textcoords="offset points",
                    xytext=(4, 6))  # fmt: skip
    for i, (v, ps) in enumerate(zip(plan.vehicles, paths, strict=True)):
        c = FLEET_COLOURS[i % len(FLEET_COLOURS)]
        for k, p in enumerate(ps):
            ax.plot(p[:, 0], p[:, 1], color=c, lw=0.8, label=v.name if k == 0 else None)
        for s in v.sorties:
            ax.plot(*s.pad_W_m, "s", color=c, ms=6)
    ax.set_xlabel("x_W [m]")
    ax.set_ylabel("y_W [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(True, alpha=0.3)
    return fig


def plot_fleet_timeline(plan: FarmPlan, report: dict[str, Any]) -> Figure:
    """Sorties of each vehicle on the fleet clock (bars), the farm time and one vehicle's."""
    n = len(plan.vehicles)
    fig, (ax,) = new_figure(1, 1, width_in=10.0, row_height_in=0.5 * n + 1.6)
    for i, v in enumerate(report["vehicles"]):
        c = FLEET_COLOURS[i % len(FLEET_COLOURS)]
        for s in v["sorties"]:
            ax.barh(i, s["flight_time_s"] / 60.0, left=s["start_s"] / 60.0, color=c, height=0.6)
            ax.text((s["start_s"] + 0.5 * s["flight_time_s"]) / 60.0, i,
                    f"{s['energy_Wh']:.1f} Wh", ha="center", va="center", fontsize=7)  # fmt: skip
    ax.barh(n, report["single_vehicle_time_s"] / 60.0, color="0.6", height=0.6)
    ax.set_yticks(range(n + 1), [v.name for v in plan.vehicles] + ["one vehicle (est.)"])
    ax.axvline(report["farm_time_s"] / 60.0, color="k", ls="--", lw=1)
    ax.set_xlabel("fleet time [min]")
    ax.grid(True, axis="x", alpha=0.3)
    return fig
