"""``twin diagnose``: locate, explain and model the mismatch between a recording and the twin.

``twin diagnose RECORDING [--airframe A|FILE] [--window T0:T1] [--heldout FILE[@T0:T1] ...]
[--out DIR] [--json]`` reads a native recording, a CSV-contract file (+ sidecar), a PX4 ULog
or an ArduPilot / MAVLink log, diagnoses it against the nominal airframe and writes
``diagnosis.json``,
``correction.json`` (an airframe file the twin can fly) and ``report.html`` into DIR.
For twin recordings that carry their mission, the mission is re-flown with the same wind
scenario and seed with the nominal and the corrected airframe.

``twin diagnose --proof [--json]`` runs the concealed-effect proof suite
(:mod:`sim.diagnosis.proof`).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from server.cli.output import bad_input, finish, human_console

if TYPE_CHECKING:
    from sim.effects.override import AirframeSpec

LOG_SUFFIXES = (".ulg", ".bin", ".log", ".tlog")
BUILTIN_AIRFRAMES = ("white", "blue", "delta")
AIRFRAME_SUFFIXES = ("", ".yaml", ".yml", ".json")
MIN_AIRBORNE_S = 4.0  # less airborne time than this cannot be split into folds
LAG_RESOLVE_FACTOR = 2.0  # a first-order lag below ~2 / actuator rate is not resolvable
WINDOW_HELP = "T0:T1 (seconds of the recording's t_s)"


def register(sub: Any) -> argparse.ArgumentParser:
    """Add ``diagnose`` to the ``twin`` sub-parsers; its parser."""
    dg = sub.add_parser("diagnose", help="locate, explain and model a recording's mismatch")
    dg.add_argument("recording", nargs="?", default=None, help=".csv | .ulg | .bin | .tlog")
    dg.add_argument("--airframe", default=None, help="white | blue | airframe file (default: "
                    "the recording's airframe)")  # fmt: skip
    dg.add_argument("--heldout", nargs="*", default=[], help="held-out recordings, each FILE "
                    "or FILE@T0:T1 (a window; the main file again works)")  # fmt: skip
    dg.add_argument("--window", default=None, help="fit only T0:T1 (s of the recording's t_s)")
    dg.add_argument("--out", default=None, help="output directory (default out/diagnose-<name>)")
    dg.add_argument("--json", action="store_true", help="last stdout line is the JSON result")
    dg.add_argument("--proof", action="store_true", help="run the concealed-effect proof suite")
    dg.add_argument("--no-resim", action="store_true", help="do not re-fly twin recordings")
    return dg


def command(args: argparse.Namespace) -> int:
    """Check the input (one line and exit 2 if bad), diagnose (or run the proof suite)."""
    from sim.recording import RecordingFormatError

    if args.proof:
        out = run_proof_command(quiet=args.json)
    else:
        if args.recording is None:
            bad_input("field 'recording': missing (give a recording file or --proof)")
        try:
            held = [split_heldout(h)[0] for h in args.heldout]
            window = parse_window(args.window) if args.window else None
        except ValueError as e:
            bad_input(str(e))
        for p, what in [(args.recording, "recording"), *((h, "heldout") for h in held)]:
            if not Path(p).exists():
                bad_input(f"field {what!r}: value {str(p)!r} does not exist")
        try:
            out = run_diagnose(
                Path(args.recording), args.airframe, list(args.heldout),
                Path(args.out) if args.out else None, quiet=args.json, resim=not args.no_resim,
                window=window,
            )  # fmt: skip
        except (RecordingFormatError, ValueError) as e:
            bad_input(str(e).splitlines()[0])
    # the rows (one per effect or proof case) last, after the scalars
    rows = {"rows": out["rows"]} if "rows" in out else {}
    return finish({k: v for k, v in out.items() if k != "rows"} | rows, args.json)


def parse_window(text: str, field: str = "window") -> tuple[float, float]:
    """``"T0:T1"`` -> (T0, T1) in s; one line naming ``field`` when malformed."""
    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        t0 = float(parts[0]) if parts[0].strip() else float("-inf")
        t1 = float(parts[1]) if parts[1].strip() else float("inf")
    except ValueError:
        raise ValueError(f"field {field!r}: value {text!r} is not {WINDOW_HELP}") from None
    if not t1 > t0:
        raise ValueError(f"field {field!r}: value {text!r}: T1 must be after T0")
    return t0, t1


def split_heldout(arg: str) -> tuple[Path, tuple[float, float] | None]:
    """``FILE`` or ``FILE@T0:T1`` -> (path, window or None)."""
    if "@" in arg:
        path, win = arg.rsplit("@", 1)
        if ":" in win:
            return Path(path), parse_window(win, "heldout")
    return Path(arg), None


def apply_window(rec: Any, window: tuple[float, float] | None, field: str = "window") -> Any:
    """The samples of ``rec`` with T0 <= t_s <= T1, labelled ``source@T0:T1``."""
    if window is None:
        return rec
    from sim.recording import Recording

    t0, t1 = window
    t = rec.t_s
    part = rec.slice_time(t0, t1)
    if part.n_samples < 50:
        raise ValueError(
            f"field {field!r}: window {t0:g}:{t1:g} s holds {part.n_samples} samples of "
            f"{rec.source} (its t_s spans {t[0]:.3f} .. {t[-1]:.3f} s); need at least 50"
        )
    return Recording(part.meta, part.columns, f"{rec.source}@{t0:g}:{t1:g}")


def resolve_airframe(recording: Path, airframe: str | None) -> str:
    """The airframe name or file to diagnose against, checked before the (slow) import:
    ``--airframe`` as given; else the sidecar's ``airframe`` name, resolved to a built-in
    airframe or to an airframe file next to the recording (NAME, NAME.yaml/.yml/.json)."""
    hint = f"write one with: twin airframe-from-log {recording} --out FILE"
    if airframe is not None:
        return airframe
    if recording.suffix.lower() in LOG_SUFFIXES:
        raise ValueError(
            f"field 'airframe': a {recording.suffix} flight log names no airframe the twin "
            f"knows; pass --airframe FILE ({hint})"
        )
    from sim.recording import MAGIC, sidecar_path

    meta_text = None
    side = sidecar_path(recording)
    with recording.open(encoding="utf-8-sig", errors="replace") as fh:
        first = fh.readline()
    if first.startswith(MAGIC.rstrip()):  # a native recording: metadata on its first line
        meta_text = first[len(MAGIC.rstrip()) :]
    elif side.exists():
        meta_text = side.read_text(encoding="utf-8-sig")
    try:
        meta = json.loads(meta_text) if meta_text else {}
    except json.JSONDecodeError:
        meta = {}  # the import names the bad metadata
    name = str(meta.get("airframe") if isinstance(meta, dict) else None)
    if name in BUILTIN_AIRFRAMES:
        return name
    for suf in AIRFRAME_SUFFIXES:
        cand = recording.parent / f"{name}{suf}"
        if cand.is_file():
            return str(cand)
    raise ValueError(
        f"field 'airframe': value {name!r} (from the recording) is not a built-in airframe "
        f"and no file {name}[.yaml|.json] is next to the recording; pass --airframe FILE "
        f"({hint})"
    )


def input_notes(rec: Any) -> list[str]:
    """Lines about what the import did and what the log can resolve: dropped ground samples,
    repaired inputs, actuator rate."""
    from sim.diagnosis.locate import airborne_mask

    ex = rec.meta.get("extra") or {}
    notes = list(ex.get("import_warnings") or [])
    _, _, g = airborne_mask(rec)
    notes.append(g["message"])
    rate = ex.get("actuator_rate_hz")
    if isinstance(rate, int | float) and rate > 0:
        tau = LAG_RESOLVE_FACTOR / float(rate)
        notes.append(f"actuator outputs logged at {rate:.3g} Hz: a motor lag or latency below "
                     f"~{tau:.2g} s (2/rate) cannot be resolved")  # fmt: skip
    return notes


def check_airborne(rec: Any) -> None:
    """Refuse a recording with less than MIN_AIRBORNE_S of airborne samples."""
    import numpy as np

    from sim.diagnosis.locate import airborne_mask

    air, _, g = airborne_mask(rec)
    dt = float(np.median(np.diff(rec.t_s)))
    if air.sum() * dt < MIN_AIRBORNE_S:
        raise ValueError(
            f"field 'recording': {rec.source} has {air.sum() * dt:.1f} s airborne "
            f"({g['message']}); the diagnosis needs at least {MIN_AIRBORNE_S:g} s of flight"
        )


def correction_spec(model_spec: AirframeSpec, result: dict[str, Any]) -> AirframeSpec:
    """The airframe file that adds the fitted effects to ``model_spec``."""
    eff = {k: dict(v) for k, v in model_spec.effects.items()}
    for k, v in result["correction"]["effects"].items():
        cur = eff.setdefault(k, {})
        for n, x in v.items():
            cur[n] = cur.get(n, 0.0) + x
    rec = {k: dict(v) for k, v in model_spec.recording.items()}
    rec.update(result["correction"]["recording"])
    d = model_spec.to_dict("correction")
    d.update({"name": f"{model_spec.name}-corrected", "effects": eff, "recording": rec})
    from sim.effects.override import parse_airframe

    return parse_airframe(d, "<correction>")


def resimulate(rec: Any, nominal: AirframeSpec, corrected: AirframeSpec) -> dict[str, Any] | None:
    """Re-fly a twin recording's mission (same wind scenario and seed) with both airframes;
    RMS horizontal/3-D position difference to the recording."""
    meta = rec.meta
    mission = (meta.get("mission") or {}).get("content")
    if mission is None or meta.get("seed") is None:
        return None
    import numpy as np

    from missions.scenarios import load_scenario
    from missions.schema import parse_mission
    from sim.effects.fly import fly_spec
    from sim.effects.override import AirframeSpec

    m = parse_mission(mission)
    wind = None
    if meta.get("wind_scenario") not in (None, "calm", "constant"):
        wind = load_scenario(meta["wind_scenario"])
    seed = int(meta["seed"])
    # the recording's own sensor effects are not re-flown: compare true trajectories
    nom = fly_spec(m, AirframeSpec(nominal.name, nominal.base, nominal.params, nominal.effects),
                   seed=seed, wind=wind, sensors="truth")  # fmt: skip
    cor_spec = AirframeSpec(
        corrected.name,
        corrected.base,
        corrected.params,
        corrected.effects,
        {k: v for k, v in corrected.recording.items() if k == "steady_wind"},
    )
    cor = fly_spec(m, cor_spec, seed=seed, wind=wind, sensors="truth")
    p_rec = rec.vec("p_W_m")
    n = min(len(p_rec), nom.recording.n_samples, cor.recording.n_samples)
    e_nom = np.linalg.norm(nom.recording.vec("p_W_m")[:n] - p_rec[:n], axis=1)
    e_cor = np.linalg.norm(cor.recording.vec("p_W_m")[:n] - p_rec[:n], axis=1)
    return {
        "t_s": rec.t_s[:n],
        "rec_xy": p_rec[:n, :2],
        "nom_xy": nom.recording.vec("p_W_m")[:n, :2],
        "cor_xy": cor.recording.vec("p_W_m")[:n, :2],
        "position_rms_nominal_m": float(np.sqrt(np.mean(e_nom**2))),
        "position_rms_corrected_m": float(np.sqrt(np.mean(e_cor**2))),
    }


def heldout_table(r: dict[str, Any]) -> Any:
    """Rich table: per held-out data set (the in-sample folds, then each --heldout file) and
    body axis, RMS before -> after in m/s^2 (force axes: specific force) or rad/s^2 (moment
    axes: angular acceleration), and NRMSE before -> after."""
    from rich.table import Table

    from sim.diagnosis.locate import AXES

    tab = Table("held-out data", "axis", "RMS before -> after", "NRMSE before -> after",
                title="Held-out residual (0.25 s low-pass): m/s^2 specific force, "
                "rad/s^2 angular acceleration")  # fmt: skip
    h = r["heldout"]
    rows = [("folds of " + Path(r["source"]).name, h["folds"]["rms_before"],
             h["folds"]["rms_after"], r["nrmse_before"], r["nrmse_after"])]  # fmt: skip
    for f in h["files"]:
        rows.append((Path(f["source"]).name, f["rms_before"], f["rms_after"],
                     dict(zip(AXES, f["nrmse_before"], strict=True)),
                     dict(zip(AXES, f["nrmse_after"], strict=True))))  # fmt: skip
    for name, rb, ra, nb, na in rows:
        for i, a in enumerate(AXES):
            unit = "m/s^2" if i < 3 else "rad/s^2"
            tab.add_row(name if i == 0 else "", a, f"{rb[a]:.3g} -> {ra[a]:.3g} {unit}",
                        f"{nb[a]:.3f} -> {na[a]:.3f}")  # fmt: skip
    return tab


def run_diagnose(
    recording: Path,
    airframe: str | None,
    heldout: list[Path] | list[str],
    out_dir: Path | None,
    quiet: bool,
    resim: bool = True,
    window: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """The command (see module docstring). ``heldout``: paths, or ``FILE@T0:T1`` strings
    (a window of a file, possibly the main recording itself); ``window``: the part of the
    main recording to fit. Raises ValueError subclasses on bad input."""
    from sim.diagnosis.diagnose import diagnose
    from sim.diagnosis.report import write_report
    from sim.effects.override import save_airframe
    from sim.importers import load_any

    console = human_console(quiet)
    t0 = time.perf_counter()
    from sim.diagnosis.models import load_model

    name = resolve_airframe(recording, airframe)  # before the import: fail fast
    model, spec = load_model(name)
    held_args = [split_heldout(str(h)) for h in heldout]
    rec = apply_window(load_any(recording), window)
    check_airborne(rec)
    if model.n_rotors != rec.n_rotors:
        raise ValueError(
            f"field 'airframe': {model.name!r} has {model.n_rotors} rotors, the recording "
            f"{rec.n_rotors}"
        )
    held = []
    for hp, hw in held_args:
        h = apply_window(load_any(hp), hw, "heldout")
        check_airborne(h)
        held.append(h)
    notes = input_notes(rec)
    D = diagnose(rec, model, held)
    r = D.result
    t1 = time.perf_counter()
    r["diagnose_wall_s"] = t1 - t0
    r["input_notes"] = notes
    if window is not None:
        r["window_s"] = list(window)
    out = out_dir or Path("out") / f"diagnose-{Path(recording).stem}"
    out.mkdir(parents=True, exist_ok=True)
    rs = None
    if spec is not None:
        corr = correction_spec(spec, r)
        save_airframe(corr, out / "correction.json", kind="correction")
        rs = resimulate(rec, spec, corr) if (resim and D.ids) else None
    else:
        fitted = {f["effect"]: f["parameters"] for f in r["findings"]}
        (out / "correction.json").write_text(
            json.dumps(model.correction_dict(fitted), indent=2, default=float) + "\n"  # type: ignore[attr-defined]
        )
    if rs is not None:
        r["resimulation"] = {k: v for k, v in rs.items() if k.startswith("position")}
    report = write_report(D, out, rs)
    r["report"] = str(report)
    r["correction_file"] = str(out / "correction.json")
    (out / "diagnosis.json").write_text(json.dumps(r, indent=1, default=float))
    from rich.table import Table

    console.print(f"[bold]{Path(recording).name}[/] against [bold]{model.name}[/]: "
                  f"{r['samples_used']} samples, {r['diagnose_wall_s']:.1f} s")  # fmt: skip
    for s in notes:
        console.print("  [dim]input:[/] " + s)
    for s in r["statements"]:
        console.print("  " + s)
    tab = Table("effect", "axes", "parameters (95 % CI)", "var. expl.")
    for f in r["findings"]:
        tab.add_row(f["effect"], ", ".join(f["axes"]), "; ".join(
            f"{k} = {v:.4g} [{f['ci95'][k][0]:.4g}, {f['ci95'][k][1]:.4g}]"
            for k, v in f["parameters"].items()), f"{f['variance_explained']:.2f}")  # fmt: skip
    console.print(tab)
    for u in r["unexplained"]:
        console.print("  [yellow]" + u["statement"] + "[/]")
    from sim.diagnosis.verdict import verdict_lines

    for line in verdict_lines(r):
        console.print("  " + line)
    for s in r["separability"]:
        console.print(f"  [yellow]not separable[/]: {s['effect']} vs {s['confused_with']}"
                      f" (R^2 {s['r2']}); would separate: {s['manoeuvre']}")  # fmt: skip
    console.print(heldout_table(r))
    console.print(f"  summary: {r['summary']}")
    if rs is not None:
        console.print(f"  re-flown: position RMS vs recording {rs['position_rms_nominal_m']:.3f} m "
                      f"(nominal) -> {rs['position_rms_corrected_m']:.3f} m (corrected)")  # fmt: skip  # noqa: E501
    console.print(f"  report: {report}")
    return r


def run_proof_command(quiet: bool) -> dict[str, Any]:
    """``twin diagnose --proof``: print the table, return the summary."""
    from sim.diagnosis.proof import run_proof

    console = human_console(quiet)
    t0 = time.perf_counter()

    def show(row: dict[str, Any]) -> None:
        mark = "ok " if row["ok"] else "BAD"
        fit = ""
        if row["fitted"]:
            fit = ", ".join(f"{k}={v:.4g}" for k, v in row["fitted"].items() if abs(v) > 0 or True)
        red = "" if row["nrmse_reduction"] is None else f"{100 * row['nrmse_reduction']:.0f}%"
        console.print(f"{mark} {row['case']:<72} -> {row['named'] or '-':<26} {red:>5} {fit}"
                      + (f"  unexplained: {', '.join(row['unexplained_axes'])}"
                         if row["unexplained_axes"] else ""))  # fmt: skip

    s = run_proof(progress=show, timer=time.perf_counter)
    s["wall_s"] = time.perf_counter() - t0
    console.print(
        f"concealed cases {s['cases']}: top-1 {100 * s['top1_accuracy']:.0f} %, median held-out "
        f"NRMSE reduction {100 * s['median_nrmse_reduction']:.0f} %, truth inside 95 % CI "
        f"{100 * s['truth_in_ci95_fraction']:.0f} %; clean cases {s['clean_cases']}: false "
        f"positives {100 * s['clean_false_positive_rate']:.0f} %; outside the catalogue "
        f"{s['unexplained_correct']}/{s['unexplained_cases']} reported unexplained; "
        f"{s['wall_s']:.0f} s"
    )
    return s
