"""Command line: ``bistable-gripper <command>`` (see docs/design.md, "Command line").

Lengths in mm, pressures in kPa, volumes in mm^3 on the command line and in JSON.
Exit codes: 0 done; 2 bad input (one line on stderr naming the value and the valid
choices, nothing written); 3 the simulation diverged or broke an invariant.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bistable_gripper import params
from bistable_gripper.exceptions import (
    BistableGripperError,
    ConfigError,
    DivergenceError,
    InvalidNameError,
)
from bistable_gripper.interfaces.parser import Parser
from bistable_gripper.interfaces.paths import check_output_path
from bistable_gripper.physics.chamber import CHAMBER_NAMES
from bistable_gripper.physics.materials import BLOCK_NAMES, MATERIALS

__all__ = ["main"]




def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def _out_path(flag: str, value: str | None, suffixes: Sequence[str]) -> Path | None:
    """Checks an output path before any work: suffix, existing writable folder."""
    if value is None:
        return None
    return check_output_path(flag, value, suffixes)


def _plot_path(value: str | None) -> Path | None:
    """Checks a --plot path before any work: .png, existing writable folder."""
    return _out_path("--plot", value, (".png",))


def _record_dir(value: str | None) -> Path | None:
    """Checks --record-dir before any work: an existing folder that takes new files."""
    if value is None:
        return None
    from bistable_gripper.interfaces.recording import check_record_dir

    return check_record_dir(value, "--record-dir")


def _record_fps(value: float | None, recording: bool) -> float:
    """Checks --record-fps: pose frames per simulated second, only with a recording."""
    from bistable_gripper.interfaces.recording import DEFAULT_FPS, MAX_FPS

    if value is None:
        return DEFAULT_FPS
    if not recording:
        raise ConfigError(f"--record-fps {value:g} goes with --record (trial) or "
                          "--record-dir (suite)")
    if not math.isfinite(value) or not 0 < value <= MAX_FPS:
        raise ConfigError(f"--record-fps {value!r} must be a finite number in "
                          f"(0, {MAX_FPS:g}] [1/s]")
    return value


def _write_atomic(path: Path, text: str) -> None:
    """Writes ``text`` to a temporary name beside ``path``, then renames it."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _positive(flag: str, value: float | None, unit: str = "") -> float | None:
    if value is None:
        return None
    if not math.isfinite(value) or value <= 0:
        raise ConfigError(f"{flag} {value!r} must be a finite number > 0{unit}")
    return value


def _downsample(x: np.ndarray, y: np.ndarray, step: float) -> tuple[list[float], list[float]]:
    """Keeps one sample per ``step`` of x (plus the last), for compact JSON traces."""
    keep = [0]
    for i in range(1, len(x)):
        if abs(x[i] - x[keep[-1]]) >= step:
            keep.append(i)
    if keep[-1] != len(x) - 1:
        keep.append(len(x) - 1)
    return [float(x[i]) for i in keep], [float(y[i]) for i in keep]


def _r(v: float | None, nd: int = 6) -> float | None:
    return None if v is None else round(float(v), nd)


_LAWS = ("derived", "template")


def _law_name(value: str) -> str:
    if value not in _LAWS:
        raise InvalidNameError("law", value, _LAWS)
    return value


def _design_variant(args: argparse.Namespace, law_name: str) -> dict[str, Any]:
    """``--wall-mm``, ``--membrane-mm`` and ``--edge`` as derived-law keywords (refused for
    the template)."""
    from bistable_gripper.physics.axisym import EDGES

    if args.edge not in EDGES:
        raise InvalidNameError("edge", args.edge, EDGES)
    if args.wall_mm is not None:
        _positive("--wall-mm", args.wall_mm, " [mm]")
    if args.membrane_mm is not None:
        _positive("--membrane-mm", args.membrane_mm, " [mm]")
    if law_name != "derived" and (args.wall_mm is not None or args.membrane_mm is not None
                                  or args.edge != "wall"):
        raise ConfigError("--wall-mm, --membrane-mm and --edge apply to --law derived only "
                          "(the template's shape is fixed)")
    return {"wall_m": None if args.wall_mm is None else args.wall_mm * 1e-3,
            "membrane_m": None if args.membrane_mm is None else args.membrane_mm * 1e-3,
            "edge": args.edge}


def _variant_json(geo: dict[str, Any]) -> dict[str, Any]:
    from bistable_gripper import params

    wall = params.WALL_THICKNESS if geo["wall_m"] is None else geo["wall_m"]
    membrane = wall if geo["membrane_m"] is None else geo["membrane_m"]
    return {"wall_mm": wall * 1e3, "membrane_mm": membrane * 1e3, "edge": geo["edge"]}


def _variant_title(law_name: str, geo: dict[str, Any]) -> str:
    """A plot title's law, with the derived law's wall and edge."""
    if law_name != "derived":
        return f"{law_name} law"
    v = _variant_json(geo)
    membrane = "" if geo["membrane_m"] is None else f", membrane {v['membrane_mm']:g} mm"
    return f"{law_name} law, wall {v['wall_mm']:g} mm{membrane}, edge {geo['edge']}"


