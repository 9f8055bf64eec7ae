"""Wind-scenario files (version 1): mean wind with shear, standard turbulence, gusts.

A scenario is a JSON/YAML mapping; the named ones live beside this module
(``missions/scenarios/<name>.yaml``) and are versioned with the code. Blocks (all optional):

- ``mean``: steady wind ``speed_mps`` at ``reference_height_m`` blowing toward
  ``toward_deg`` (from +x_W = east toward +y_W = north, the mission files' angle
  convention), with an altitude ``profile``: ``uniform``, ``power`` (exponent
  ``shear_exponent``; 1/7 over open ground) or ``log`` (roughness ``roughness_length_m``).
- ``turbulence``: ``model`` (Dryden or von Karman in the MIL-F-8785C or MIL-HDBK-1797 form,
  or IEC 61400-1 Kaimal); MIL intensity by ``intensity`` (light / moderate / severe:
  W20 = 15 / 30 / 45 kt) or ``w20_kt``; Kaimal by ``turbine_class`` (A / B / C) and
  ``hub_speed_mps``, ``hub_height_m``. ``altitude_m`` and ``airspeed_mps`` override the
  flight's altitude and nominal airspeed used for the scales and the frozen field.
- ``gusts``: discrete 1-cosine gusts (amplitude, length, direction az/el in degrees, start
  time, optionally counted from the first sample of a mission phase such as ``move``).
- ``random_gusts``: ``count`` gusts whose parameters are drawn uniformly from the given
  ``[low, high]`` ranges with the flight's seed.
- ``sensors``: the flight computer's sensors (:class:`SensorSection`): per-sensor
  ``enabled`` switches (``gyro``, ``accel``, ``baro``, ``mag``, ``gps``, ``esc``, the
  names of :mod:`sim.sensors.params`), the GPS ``gps_mode`` (``rtk`` / ``standard``) and
  timed ``faults`` (``dropout``, ``frozen``, ``bias_step``). Applied when the flight runs on
  the EKF (``--estimator ekf``); absent means the default suite.

Version rule: :data:`SCENARIO_FILE_VERSION` changes when a file that an older twin accepts
would mean something different, or when a field is removed or becomes required. An
optional block whose absence keeps the old behaviour exactly (as ``sensors``) keeps the
version: every version-1 file reads, dumps and hashes (:meth:`WindScenario.content_sha256`)
as before; an older twin rejects a file using the new block as an unknown field.

Every rejection is a one-line :class:`~missions.errors.MissionError` naming the field.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any, Final, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    Strict,
    ValidationError,
    model_serializer,
    model_validator,
)

from missions.errors import MissionError, format_value
from missions.files import read_document

SCENARIO_FILE_VERSION: Final = 1
SCENARIO_DIR: Final = Path(__file__).resolve().parent

Num = Annotated[float, Strict()]
Range = tuple[Num, Num]

TurbulenceModelName = Literal[
    "dryden-mil-f-8785c",
    "dryden-mil-hdbk-1797",
    "von-karman-mil-f-8785c",
    "von-karman-mil-hdbk-1797",
    "kaimal-iec-61400-1",
]
PHASES = Literal["ground", "takeoff", "hover", "move", "cruise", "landing", "landed"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class MeanWind(_Strict):
    """Steady wind and its altitude profile."""

    speed_mps: Num = Field(default=0.0, ge=0.0, le=40.0, description="Speed at z_ref, m/s.")
    toward_deg: Num = Field(
        default=0.0, ge=-360.0, le=360.0, description="Air moves toward, deg from +x_W."
    )
    reference_height_m: Num = Field(default=10.0, gt=0.0, le=500.0, description="z_ref, m.")
    profile: Literal["uniform", "power", "log"] = "power"
    shear_exponent: Num = Field(default=1.0 / 7.0, ge=0.0, le=1.0, description="Power law.")
    roughness_length_m: Num = Field(default=0.03, gt=0.0, le=5.0, description="Log-law z0, m.")
    min_height_m: Num = Field(default=0.5, gt=0.0, le=50.0, description="Profile floor, m.")

    @model_validator(mode="after")
    def _z0_below_reference(self) -> MeanWind:
        if self.profile == "log" and self.roughness_length_m >= self.min_height_m:
            raise ValueError("roughness_length_m must be below min_height_m for the log profile")
        return self


class Turbulence(_Strict):
    """Continuous turbulence model and its intensity."""

    model: TurbulenceModelName = "dryden-mil-f-8785c"
    intensity: Literal["light", "moderate", "severe"] | None = None
    w20_kt: Num | None = Field(default=None, ge=0.0, le=100.0, description="Wind at 20 ft, kt.")
    turbine_class: Literal["A", "B", "C"] | None = None
    hub_speed_mps: Num | None = Field(default=None, gt=0.0, le=50.0)
    hub_height_m: Num | None = Field(default=None, gt=0.0, le=300.0)
    altitude_m: Num | None = Field(default=None, gt=0.0, le=1000.0)
    airspeed_mps: Num | None = Field(default=None, gt=0.0, le=100.0)
    rotational: bool = True

    @model_validator(mode="after")
    def _intensity_given(self) -> Turbulence:
        if self.model.startswith("kaimal"):
            if self.turbine_class is None:
                raise ValueError("turbine_class (A, B or C) is required for the Kaimal model")
            if self.intensity is not None or self.w20_kt is not None:
                raise ValueError("intensity/w20_kt apply to the MIL models, not to Kaimal")
        else:
            if (self.intensity is None) == (self.w20_kt is None):
                raise ValueError("give exactly one of intensity or w20_kt for a MIL model")
            if self.turbine_class is not None:
                raise ValueError("turbine_class applies to the Kaimal model only")
        return self


class GustSpec(_Strict):
    """One discrete 1-cosine gust."""

    amplitude_mps: Num = Field(gt=0.0, le=40.0, description="Peak speed V_m, m/s.")
    length_m: Num = Field(gt=0.0, le=2000.0, description="Gust length d_m, m.")
    azimuth_deg: Num = Field(default=0.0, ge=-360.0, le=360.0, description="Toward, deg from +x_W.")
    elevation_deg: Num = Field(default=0.0, ge=-90.0, le=90.0, description="Up, deg.")
    start_s: Num = Field(ge=0.0, le=36000.0, description="Start time, s (after after_phase).")
    after_phase: PHASES | None = None
    shape: Literal["full", "ramp"] = "full"


class RandomGusts(_Strict):
    """``count`` gusts with parameters drawn uniformly (seeded) from the ranges."""

    count: Annotated[int, Strict()] = Field(ge=0, le=1000)
    amplitude_mps: Range = (1.0, 3.0)
    length_m: Range = (10.0, 40.0)
    azimuth_deg: Range = (0.0, 360.0)
    elevation_deg: Range = (0.0, 0.0)
    start_s: Range = (0.0, 60.0)
    after_phase: PHASES | None = None
    shape: Literal["full", "ramp"] = "full"

    @model_validator(mode="after")
    def _ranges(self) -> RandomGusts:
        lims = {
            "amplitude_mps": (0.0, 40.0, False),
            "length_m": (0.0, 2000.0, False),
            "azimuth_deg": (-360.0, 360.0, True),
            "elevation_deg": (-90.0, 90.0, True),
            "start_s": (0.0, 36000.0, True),
        }
        for name, (lo, hi, lo_ok) in lims.items():
            a, b = getattr(self, name)
            if a > b:
                raise ValueError(f"{name}: low {format_value(a)} above high {format_value(b)}")
            if (a < lo or (a == lo and not lo_ok)) or b > hi:
                raise ValueError(f"{name}: range must lie within ({lo:g}, {hi:g}]")
        return self


SensorName = Literal["gyro", "accel", "baro", "mag", "gps", "esc"]
SENSOR_NAMES: Final = ("gyro", "accel", "baro", "mag", "gps", "esc")
FaultKind = Literal["dropout", "frozen", "bias_step"]
Bool = Annotated[bool, Strict()]

# the key that carries a bias step's magnitude, by sensor (unit in the key name)
BIAS_KEY: Final[dict[str, str]] = {
    "gyro": "bias_radps",
    "accel": "bias_mps2",
    "baro": "bias_m",
    "mag": "bias_uT",
    "gps": "bias_m",
    "esc": "bias_radps",
}
_BIAS_KEYS: Final = ("bias_radps", "bias_mps2", "bias_m", "bias_uT")


class SensorSwitches(_Strict):
    """Which sensors deliver samples (all on by default)."""

    gyro: Bool = True
    accel: Bool = True
    baro: Bool = True
    mag: Bool = True
    gps: Bool = True
    esc: Bool = True


class SensorFaultSpec(_Strict):
    """One timed sensor fault, active for flight time ``start_s <= t < end``.

    ``dropout``: the sensor delivers no samples (the IMU and ESC hold their last output and
    flag it); ``frozen``: the last sample repeats; ``bias_step``: a constant offset added to
    every axis, given in the sensor's unit by the key :data:`BIAS_KEY` names (``bias_m`` for
    gps and baro, ``bias_uT`` for mag, ``bias_radps`` for gyro and esc, ``bias_mps2`` for
    accel). Give exactly one of ``duration_s`` and ``end_s``.
    """

    sensor: SensorName
    kind: FaultKind
    start_s: Num = Field(ge=0.0, le=36000.0, description="Start, flight time s.")
    duration_s: Num | None = Field(default=None, gt=0.0, le=36000.0, description="Length, s.")
    end_s: Num | None = Field(default=None, gt=0.0, le=72000.0, description="End, flight s.")
    bias_radps: Num | None = Field(default=None, ge=-35.0, le=35.0, description="rad/s.")
    bias_mps2: Num | None = Field(default=None, ge=-240.0, le=240.0, description="m/s^2.")
    bias_m: Num | None = Field(default=None, ge=-1000.0, le=1000.0, description="m.")
    bias_uT: Num | None = Field(default=None, ge=-1000.0, le=1000.0, description="uT.")

    @model_validator(mode="after")
    def _window_and_magnitude(self) -> SensorFaultSpec:
        if (self.duration_s is None) == (self.end_s is None):
            raise ValueError("give exactly one of duration_s or end_s")
        if self.end_s is not None and self.end_s <= self.start_s:
            raise ValueError(
                f"end_s {format_value(self.end_s)} must be after start_s "
                f"{format_value(self.start_s)}"
            )
        given = [k for k in _BIAS_KEYS if getattr(self, k) is not None]
        if self.kind != "bias_step":
            if given:
                raise ValueError(f"{given[0]} applies to a bias_step fault only, not {self.kind}")
            return self
        key = BIAS_KEY[self.sensor]
        wrong = [k for k in given if k != key]
        if wrong:
            raise ValueError(f"a bias_step of {self.sensor} takes {key}, not {wrong[0]}")
        value = getattr(self, key)
        if value is None:
            raise ValueError(f"a bias_step of {self.sensor} needs its magnitude {key}")
        if value == 0.0:
            raise ValueError(f"{key} of a bias_step must be nonzero")
        return self

    @property
    def end_time_s(self) -> float:
        """End of the fault, flight time s."""
        return self.end_s if self.end_s is not None else self.start_s + (self.duration_s or 0.0)

    @property
    def magnitude(self) -> float:
        """The bias step in the sensor's unit (0 for dropout and frozen)."""
        if self.kind != "bias_step":
            return 0.0
        value = getattr(self, BIAS_KEY[self.sensor])
        return float(value)


