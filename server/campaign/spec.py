"""What a campaign flies: mission, wind scenario, variants (airframe x allocation), seeds.

The spec's fingerprint (mission and scenario content, variants, software version) is
written to ``campaign.json``; resuming into a directory whose fingerprint differs is
refused, so a resumed campaign never mixes rows of different experiments.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass(frozen=True)
class Variant:
    """One compared configuration (paired on the same seeds)."""

    airframe: str
    allocation: str = "algorithm1"
    # annular wing: the allocation's wind estimate (sim.annular.wind_observer); False flies
    # the paper's still-air allocation (Sec. 3.3)
    wind_observer: bool = True
    # "twin" (the default controller) or the seed's own: "paper" (annular), "thesis" (delta)
    controller: str = "twin"

    @property
    def label(self) -> str:
        still = "" if self.wind_observer else "/still-air"
        ctrl = "" if self.controller == "twin" else f"/{self.controller}"
        return f"{self.airframe}/{self.allocation}{still}{ctrl}"


@dataclass(frozen=True)
class CampaignSpec:
    """A Monte Carlo campaign.

    Attributes
    ----------
    mission : dict
        Validated mission content (``model_dump(mode="json")``).
    mission_file : str
        Where it came from (for the report only).
    wind : dict
        Validated wind-scenario content.
    variants : tuple of Variant
        First is the primary one; the others are compared with it on paired seeds.
    seeds : tuple of int
        Flight seeds.
    software_version : str
        Version of the twin.
    """

    mission: dict[str, Any]
    mission_file: str
    wind: dict[str, Any]
    variants: tuple[Variant, ...]
    seeds: tuple[int, ...]
    software_version: str
    extra: dict[str, Any] = field(default_factory=dict)

    def fingerprint(self) -> str:
        """Hash of everything that determines the rows (not the seed list: adding seeds
        to a finished campaign extends it)."""
        doc = {
            "mission": self.mission,
            "wind": self.wind,
            "variants": [asdict(v) for v in self.variants],
            "software_version": self.software_version,
        }
        return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]

    def tasks(self) -> list[dict[str, Any]]:
        """One picklable task per (variant, seed), seed-major so pairs finish together."""
        return [
            {
                "mission": self.mission,
                "wind": self.wind,
                "airframe": v.airframe,
                "allocation": v.allocation,
                "wind_observer": v.wind_observer,
                "controller": v.controller,
                "variant": v.label,
                "seed": s,
            }
            for s in self.seeds
            for v in self.variants
        ]

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["fingerprint"] = self.fingerprint()
        d["seeds"] = [min(self.seeds), max(self.seeds)] if self.seeds else []
        return d