def cmd_pv_curve(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.physics.chamber import make_law
    from bistable_gripper.physics.materials import get_material
    from bistable_gripper.physics.pvcurve import PVLaw, pv_curve

    plot = _plot_path(args.plot)
    tilt = args.tilt_deg
    law_name = _law_name(args.law)
    geo = _design_variant(args, law_name)
    law: PVLaw = make_law(args.chamber, args.material, tilt)  # validates all three
    if law_name == "derived":
        from bistable_gripper.physics.tables import chamber_profile, derived_curve

        chamber_profile(args.chamber, tilt, **geo)  # the geometry fits, before any solve
        curve = derived_curve(args.chamber, args.material, tilt, cache=not args.no_cache,
                              **geo).curve
    else:
        curve = pv_curve(law)
    ev = [float(v) for v in curve.volume_m3 * 1e9]
    ep = [float(v) for v in curve.pressure_pa / 1e3]
    out = {
        "chamber": args.chamber,
        "law": law_name,
        **_variant_json(geo),
        "tilt_deg": tilt,
        "material": args.material,
        "c10_kpa": get_material(args.material).c10_pa / 1e3,
        "peak_pressure_kpa": _r(curve.peak_pressure_pa and curve.peak_pressure_pa / 1e3),
        "valley_pressure_kpa": _r(curve.valley_pressure_pa and curve.valley_pressure_pa / 1e3),
        "negative_pressure": curve.negative_pressure,
        "enclosed_area_mj": curve.enclosed_area_j * 1e3,
        "limit_points": curve.limit_points,
        "bistable": curve.bistable,
        "snap_jumps": [{"volume_mm3": j.volume_m3 * 1e9,
                        "from_pressure_kpa": j.pressure_from_pa / 1e3,
                        "to_pressure_kpa": j.pressure_to_pa / 1e3,
                        "energy_released_mj": j.energy_released_j * 1e3} for j in curve.jumps],
        "equilibrium": {"volume_mm3": [*ev[::4], ev[-1]], "pressure_kpa": [*ep[::4], ep[-1]]},
        "snap": {"volume_mm3": [float(v) for v in curve.snap_volume_m3[::4] * 1e9],
                 "pressure_kpa": [float(v) for v in curve.snap_pressure_pa[::4] / 1e3]},
    }
    if plot is not None:
        from bistable_gripper.interfaces.plots import plot_pv_curve

        plot_pv_curve(curve, f"{args.chamber} chamber, {args.material}, tilt {tilt:g}°, "
                      f"{_variant_title(law_name, geo)}", plot)
    return out


def cmd_design(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.physics.design import design_study
    from bistable_gripper.physics.materials import get_material

    plot = _plot_path(args.plot)
    if args.chamber not in CHAMBER_NAMES:
        raise InvalidNameError("chamber", args.chamber, CHAMBER_NAMES)
    law_name = _law_name(args.law)
    geo = _design_variant(args, law_name)
    for m in args.materials:
        get_material(m)
    from bistable_gripper.physics.tables import chamber_profile

    for t in args.tilts_deg:  # every tilt checked (range, fit) before any solve
        chamber_profile(args.chamber, t, **geo)
    t0 = time.perf_counter()
    rows = design_study(args.chamber, args.tilts_deg, args.materials, law=law_name,
                        cache=not args.no_cache, **geo)
    wall = time.perf_counter() - t0
    out_rows = [{
        "tilt_deg": r.tilt_deg, "material": r.material,
        "onset_pressure_kpa": _r(r.onset_pressure_pa and r.onset_pressure_pa / 1e3),
        "valley_pressure_kpa": _r(r.valley_pressure_pa and r.valley_pressure_pa / 1e3),
        "negative_pressure": r.negative_pressure,
        "enclosed_area_mj": r.enclosed_area_j * 1e3, "limit_points": r.limit_points,
        "travel_mm": r.travel_m * 1e3, "solver_seconds": r.seconds,
        "from_cache": r.from_cache} for r in rows]
    if not args.json:
        print(f"{'tilt':>5s} {'material':15s} {'onset kPa':>9s} {'valley kPa':>10s} "
              f"{'p<0':>4s} {'area mJ':>8s} {'limits':>6s} {'travel mm':>9s} {'solve s':>7s}")
        for o in out_rows:
            on, va = o["onset_pressure_kpa"], o["valley_pressure_kpa"]
            print(f"{o['tilt_deg']:5g} {o['material']:15s} "
                  f"{'-' if on is None else f'{on:.3f}':>9s} "
                  f"{'-' if va is None else f'{va:.3f}':>10s} "
                  f"{'yes' if o['negative_pressure'] else 'no':>4s} "
                  f"{o['enclosed_area_mj']:8.4f} {o['limit_points']:6d} "
                  f"{o['travel_mm']:9.2f} {o['solver_seconds']:7.2f}"
                  + (" (cache)" if o["from_cache"] else ""))
    if plot is not None:
        from bistable_gripper.interfaces.plots import plot_design

        plot_design(rows, f"{args.chamber} chamber, {_variant_title(law_name, geo)}", plot)
    return {"chamber": args.chamber, "law": law_name, **_variant_json(geo),
            "wall_time_s": wall, "rows": out_rows}


def cmd_bench_chamber(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.task.syringe_bench import BenchConfig, run_bench

    block = None if args.block == "none" else args.block
    if block is not None and block not in BLOCK_NAMES:
        raise InvalidNameError("block", args.block, (*BLOCK_NAMES, "none"))
    for flag, value in (("--gap-mm", args.gap_mm), ("--flow-mm3-per-s", args.flow_mm3_per_s),
                        ("--volume-mm3", args.volume_mm3)):
        if not math.isfinite(value) or value <= 0:
            raise ConfigError(f"{flag} {value!r} must be a finite number > 0")
    plot = _plot_path(args.plot)
    t0 = time.perf_counter()
    law = _law_name(args.law)
    cfg = BenchConfig(block=block, gap_m=args.gap_mm * 1e-3,
                      flow_m3_s=args.flow_mm3_per_s * 1e-9, volume_m3=args.volume_mm3 * 1e-9,
                      law=law)
    res = run_bench(cfg)
    wall = time.perf_counter() - t0
    vol, pres = _downsample(res.injected_m3 * 1e9, res.pressure_pa / 1e3, 5.0)
    e1, e2 = res.phase_end_volume_m3
    out = {
        "block": args.block,
        "law": law,
        "gap_mm": args.gap_mm,
        "flow_mm3_per_s": args.flow_mm3_per_s,
        "volume_mm3": vol,
        "pressure_kpa": pres,
        "phase_end_volume_mm3": [_r(e1 and e1 * 1e9, 3), _r(e2 and e2 * 1e9, 3)],
        "pressure_at_3500_mm3_kpa": res.pressure_at_reading_pa / 1e3,
        "block_stiffness_n_per_m": res.block_stiffness_n_per_m,
        "block_alone_stiffness_n_per_m": res.block_alone_stiffness_n_per_m,
        "beam_stiffness_n_per_m": res.beam_stiffness_n_per_m,
        # At 3500 mm^3 injected: where the membrane's travel went [mm].
        "beam_deflection_mm": res.beam_deflection_at_reading_m * 1e3,
        "block_indentation_mm": (None if res.block_indentation_at_reading_m is None
                                 else res.block_indentation_at_reading_m * 1e3),
        "pad_indentation_mm": (None if res.pad_indentation_at_reading_m is None
                               else res.pad_indentation_at_reading_m * 1e3),
        "volume_error_rel": res.volume_error_rel,
        "timestep_ms": cfg.timestep_s * 1e3,
        "wall_time_s": wall,
    }
    if plot is not None:
        from bistable_gripper.interfaces.plots import plot_bench

        plot_bench(res, plot)
    return out


def _k_text(k: float) -> str:
    """A stiffness [N/m] in 7 columns: whole newtons per metre, or two decimals below 10."""
    return f"{k:7.0f}" if k >= 10.0 else f"{k:7.2f}"


def _file_trial_object(args: argparse.Namespace) -> Any:
    """The object of ``trial --object-file FILE`` (with its material, mass, orientation)."""
    from bistable_gripper.task.object_files import load_object_file
    from bistable_gripper.task.objects import file_object, object_material

    for flag, v in (("--object", args.object), ("--shape", args.shape),
                    ("--size-mm", args.size_mm)):
        if v is not None:
            raise ConfigError(f"{flag} goes without --object-file (the file gives the shape)")
    _positive("--stiffness-n-per-m", args.stiffness_n_per_m, " [N/m]")
    _positive("--mass-g", args.mass_g, " [g]")
    material = object_material(args.material)
    src = load_object_file(args.object_file, args.object_quat)
    return file_object(src, material=material, stiffness_n_per_m=args.stiffness_n_per_m,
                       mass_kg=None if args.mass_g is None else args.mass_g * 1e-3)


def _trial_object(args: argparse.Namespace) -> Any:
    from bistable_gripper.task.objects import (
        SHAPES,
        get_object,
        object_material,
        parametric_object,
    )

    if args.object_file is not None:
        return _file_trial_object(args)
    if args.object_quat is not None:
        raise ConfigError("--object-quat goes with --object-file")
    if args.object is not None:
        for flag, v in (("--shape", args.shape), ("--size-mm", args.size_mm),
                        ("--material", args.material),
                        ("--stiffness-n-per-m", args.stiffness_n_per_m),
                        ("--mass-g", args.mass_g)):
            if v is not None:
                raise ConfigError(f"{flag} goes without --object {args.object!r} (a catalogue "
                                  "object has its own shape, size, material and mass; "
                                  "use --shape or --object-file to set them)")
        return get_object(args.object)  # an unknown name lists the catalogue
    if args.shape is None:
        raise ConfigError("give --object NAME or --shape {" + ",".join(SHAPES) + "} "
                          "--size-mm D")
    if args.shape not in SHAPES:
        raise InvalidNameError("shape", args.shape, SHAPES)
    if args.size_mm is None:
        raise ConfigError(f"--shape {args.shape} needs --size-mm D")
    _positive("--size-mm", args.size_mm, " [mm]")
    _positive("--stiffness-n-per-m", args.stiffness_n_per_m, " [N/m]")
    _positive("--mass-g", args.mass_g, " [g]")
    material = object_material(args.material)
    return parametric_object(args.shape, args.size_mm * 1e-3, material=material,
                             stiffness_n_per_m=args.stiffness_n_per_m,
                             mass_kg=None if args.mass_g is None else args.mass_g * 1e-3)


def _trial_base(args: argparse.Namespace) -> dict[str, Any]:
    """Trial settings shared by ``trial`` and ``suite``."""
    kw: dict[str, Any] = {}
    if args.timestep_ms is not None:
        _positive("--timestep-ms", args.timestep_ms, " [ms]")
        kw["timestep_s"] = args.timestep_ms * 1e-3
    if args.integrator is not None:
        kw["integrator"] = args.integrator
    if args.circuit is not None:
        kw["circuit_variant"] = args.circuit
    if args.engine is not None:
        kw["engine"] = args.engine
    if args.protocol is not None:
        kw["protocol"] = args.protocol
    if args.law is not None:
        kw["law"] = _law_name(args.law)
    kw["arm"] = args.arm
    kw["step_policy"] = args.step_policy
    kw["arm_collisions"] = args.arm_collisions
    return kw


def cmd_trial(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.task.trial import TrialConfig, run_trial

    _positive("--gap-mm", args.gap_mm, " [mm]")
    obj = _trial_object(args)
    base = _trial_base(args)
    if args.soft_model == "flex":
        from dataclasses import replace

        from bistable_gripper.sim.flex import FLEX_INTEGRATORS
        from bistable_gripper.task.objects import FLEX_SHAPES

        if args.object is not None or args.object_file is not None:  # catalogue or file
            given = (f"--object {args.object}" if args.object is not None
                     else f"--object-file {args.object_file}")
            raise ConfigError(f"--soft-model flex takes --shape {'|'.join(FLEX_SHAPES)} with "
                              f"--material (a silicone), not {given}")
        if obj.shape not in FLEX_SHAPES:
            raise ConfigError(f"--soft-model flex takes --shape {'|'.join(FLEX_SHAPES)}, not "
                              f"{obj.shape}")
        if obj.material is None:
            raise ConfigError(f"--soft-model flex needs --material (a silicone: "
                              f"{', '.join(MATERIALS)}); the {obj.shape} is rigid")
        obj = replace(obj, soft_model="flex", flex_dof=args.flex_dof)
        # MuJoCo integrates flex elasticity with these only (sim/flex.py).
        base.setdefault("integrator", FLEX_INTEGRATORS[0])
        if base["integrator"] not in FLEX_INTEGRATORS:
            raise ConfigError(f"--integrator {base['integrator']} cannot run --soft-model flex; "
                              f"valid choices: {', '.join(FLEX_INTEGRATORS)}")
    elif args.flex_dof != "trilinear":
        raise ConfigError("--flex-dof goes with --soft-model flex")
    if args.seed < 0:
        raise ConfigError(f"--seed {args.seed} must be >= 0")
    # Every output path is checked before the trial runs (exit 2, nothing written).
    record = None
    if args.record is not None:
        from bistable_gripper.interfaces.recording import check_record_path

        record = check_record_path(args.record, "--record")
    fps = _record_fps(args.record_fps, record is not None)
    plot = _plot_path(args.plot)
    snapshot = None
    if args.snapshot is not None:
        from bistable_gripper.interfaces.snapshot import check_snapshot_path, gl_backend

        if record is not None:
            raise ConfigError("--snapshot and --record each run the trial on the visual "
                              "scene: give one of them")
        snapshot = check_snapshot_path(args.snapshot)
        gl_backend()  # no renderer: one line, before the trial runs
    elif args.snapshot_at is not None:
        raise ConfigError("--snapshot-at goes with --snapshot FILE.png")
    # The per-step series is kept only for the figure.
    cfg = TrialConfig(obj=obj, gap_m=args.gap_mm * 1e-3, seed=args.seed,
                      record=plot is not None, force_unstable=args.force_unstable, **base)
    if record is not None:
        from bistable_gripper.interfaces.recording import record_trial

        res = record_trial(cfg, record, fps)
    elif snapshot is not None:
        from bistable_gripper.interfaces.snapshot import snapshot_trial

        res = snapshot_trial(cfg, snapshot, args.snapshot_at or "hold")
    else:
        res = run_trial(cfg)
    out = res.to_json()
    if plot is not None:
        from bistable_gripper.interfaces.plots import plot_trial

        plot_trial(res, plot)
        out["plot"] = str(plot)
    if record is not None:
        out["recording"] = str(record)
    if snapshot is not None:
        out["snapshot"] = str(snapshot)
    return out


def cmd_objects(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.task.objects import PAPER_OBJECTS, RIGID_STIFFNESS, SHAPES, catalogue

    if args.set is not None:
        from bistable_gripper.task.object_sets import load_object_set

        return load_object_set(args.set).to_json()

    objs = []
    for name, o in catalogue().items():
        row = o.to_json()
        row["group"] = "paper" if name in PAPER_OBJECTS else "block"
        row["description"] = o.description
        objs.append(row)
    return {"objects": objs,
            "parametric": {"shapes": list(SHAPES), "materials": list(MATERIALS),
                           "rigid_stiffness_n_per_m": RIGID_STIFFNESS}}


def _durable_out(args: argparse.Namespace, extra: Sequence[str] = ()) -> Path | None:
    """Checks --out and --resume: a file written as it goes (.jsonl, .csv, .parquet)."""
    from bistable_gripper.runs.store import FORMATS

    out = _out_path("--out", args.out, (*extra, *FORMATS))
    if args.resume:
        if out is None:
            raise ConfigError("--resume needs --out FILE (.jsonl, .csv or .parquet)")
        if out.suffix.lower() not in FORMATS:
            raise ConfigError(f"--resume with --out {args.out!r}: the file must end in "
                              f"{' or '.join(FORMATS)} (written as it goes)")
    return out


def _backend_args(args: argparse.Namespace) -> tuple[str, int | None, str | None]:
    """--backend, --workers and --ray-address, validated (None workers: every CPU)."""
    from bistable_gripper.runs.backends import BACKENDS

    if args.backend not in BACKENDS:
        raise InvalidNameError("backend", args.backend, BACKENDS)
    if args.ray_address is not None and args.backend != "ray":
        raise ConfigError(f"--ray-address {args.ray_address!r} goes with --backend ray")
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers {args.workers} must be >= 1")
    workers = args.workers
    if workers is None and args.backend == "local":
        workers = os.cpu_count() or 1
    return args.backend, workers, args.ray_address


def _interrupted_note(exc: KeyboardInterrupt, out: Path | None) -> None:
    """Tells `main`'s one interrupt line where the finished trials are, if they were kept."""
    if out is not None and out.suffix.lower() != ".json":
        hint = f"; the finished trials are in {str(out)!r}: run the same command with --resume"
        exc.resume_hint = hint  # type: ignore[attr-defined]


def cmd_suite(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.runs.suite import (
        RIGID,
        SuiteConfig,
        dumps,
        object_table,
        progress_bar,
        run_suite,
        summary_table,
    )
    from bistable_gripper.task.objects import SHAPES
    from bistable_gripper.task.trial import TrialConfig

    out_path = _durable_out(args, (".json",))
    objects = None
    if args.object_set is not None:
        for flag, v in (("--shapes", args.shapes), ("--sizes-mm", args.sizes_mm),
                        ("--materials", args.materials)):
            if v is not None:
                raise ConfigError(f"{flag} goes without --object-set (the set gives the "
                                  "objects)")
        from bistable_gripper.task.object_sets import load_object_set

        objects = load_object_set(args.object_set).objects
    record_dir = _record_dir(args.record_dir)
    fps = _record_fps(args.record_fps, record_dir is not None)
    plot = _plot_path(args.plot)
    for g in args.gap_mm:
        _positive("--gap-mm", g, " [mm]")
    for d in args.sizes_mm or ():
        _positive("--sizes-mm", d, " [mm]")
    backend, workers, address = _backend_args(args)
    cfg = SuiteConfig(
        gaps_m=tuple(g * 1e-3 for g in args.gap_mm),
        sizes_m=None if args.sizes_mm is None else tuple(d * 1e-3 for d in args.sizes_mm),
        shapes=tuple(args.shapes or SHAPES),
        materials=tuple(args.materials or (RIGID, "ecoflex-00-30")), workers=workers,
        backend=backend, base=TrialConfig(record=False, **_trial_base(args)),
        ray_address=address, objects=objects)
    cfg.trials()  # builds every object: bad sizes fail here, before any simulation
    durable = out_path if out_path is not None and out_path.suffix.lower() != ".json" else None
    try:
        res = run_suite(cfg, progress=None if args.quiet else progress_bar(),
                        record_dir=record_dir, record_fps=fps, out=durable,
                        resume=args.resume)
    except KeyboardInterrupt as exc:
        _interrupted_note(exc, durable)
        raise
    print(summary_table(res) if objects is None else object_table(res), file=sys.stderr)
    if out_path is not None and durable is None:
        _write_atomic(out_path, dumps(res, "json") + "\n")
    if plot is not None:
        from bistable_gripper.interfaces.plots import plot_suite

        plot_suite(res, plot)
    return res.to_json()


def cmd_sweep(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.runs.suite import progress_bar
    from bistable_gripper.runs.sweep import load_spec, run_sweep, sweep_table

    spec = load_spec(args.spec)
    out_path = _durable_out(args)
    plot = _plot_path(args.plot)
    backend, workers, address = _backend_args(args)
    spec.trials()  # every config built: a bad value fails here, before any simulation
    try:
        res = run_sweep(spec, backend=backend, workers=workers, ray_address=address,
                        out=out_path, resume=args.resume,
                        progress=None if args.quiet else progress_bar(label="sweep"))
    except KeyboardInterrupt as exc:
        _interrupted_note(exc, out_path)
        raise
    print(sweep_table(res), file=sys.stderr)
    if plot is not None:
        from bistable_gripper.runs.sweep import plot_sweep

        plot_sweep(res, plot)
    return res.to_json()


def cmd_stress(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.runs.stress import StressConfig, run_stress, soak
    from bistable_gripper.runs.suite import progress_bar

    backend, workers, address = _backend_args(args)
    if args.soak:
        if backend != "local":
            raise ConfigError("--soak runs on --backend local only")
        workers = workers or (os.cpu_count() or 1)
        out = soak(workers=workers, step_policy=args.step_policy)
        print(f"soak: {out['seeds']} seeds x {out['hold_time_s']:g} s hold; median step "
              f"{out['median_step_us_first_window']:.1f} us in the first 10 s window, "
              f"{out['median_step_us_last_window']:.1f} us in the last; peak memory grew "
              f"{out['rss_growth_mb']:.1f} MB", file=sys.stderr)
        return out
    cfg = StressConfig(trials=args.trials, seed=args.seed, workers=workers, backend=backend,
                       ray_address=address, arm=args.arm, step_policy=args.step_policy)
    res = run_stress(cfg, progress=None if args.quiet else progress_bar(label="stress trials"))
    s = res.summary
    print("stress: " + ", ".join(f"{k} {s[k]}" for k in (
        "trials", "completed", "crashes", "nan", "silent_divergence", "detected_divergence",
        "refused", "chatter")) + f", max volume error {s['max_volume_error_rel']:.2g}, "
        f"max energy gain {s['max_energy_gain_rel']:.3g}, {s['wall_time_s']:.1f} s",
        file=sys.stderr)
    for r in res.rows:
        if r["status"] in ("crash", "nan", "silent_divergence"):
            print(f"  trial {r['index']}: {r['status']}: {r['reason']}", file=sys.stderr)
    return {**s, "rows": res.rows}


def cmd_bench(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.runs.benchmark import run_benchmarks

    plot = _plot_path(args.plot)
    doc = _out_path("--doc", args.doc, (".md",))
    out = run_benchmarks(quick=args.quick)
    if doc is not None:
        from bistable_gripper.runs.benchmark import benchmark_page
        from bistable_gripper.tools.pages import write_page

        line = "bistable-gripper bench" + (" --quick" if args.quick else "") + (
            f" --plot {args.plot}" if args.plot else "") + f" --doc {args.doc}"
        write_page(doc, "Benchmark figures", line, benchmark_page(out), out["bench_wall_s"])
    d = out["work_precision"]["default"]
    print(f"bench: plugin_step_ratio {out['plugin_step_ratio']:.2f} (rk4 "
          f"{out['plugin_step_ratio_rk4']:.2f}, derived law {out['plugin_step_ratio_derived']:.2f}"
          f"), rk4_trial_ratio {out['rk4_trial_ratio']:.2f} (rk4 physics alone "
          f"{out['rk4_physics_ratio']:.2f}), observer_ratio {out['observer_ratio']:.2f}, "
          f"env step {out['env']['ratio_ik_aside']:.2f} (IK aside) / "
          f"{out['env']['ratio_dls']:.2f} (DLS), env reset {out['env']['reset_ms']:.2f} ms, "
          f"trial_vs_physics_ratio "
          f"{out['trial_vs_physics_ratio']:.2f}, adaptive_speedup "
          f"{out['adaptive_speedup']:.3f}, realtime_factor {out['realtime_factor']:.1f}, "
          + (f"suite_seconds {out['suite_seconds']:.1f}, " if "suite_seconds" in out else "")
          + f"suite_speedup {out['suite_speedup']:.2f}; default ({d['timestep_ms']:g} ms "
          f"{d['integrator']} {d['circuit_variant']}) worst error hold "
          f"{100 * d['hold_error_rel']:.2f} %, peak {100 * d['peak_error_rel']:.2f} %, snap "
          f"{100 * d['snap_error_rel']:.2f} %; suite outcomes as the reference: "
          f"{out['suite_outcomes']['outcomes_match']}; hold scaling r2 "
          f"{out['hold_scaling']['r2']:.4f}", file=sys.stderr)
    for row in out["work_precision"]["rows"]:
        errs = ", ".join(f"{k.removesuffix('_error_rel')} {row[k]:.2e}" for k in (
            "hold_error_rel", "peak_error_rel", "snap_error_rel", "height_error_rel")
            if row.get(k) is not None)
        print(f"  {row['step_policy']:8s} {row['timestep_ms']:5g} ms {row['integrator']:12s} "
              f"{row['circuit_variant']:11s} {row['status']:8s} "
              f"{row.get('wall_time_s', 0.0):7.2f} s {row.get('steps', 0):7d} steps  {errs}",
              file=sys.stderr)
    if plot is not None:
        from bistable_gripper.interfaces.plots import plot_work_precision

        plot_work_precision(out, plot)
    return out


def cmd_env_demo(args: argparse.Namespace) -> dict[str, Any]:
    """One scripted episode through the dm_env environment, optionally recorded."""
    _positive("--gap-mm", args.gap_mm, " [mm]")
    from bistable_gripper.task.objects import get_object

    obj = get_object(args.object)  # an unknown name lists the catalogue
    if args.seed < 0:
        raise ConfigError(f"--seed {args.seed} must be >= 0")
    _positive("--hold-s", args.hold_s, " [s]")
    record = None
    if args.record is not None:
        from bistable_gripper.interfaces.recording import check_record_path

        record = check_record_path(args.record, "--record")
    from bistable_gripper import env as bg_env

    env = bg_env.load(gap_mm=args.gap_mm, object=obj, randomize=args.randomize_pose,
                      seed=args.seed, hold_time_s=args.hold_s, visual=record is not None,
                      arm=args.arm)
    try:
        if record is not None:
            from bistable_gripper.env.recording import EpisodeRecorder

            with EpisodeRecorder(record) as rec:
                summary = bg_env.run_scripted(env, observer=rec)
                if summary.termination is None or not summary.termination.startswith(
                        "diverged"):
                    rec.finish(f"outcome: {summary.outcome} (return "
                               f"{summary.episode_return:.2f}, {summary.steps} steps)",
                               summary.success)
        else:
            summary = bg_env.run_scripted(env)
    finally:
        env.close()
    if summary.termination is not None and summary.termination.startswith("diverged"):
        raise DivergenceError(summary.termination.removeprefix("diverged: "))
    out = {"object": obj.name, "gap_mm": args.gap_mm, "seed": args.seed, "arm": args.arm,
           **summary.to_json()}
    if record is not None:
        out["recording"] = str(record)
    return out


def _summary(out: dict[str, Any]) -> str:
    skip = {"equilibrium", "snap", "volume_mm3", "pressure_kpa", "snap_jumps", "rows",
            "objects", "transitions", "work_precision", "hold_scaling", "skips",
            "suite_outcomes"}
    return "\n".join(f"{k:28s} {v}" for k, v in out.items() if k not in skip)


def build_parser() -> argparse.ArgumentParser:
    ap = Parser(prog="bistable-gripper",
                 description="Simulate a source-free bistable fluidic gripper in MuJoCo.")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=Parser)

    def design_geometry(p: argparse.ArgumentParser) -> None:
        p.add_argument("--wall-mm", type=_number,
                       help="derived law: wall thickness [mm] (default the paper's 2)")
        p.add_argument("--membrane-mm", type=_number,
                       help="derived law: the membrane's and cap's own thickness [mm] under "
                            "the side wall (default the wall's)")
        p.add_argument("--edge", default="wall",
                       help="derived law: the membrane's edge, wall (hanging from the "
                            "cylindrical wall, the paper's) or rim (clamped at the wall's top)")

    pv = sub.add_parser("pv-curve", help="pressure-volume design curve of one chamber")
    pv.add_argument("--chamber", default="gripping", help=f"one of {', '.join(CHAMBER_NAMES)}")
    pv.add_argument("--tilt-deg", type=_number, default=params.DESIGN_TILT_DEG,
                    help="membrane tilt angle [deg], in (0, 90)")
    pv.add_argument("--material", default="dragon-skin-30",
                    help=f"chamber silicone: {', '.join(MATERIALS)}")
    pv.add_argument("--plot", metavar="FILE.png", help="write the P-V figure")
    pv.add_argument("--law", default="template",
                    help="chamber law: derived (axisymmetric solver) or template (calibrated)")
    design_geometry(pv)
    pv.add_argument("--no-cache", action="store_true",
                    help="recompute the derived law's solver path")
    pv.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    pv.set_defaults(func=cmd_pv_curve)

    de = sub.add_parser("design", help="tilt and material study of one chamber (Fig. 3, 4)")
    de.add_argument("--chamber", default="gripping", help=f"one of {', '.join(CHAMBER_NAMES)}")
    de.add_argument("--tilts-deg", type=_number, nargs="+",
                    default=[20.0, 25.0, 30.0, 35.0, 40.0, 45.0], help="tilt angles [deg]")
    de.add_argument("--materials", nargs="+", default=["dragon-skin-30"],
                    help=f"chamber silicones: {', '.join(MATERIALS)}")
    de.add_argument("--law", default="derived", help="derived or template")
    design_geometry(de)
    de.add_argument("--no-cache", action="store_true", help="recompute every solver path")
    de.add_argument("--plot", metavar="FILE.png", help="write the study's figure")
    de.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    de.set_defaults(func=cmd_design)

    bc = sub.add_parser("bench-chamber", help="syringe bench of one gripping chamber")
    bc.add_argument("--block", required=True,
                    help=f"block material: {', '.join(BLOCK_NAMES)}, or none")
    bc.add_argument("--gap-mm", type=_number, default=params.BENCH_GAP * 1e3,
                    help="chamber-block gap [mm]")
    bc.add_argument("--flow-mm3-per-s", type=_number, default=params.BENCH_FLOW * 1e9,
                    help="syringe flow [mm^3/s]")
    bc.add_argument("--volume-mm3", type=_number, default=params.BENCH_VOLUME * 1e9,
                    help="injected volume at which to stop [mm^3]")
    bc.add_argument("--law", default="template",
                    help="chamber law: template (calibrated) or derived (axisymmetric solver)")
    bc.add_argument("--plot", metavar="FILE.png", help="write the P-V figure with phases")
    bc.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    bc.set_defaults(func=cmd_bench_chamber)

    def trial_settings(p: argparse.ArgumentParser) -> None:
        from bistable_gripper.choices import ENGINES, INTEGRATOR_NAMES, PROTOCOLS, VARIANTS

        p.add_argument("--protocol", choices=list(PROTOCOLS),
                       help="how the descent ends: pressure (the default: on the circuit "
                            "pressure's onset, then a planned stroke), depth (to a depth "
                            "planned from the object's height) or membrane (on the contact "
                            "membrane's simulated position, for comparisons)")
        p.add_argument("--law", help="chamber law: template (calibrated, the default) or "
                                     "derived (axisymmetric solver; monostable, see README)")
        p.add_argument("--timestep-ms", type=_number, help="physics timestep [ms] (default 0.25)")
        p.add_argument("--integrator", choices=list(INTEGRATOR_NAMES),
                       help="MuJoCo integrator (default implicitfast)")
        p.add_argument("--circuit", choices=list(VARIANTS),
                       help="liquid circuit variant (default tubes)")
        # "python" stays a parseable choice so that it gets TrialConfig's explanation
        # (the Python mirror was removed) rather than a bare "invalid choice".
        p.add_argument("--engine", choices=[*ENGINES, "python"],
                       help="auto or compiled: the one compiled implementation (kept for "
                            "compatibility; 'python' was removed)")
        arm_flag(p)
        step_flag(p)
        p.add_argument("--arm-collisions", action="store_true",
                       help="let the arm's links collide with the table and the object "
                            "(off by default: a trial's motion keeps them clear; on costs "
                            "about 1.2x per step, see the benchmark page)")

    def step_flag(p: argparse.ArgumentParser) -> None:
        from bistable_gripper.choices import STEP_POLICIES

        p.add_argument("--step-policy", choices=list(STEP_POLICIES), default=STEP_POLICIES[0],
                       help="adaptive (the default: the step follows the phase, "
                            "--timestep-ms only through the contact window) or fixed "
                            "(every step --timestep-ms)")

    def arm_flag(p: argparse.ArgumentParser) -> None:
        from bistable_gripper.choices import ARMS, DEFAULT_ARM

        p.add_argument("--arm", choices=list(ARMS), default=DEFAULT_ARM,
                       help="the Panda model: builtin (the project's own, simple shapes, no "
                            "download; the default) or menagerie (Menagerie's, with its "
                            "meshes: mujoco-menagerie or MENAGERIE_ROOT)")

    tr = sub.add_parser("trial", help="one grasp trial on the Panda")
    tr.add_argument("--gap-mm", type=_number, required=True, help="fixture gap [mm]")
    tr.add_argument("--object", help="a catalogue object (see `objects`)")
    tr.add_argument("--shape", help="parametric shape: cylinder, box or sphere")
    tr.add_argument("--size-mm", type=_number, help="parametric object width [mm]")
    tr.add_argument("--material",
                    help=f"object silicone: rigid (default), {', '.join(MATERIALS)}")
    tr.add_argument("--stiffness-n-per-m", type=_number,
                    help="parametric object contact stiffness [N/m]")
    tr.add_argument("--mass-g", type=_number,
                    help="object mass [g] (parametric default 30; a file object: its "
                         "MJCF mass, required for a bare mesh)")
    tr.add_argument("--object-file", metavar="FILE.xml|.stl|.obj",
                    help="an object from a file: an MJCF body, or a bare mesh in mm")
    tr.add_argument("--object-quat", type=_number, nargs=4, metavar=("W", "X", "Y", "Z"),
                    help="orientation of the file object on the table (default upright)")
    tr.add_argument("--soft-model", choices=["contact", "flex"], default="contact",
                    help="a silicone sphere or box as a soft contact (default) or as a "
                         "MuJoCo deformable (flex; integrator discrete unless given)")
    tr.add_argument("--flex-dof", choices=["trilinear", "quadratic"], default="trilinear",
                    help="a flex object's deformation: 8 nodes (default) or 27 (local "
                         "flattening, 4.5x the step cost)")
    tr.add_argument("--seed", type=int, default=0, help="seed (placement jitter)")
    tr.add_argument("--force-unstable", action="store_true",
                    help="run past the measured stable limit (warned in the result)")
    trial_settings(tr)
    tr.add_argument("--record", metavar="FILE.rrd", help="write a Rerun recording")
    tr.add_argument("--record-fps", type=_number,
                    help="pose frames per simulated second in the recording (default 60)")
    tr.add_argument("--plot", metavar="FILE.png", help="write the pressure trace with phases")
    tr.add_argument("--snapshot", metavar="FILE.png",
                    help="write a rendered picture of the arm and gripper (EGL or OSMesa)")
    tr.add_argument("--snapshot-at", choices=["contact", "snap", "hold"],
                    help="when the snapshot is taken (default hold: halfway through it)")
    tr.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    tr.set_defaults(func=cmd_trial)

    ob = sub.add_parser("objects", help="the object catalogue, or an object set's objects")
    ob.add_argument("--set", metavar="FILE.toml|.json", help="list an object-set file")
    ob.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    ob.set_defaults(func=cmd_objects)

    from bistable_gripper.choices import SHAPES

    su = sub.add_parser("suite", help="size-selectivity suite on a process pool")
    su.add_argument("--gap-mm", type=_number, nargs="+", default=[40.0, 100.0],
                    help="fixture gaps [mm]")
    su.add_argument("--sizes-mm", type=_number, nargs="+",
                    help="object sizes [mm] (default: 15 sizes around each gap's window)")
    su.add_argument("--shapes", nargs="+",
                    help=f"object shapes (default: {' '.join(SHAPES)})")
    su.add_argument("--materials", nargs="+",
                    help=f"rigid or a silicone: {', '.join(MATERIALS)} (default: rigid "
                         "ecoflex-00-30)")
    su.add_argument("--object-set", metavar="FILE.toml|.json",
                    help="run every gap against every object of this set instead")
    _backend_flags(su)
    _out_flags(su, "FILE.jsonl|.csv|.parquet|.json")
    su.add_argument("--quiet", action="store_true", help="no progress bar")
    su.add_argument("--record-dir", metavar="DIR",
                    help="write one Rerun recording per trial into this folder")
    su.add_argument("--record-fps", type=_number,
                    help="pose frames per simulated second in the recordings (default 60)")
    su.add_argument("--plot", metavar="FILE.png",
                    help="write size against outcome and hold pressure")
    trial_settings(su)
    su.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    su.set_defaults(func=cmd_suite)

    be = sub.add_parser("bench", help="benchmarks: run time against error")
    be.add_argument("--quick", action="store_true", help="a smaller, faster set")
    be.add_argument("--plot", metavar="FILE.png", help="write the work-precision diagram")
    be.add_argument("--doc", metavar="FILE.md",
                    help="also write the figures as a result page (docs/benchmarks_results.md "
                         "is the documentation's)")
    be.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    be.set_defaults(func=cmd_bench)

    st = sub.add_parser("stress", help="randomised trials: every failure caught and explained")
    st.add_argument("--trials", type=int, default=100, help="number of trials")
    st.add_argument("--seed", type=int, default=0, help="seed of the run")
    _backend_flags(st)
    st.add_argument("--soak", action="store_true",
                    help="20 seeds x 60 s of hold: step time and memory over time")
    st.add_argument("--quiet", action="store_true", help="no progress bar")
    arm_flag(st)
    step_flag(st)
    st.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    st.set_defaults(func=cmd_stress)

    ed = sub.add_parser("env-demo", help="one scripted episode through the dm_env environment")
    ed.add_argument("--object", required=True, help="a catalogue object (see `objects`)")
    ed.add_argument("--gap-mm", type=_number, required=True, help="fixture gap [mm]")
    ed.add_argument("--seed", type=int, default=0, help="seed of the episode")
    ed.add_argument("--randomize-pose", action="store_true",
                    help="randomise the object's pose on the table (from the seed)")
    ed.add_argument("--hold-s", type=_number, default=2.0, help="hold for success [s]")
    ed.add_argument("--record", metavar="FILE.rrd", help="write a Rerun recording")
    arm_flag(ed)
    ed.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    ed.set_defaults(func=cmd_env_demo)
    sw = sub.add_parser("sweep", help="a sweep described in a TOML file")
    sw.add_argument("--spec", required=True, metavar="FILE.toml",
                    help="axes (lists or ranges) and settings of the sweep")
    _backend_flags(sw)
    _out_flags(sw, "FILE.jsonl|.csv|.parquet")
    sw.add_argument("--plot", metavar="FILE.png",
                    help="write the grasp outcome map over the first two swept axes")
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
    sw.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    sw.set_defaults(func=cmd_sweep)
    for name, (module, what) in TOOLS.items():
        # Listed for --help; `main` hands the line to the tool before parsing it here.
        sub.add_parser(name, help=f"{what} (python -m {module})", add_help=False)
    return ap


def reference_markdown() -> str:
    """Every subcommand and flag of the parser as Markdown (docs/cli.md's reference).

    Generated from `build_parser` itself, so the documentation cannot drift from the
    command line.
    """
    ap = build_parser()
    sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
    helps = {c.dest: c.help for c in sub._choices_actions}
    lines = []
    for name, p in sub.choices.items():
        if name in TOOLS:
            p = _tool(name).build_parser()
        what_cmd = (helps.get(name) or "").replace("%%", "%")
        lines += [f"### `{name}`", "", what_cmd, "", "```text",
                  p.format_usage().strip().removeprefix("usage: "), "```", "",
                  "| flag | value | default | what |", "|---|---|---|---|"]
        for a in p._actions:
            if (isinstance(a, argparse._HelpAction) or not a.option_strings
                    or a.help == argparse.SUPPRESS):
                continue
            flags = ", ".join(f"`{o}`" for o in a.option_strings)
            if a.choices is not None:
                value = " \\| ".join(f"`{c}`" for c in a.choices)
            elif a.nargs == 0:
                value = ""
            else:
                value = f"`{a.metavar or a.dest.upper()}`"
                if a.nargs not in (None, 1):
                    value += f" ({a.nargs})" if isinstance(a.nargs, int) else " ..."
            default = ("" if a.default in (None, False, argparse.SUPPRESS)
                       else f"`{a.default}`")
            what = (a.help or "").replace("|", "\\|").replace("\n", " ")
            if a.required:
                what = "**required.** " + what
            lines.append(f"| {flags} | {value} | {default} | {what} |")
        lines.append("")
    return "\n".join(lines)


def _backend_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=int,
                   help="worker processes or Ray actors (default: every CPU)")
    p.add_argument("--backend", default="local",
                   help="local (process pool, default) or ray")
    p.add_argument("--ray-address", metavar="ADDR",
                   help="join this Ray cluster (default: start a local instance)")


def _out_flags(p: argparse.ArgumentParser, metavar: str) -> None:
    p.add_argument("--out", metavar=metavar,
                   help="one row per trial, appended as each ends (.json: at the end)")
    p.add_argument("--resume", action="store_true",
                   help="skip the trials already in --out and finish the rest")


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the main thread is, so that cleanup runs."""


def _on_sigterm(signum: int, frame: Any) -> None:
    raise _Terminated()


#: Tools with their own arguments: ``bistable-gripper NAME ...`` runs the module's
#: ``main`` with the rest of the line (each is also ``python -m MODULE``).
TOOLS = {
    "calibrate": ("bistable_gripper.tools.calibrate",
                  "fit the fixture beam to the bench's 14 kPa and print the bench's figures"),
    "calibrate-grasp": ("bistable_gripper.tools.calibrate_grasp",
                        "fit the trapped air to the stiff objects' ~6 kPa hold"),
    "strict-calibration": ("bistable_gripper.tools.strict_calibration",
                           "fit and compare the strict calibration (two fitted parameters)"),
    "figures": ("bistable_gripper.tools.figures",
                "measure the figures table (docs/figures.md) and print or write it"),
    "sensitivity": ("bistable_gripper.tools.sensitivity",
                    "sensitivity of the headline figures to each chosen constant (±20 %%)"),
    "make-object-set": ("bistable_gripper.tools.make_object_set",
                        "build the example object set data/objects/everyday.toml"),
    "draw-profiles": ("bistable_gripper.tools.draw_profiles",
                      "draw the derived chamber profiles (docs/derived_profiles.png)"),
    "bench-env": ("bistable_gripper.env.benchmark", "benchmark the dm_env environment"),
}


def _tool(name: str) -> Any:
    import importlib

    return importlib.import_module(TOOLS[name][0])


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    line = list(sys.argv[1:] if argv is None else argv)
    if line and line[0] in TOOLS:
        try:
            code: int = _tool(line[0]).main(line[1:])
        except (ConfigError, BistableGripperError) as exc:
            print(f"bistable-gripper: error: {exc}", file=sys.stderr)
            return 2
        return code
    args = build_parser().parse_args(argv)
    # SIGTERM ends a run as Ctrl-C does: the rows written so far stay, workers stop.
    try:
        previous: Any = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread: leave signals alone
        previous = None
    try:
        out = args.func(args)
    except KeyboardInterrupt as exc:
        term = isinstance(exc, _Terminated)
        print(f"bistable-gripper: interrupted ({'SIGTERM' if term else 'SIGINT'})"
              f"{getattr(exc, 'resume_hint', '')}", file=sys.stderr)
        return 128 + (signal.SIGTERM if term else signal.SIGINT)
    except DivergenceError as exc:
        print(f"bistable-gripper: diverged: {exc}", file=sys.stderr)
        return 3
    except (ConfigError, BistableGripperError) as exc:
        print(f"bistable-gripper: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    try:
        _print(args, out)
    except BrokenPipeError:  # stdout closed early (``| head``): nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


def _print(args: argparse.Namespace, out: dict[str, Any]) -> None:
    if args.json:
        # Every command's JSON says which model made it (the runs' objects already do).
        out.setdefault("params_overrides", params.overrides_json())
        print(json.dumps(out, allow_nan=False))
    elif args.func is cmd_design:
        print(f"design: {len(out['rows'])} designs in {out['wall_time_s']:.2f} s",
              file=sys.stderr)
    elif args.func is cmd_objects and "set" in out:
        print(f"object set {out['set']!r}: {out['description']}")
        print(f"{'name':22s} {'shape':8s} {'W mm':>6s} {'D mm':>6s} {'H mm':>6s} "
              f"{'mass g':>7s} {'k N/m':>7s}  material")
        for o in out["objects"]:
            print(f"{o['name']:22s} {o['shape']:8s} {o['size_mm']:6.1f} {o['depth_mm']:6.1f} "
                  f"{o['height_mm']:6.1f} {o['mass_g']:7.1f} {_k_text(o['stiffness_n_per_m'])}  "
                  f"{o['material'] or 'rigid'}")
    elif args.func is cmd_objects:
        print(f"{'name':18s} {'shape':8s} {'size mm':>7s} {'height':>6s} {'mass g':>6s} "
              f"{'k N/m':>7s}  group")
        for o in out["objects"]:
            print(f"{o['name']:18s} {o['shape']:8s} {o['size_mm']:7g} {o['height_mm']:6g} "
                  f"{o['mass_g']:6.1f} {_k_text(o['stiffness_n_per_m'])}  {o['group']}")
        print(f"parametric shapes: {', '.join(out['parametric']['shapes'])}; rigid contact "
              f"{out['parametric']['rigid_stiffness_n_per_m']:g} N/m")
    else:
        print(_summary(out))


if __name__ == "__main__":
    sys.exit(main())