class SensorSection(_Strict):
    """The ``sensors`` block: switches, GPS mode and faults (see module docstring)."""

    enabled: SensorSwitches = SensorSwitches()
    gps_mode: Literal["rtk", "standard"] = "rtk"
    faults: tuple[SensorFaultSpec, ...] = Field(default=(), max_length=100)

    @model_validator(mode="after")
    def _no_overlap(self) -> SensorSection:
        for i, a in enumerate(self.faults):
            for j in range(i):
                b = self.faults[j]
                if a.sensor == b.sensor and a.start_s < b.end_time_s and b.start_s < a.end_time_s:
                    raise ValueError(
                        f"faults[{i}] overlaps faults[{j}] on sensor {a.sensor} "
                        "(one fault per sensor at a time)"
                    )
        return self


class WindScenario(_Strict):
    """A versioned wind scenario (see module docstring)."""

    version: Literal[1] = 1
    name: str = Field(min_length=1, max_length=100)
    description: str = ""
    mean: MeanWind = MeanWind()
    turbulence: Turbulence | None = None
    gusts: tuple[GustSpec, ...] = ()
    random_gusts: RandomGusts | None = None
    sensors: SensorSection | None = None

    @model_serializer(mode="wrap")
    def _dump_without_absent_sensors(self, handler: SerializerFunctionWrapHandler) -> Any:
        # a scenario without a sensors block dumps (and hashes) exactly as before the block
        # existed, so version-1 recordings keep pointing at the same content
        out = handler(self)
        if self.sensors is None and isinstance(out, dict):
            out.pop("sensors", None)
        return out

    def content_sha256(self) -> str:
        """Hash of the validated content (what a recording's metadata points back to)."""
        text = json.dumps(self.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


def _path(loc: Sequence[int | str]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _from_validation_error(exc: ValidationError, source: str) -> MissionError:
    err = exc.errors(include_url=False)[0]
    loc = [p for p in err["loc"] if not (isinstance(p, str) and p.startswith("function-"))]
    path = _path(loc) or None
    typ = err["type"]
    ctx: Mapping[str, Any] = err.get("ctx") or {}
    bounds = {
        "greater_than": (">", "gt"),
        "greater_than_equal": (">=", "ge"),
        "less_than": ("<", "lt"),
        "less_than_equal": ("<=", "le"),
    }
    if typ == "missing":
        return MissionError("missing (required)", source=source, field=path)
    if typ == "extra_forbidden":
        if tuple(loc[:2]) == ("sensors", "enabled"):
            return MissionError(
                f"unknown sensor (known: {', '.join(SENSOR_NAMES)})", source=source, field=path
            )
        return MissionError("unknown field", source=source, field=path)
    value = err.get("input")
    if typ in bounds:
        op, key = bounds[typ]
        reason = f"must be {op} {format_value(ctx[key])}"
    elif typ in ("float_type", "float_parsing", "finite_number"):
        reason = "must be a finite number"
    elif typ == "literal_error":
        reason = f"must be {ctx['expected']}"
    elif typ == "value_error":
        reason = str(ctx.get("error", err["msg"]))
        return MissionError(reason, source=source, field=path)
    else:
        msg = str(err.get("msg", "is invalid"))
        reason = msg[:1].lower() + msg[1:]
    return MissionError(reason, source=source, field=path, value=value)


def parse_scenario(data: object, source: str = "<scenario>") -> WindScenario:
    """Validate decoded scenario data; raises a one-line :class:`MissionError`."""
    if not isinstance(data, dict):
        raise MissionError("scenario must be a mapping of field names to values", source=source)
    if "version" not in data:
        raise MissionError(
            f"missing (required; this twin reads version {SCENARIO_FILE_VERSION})",
            source=source,
            field="version",
        )
    v = data["version"]
    if isinstance(v, bool) or v != SCENARIO_FILE_VERSION:
        raise MissionError(
            f"is not a supported scenario file version (expected {SCENARIO_FILE_VERSION})",
            source=source,
            field="version",
            value=v,
        )
    try:
        return WindScenario.model_validate(data)
    except ValidationError as exc:
        raise _from_validation_error(exc, source) from None


def scenario_names() -> list[str]:
    """Names of the scenarios shipped in ``missions/scenarios/``."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def load_scenario(name_or_path: str | Path) -> WindScenario:
    """Load a scenario by name (``light``) or by file path (``.json``/``.yaml``)."""
    text = str(name_or_path)
    p = Path(text)
    if p.suffix.lower() not in (".json", ".yaml", ".yml"):
        cand = SCENARIO_DIR / f"{text}.yaml"
        if not cand.exists():
            raise MissionError(
                f"is neither a scenario file nor a known scenario "
                f"(known: {', '.join(scenario_names())})",
                field="wind",
                value=text,
            )
        p = cand
    return parse_scenario(read_document(p), str(name_or_path))
