"""Sensitivity of the headline figures to every chosen and fitted constant (-20 % / +20 %).

For each parameter and factor (0.8, 1.2) a fresh process runs with
``BISTABLE_GRIPPER_PARAMS=NAME*=FACTOR`` (`bistable_gripper.params`, applied at import, the
derived constants re-evaluated) and computes the headline figures; the baseline runs once:

  - each paper object at its gap: hold pressure, peak pressure, snap duration;
  - the syringe bench: the pressure at the 3500 mm^3 reading, Dragon Skin 30 and Ecoflex
    00-30 blocks (``--no-bench`` leaves it out);
  - the size window of rigid cylinders at the 40 and 100 mm gaps: the lower and upper edge,
    found by bisection on the outcome (grasped inside; `too_small` below, `too_large`
    above, as `bistable_gripper.runs.suite.measure_edges` defines them) to ``--edge-tol-mm``,
    from brackets of +-4 mm around the nominal edges (gap - 20 mm, gap), widened if needed.

The parameters are discovered from ``params.py``: every float (or tuple of floats)
constant whose source tag is ``chosen`` or ``fitted`` (the same-line comment first, else
the comment block above), except the derived constants and `EXCLUDED`; `DECLARED` names
come first, and a declared name that no longer exists is skipped with a note. ``--params``
picks names (an unknown one is an error, exit 2).

The table: rows = parameter (value, source), columns = figure, cells = the relative change
[%] at -20 % / +20 % (window edges: the absolute change [mm]); ``*`` (Markdown: bold) marks
the largest |effect| per column; a cell shows an outcome instead when the trial was not
grasped. ``--out`` keeps every raw number (JSON).

Usage:
  bistable-gripper sensitivity [--params A,B] [--jobs 2] [--out FILE.json] [--markdown]
  bistable-gripper sensitivity --quick       # 2 parameters, 2 objects, no bench, 1 mm edges
  bistable-gripper sensitivity --worker NAME FACTOR [...]   # one JSON line (internal)
"""

from __future__ import annotations

import argparse
import ast
import difflib
import io
import json
import math
import os
import re
import subprocess
import sys
import time
import tokenize
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from bistable_gripper.interfaces.parser import Parser

ENV = "BISTABLE_GRIPPER_PARAMS"  # = bistable_gripper.params.PARAMS_ENV (not imported here:
# the worker must set it before the package is imported).
MODULE = "bistable_gripper.tools.sensitivity"
ROOT = Path(__file__).resolve().parents[2]  # the repository (docs/ is there)
BASELINE = "baseline"
FACTORS = (0.8, 1.2)

#: Parameters studied first, in this order (the physics' shaping constants); a name that
#: params.py no longer defines is skipped with a note. Discovered chosen/fitted constants
#: not listed here follow in file order.
DECLARED = (
    "TUBE_LENGTH_CONTACT", "TUBE_LENGTH_GRIPPING", "PAD_MASS", "CONTACT_PAD_MASS",
    "BEAM_BODY_MASS", "PAD_DAMPING", "BEAM_DAMPING", "CONTACT_PRESSURE_SCALE",
    "WALL_COMPLIANCE_FACTOR", "TILT_EXPONENT", "TEMPLATE_PEAK", "TEMPLATE_TAIL_CURVATURE",
    "CONTACT_VOLUME_MARGIN", "GRIPPING_SWEPT_AREA", "PAD_CONTACT_RADIUS",
    "PAD_SILICONE_MODULUS", "BEAM_SEGMENT_LENGTHS", "BEAM_WIDTH", "BEAM_THICKNESS",
    "BISCUIT_FILM_THICKNESS", "PAPER_CUP_WALL", "PAPER_CUP_WET_MODULUS",
    "CONTACT_SOLIMP_D", "CONTACT_DAMPING_RATIO",
)
#: Chosen constants left out of the default list, with the reason.
EXCLUDED = {
    "TIMESTEP": "numerical setting (see the work-precision benchmark), not physics",
    "BENCH_TIMESTEP": "numerical setting, not physics",
    "BENCH_VOLUME": "run length only: the reading is at 3500 mm^3 < 0.8 x 5000 mm^3",
    "TRIAL_AIR_FRACTION": "fitted to its bound, 0: +-20 % of nothing is nothing",
}
#: Open intervals a parameter must stay in; a factor that leaves it is skipped with a note.
BOUNDS = {"CONTACT_SOLIMP_D": (0.0, 1.0), "TRIAL_AIR_FRACTION": (0.0, 0.5)}

QUICK_PARAMS = ("TUBE_LENGTH_GRIPPING", "WALL_COMPLIANCE_FACTOR")
QUICK_OBJECTS = ("centrifuge-tube", "black-box")
BENCH_BLOCKS = ("dragon-skin-30", "ecoflex-00-30")
EDGE_GAPS_M = (0.040, 0.100)
WINDOW_WIDTH_M = 0.020  # nominal window (gap - 20 mm, gap) (README, suite)
BRACKET_M = 0.004  # half-width of the first bracket around a nominal edge
MAX_WIDEN = 3  # times a bracket is moved outward by BRACKET_M before giving up

TAG_RE = re.compile(r"paper §|docs/facts\.md|datasheet|\bfitted\b|\bchosen\b")


class UsageError(Exception):
    """A bad command line: one line on stderr, exit code 2."""


# --- Discovery (parent) ------------------------------------------------------------------


def source_tags(path: Path) -> dict[str, str]:
    """The source tag of each top-level constant of a params file, by name.

    The tag is the first of ``paper``, ``docs/facts.md``, ``datasheet``, ``fitted``, ``chosen``
    in the assignment's own comments, else in the comment block right above it, else
    ``?``.
    """
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    comments: dict[int, str] = {}
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.COMMENT:
            comments[tok.start[0]] = tok.string
    tags: dict[str, str] = {}
    for node in ast.parse(text).body:
        target = (node.targets[0] if isinstance(node, ast.Assign) and len(node.targets) == 1
                  else node.target if isinstance(node, ast.AnnAssign) else None)
        if not isinstance(target, ast.Name):
            continue
        end = node.end_lineno or node.lineno
        own = " ".join(comments.get(i, "") for i in range(node.lineno, end + 1))
        above: list[str] = []
        i = node.lineno - 1
        while i >= 1 and lines[i - 1].lstrip().startswith("#"):
            above.insert(0, lines[i - 1])
            i -= 1
        m = TAG_RE.search(own) or TAG_RE.search(" ".join(above))
        value = getattr(node, "value", None)
        computed = value is not None and any(isinstance(n, ast.Name) and n.id[:1].isupper()
                                             for n in ast.walk(value))
        tags[target.id] = (m.group().replace(" §", "") if m is not None
                           else "derived" if computed else "?")
    return tags


def load_params() -> Any:
    """The unperturbed `bistable_gripper.params` (an override in this process is dropped)."""
    if os.environ.pop(ENV, None) is not None:
        print(f"note: {ENV} ignored here (each run sets its own)", file=sys.stderr)
    from bistable_gripper import params

    return params


def candidates(params: Any) -> tuple[dict[str, str], list[str], list[str]]:
    """(tag by overridable name, default parameter list, notes)."""
    tags = source_tags(Path(params.__file__))
    valid = set(params.overridable_names())
    names = {n: tags.get(n, "?") for n in params.overridable_names()}
    notes = [f"skipped {n}: declared, but params.py no longer defines it as a float or "
             "tuple of floats" for n in DECLARED if n not in valid]
    chosen = [n for n in names if names[n] in ("chosen", "fitted")]
    default = [n for n in DECLARED if n in valid]
    for n in chosen:
        if n in default:
            continue
        if n in EXCLUDED:
            notes.append(f"skipped {n}: {EXCLUDED[n]}")
        else:
            default.append(n)
    return names, default, notes


def pick_params(text: str | None, names: dict[str, str], default: list[str]) -> list[str]:
    """The parameters to study: ``text`` (comma-separated) or the default list."""
    if text is None:
        return list(default)
    out = [s.strip() for s in text.split(",") if s.strip()]
    if not out:
        raise UsageError("--params is empty")
    for n in out:
        if n not in names:
            close = difflib.get_close_matches(n, list(names), n=5, cutoff=0.5)
            order = close + [m for m in default if m not in close]
            raise UsageError(f"unknown parameter {n!r}; valid (closest first, then the "
                             f"default list): {', '.join(order)} (or any float constant of "
                             "params.py)")
    return out


# --- Worker (fresh process, perturbed model) ---------------------------------------------


def _kpa(v: float | None) -> float | None:
    return None if v is None else v / 1e3


def find_edge(grasped: Callable[[float], tuple[bool, str]], inside_m: float,
              outside_m: float, tol_m: float) -> dict[str, Any]:
    """Bisects for a window edge between a grasped size and a not-grasped one [m].

    The bracket moves outward (away from the window, or into it) by `BRACKET_M` while its
    ends are on the wrong sides, at most `MAX_WIDEN` times. The edge is the midpoint of the
    final bracket (as `measure_edges` puts it midway between neighbouring sizes).
    """
    step = BRACKET_M if outside_m > inside_m else -BRACKET_M
    trials = 0

    seen: set[str] = set()

    def run(size: float) -> tuple[bool, str]:
        nonlocal trials
        trials += 1
        ok, outcome = grasped(size)
        seen.add(outcome)
        return ok, outcome

    ok_in, _ = run(inside_m)
    for _ in range(MAX_WIDEN):
        if ok_in:
            break
        outside_m, inside_m = inside_m, inside_m - step
        ok_in, _ = run(inside_m)
    ok_out, out_outcome = run(outside_m)
    for _ in range(MAX_WIDEN):
        if not ok_out:
            break
        inside_m, outside_m = outside_m, max(outside_m + step, 1e-3)
        ok_out, out_outcome = run(outside_m)
    if not ok_in or ok_out:
        return {"edge_mm": None, "trials": trials,
                "note": "no grasped/not-grasped bracket within "
                        f"{MAX_WIDEN * BRACKET_M * 1e3:g} mm of the nominal edge (outcomes: "
                        f"{', '.join(sorted(seen))})"}
    while abs(outside_m - inside_m) > tol_m * (1 + 1e-9):
        mid = 0.5 * (inside_m + outside_m)
        ok, outcome = run(mid)
        if ok:
            inside_m = mid
        else:
            outside_m, out_outcome = mid, outcome
    return {"edge_mm": round(0.5 * (inside_m + outside_m) * 1e3, 6), "trials": trials,
            "inside_mm": round(inside_m * 1e3, 6), "outside_mm": round(outside_m * 1e3, 6),
            "outside_outcome": out_outcome}


def compute_figures(objects: Sequence[str], bench_blocks: Sequence[str],
                    edge_gaps_m: Sequence[float], edge_tol_m: float) -> dict[str, Any]:
    """The headline figures of the model this process imported (its overrides applied)."""
    from bistable_gripper.exceptions import BistableGripperError
    from bistable_gripper.task.objects import PAPER_GAPS, PAPER_OBJECTS, parametric_object
    from bistable_gripper.task.trial import TrialConfig, run_trial

    out: dict[str, Any] = {"objects": {}, "bench": {}, "edges": {}}
    for name in objects:
        try:
            r = run_trial(TrialConfig(obj=PAPER_OBJECTS[name], gap_m=PAPER_GAPS[name],
                                      record=False))
            out["objects"][name] = {
                "outcome": r.outcome, "hold_kpa": _kpa(r.hold_pressure_pa),
                "peak_kpa": _kpa(r.peak_pressure_pa), "snap_s": r.snap_duration_s}
        except BistableGripperError as e:
            out["objects"][name] = {"outcome": "error", "error": f"{type(e).__name__}: {e}"}
    if bench_blocks:
        from bistable_gripper.task.syringe_bench import BenchConfig, run_bench

        for block in bench_blocks:
            try:
                b = run_bench(BenchConfig(block=block))
                out["bench"][block] = {"reading_kpa": _kpa(b.pressure_at_reading_pa)}
            except BistableGripperError as e:
                out["bench"][block] = {"error": f"{type(e).__name__}: {e}"}
    for gap in edge_gaps_m:
        def grasped(size: float, gap: float = gap) -> tuple[bool, str]:
            try:
                r = run_trial(TrialConfig(obj=parametric_object("cylinder", size), gap_m=gap,
                                          record=False))
            except BistableGripperError as e:
                return False, f"error ({type(e).__name__})"
            return r.grasped, r.outcome
        lower = gap - WINDOW_WIDTH_M
        out["edges"][f"{gap * 1e3:g}"] = {
            "lower": find_edge(grasped, lower + BRACKET_M, lower - BRACKET_M, edge_tol_m),
            "upper": find_edge(grasped, gap - BRACKET_M, gap + BRACKET_M, edge_tol_m)}
    return out


def worker_main(name: str, factor: float, objects: Sequence[str], bench_blocks: Sequence[str],
                edge_gaps_m: Sequence[float], edge_tol_m: float) -> dict[str, Any]:
    """One worker's result: the perturbed value it saw and its figures."""
    t0 = time.perf_counter()
    expected = None if name == BASELINE else f"{name}*={factor!r}"
    if os.environ.get(ENV) != expected:
        if expected is None:
            os.environ.pop(ENV, None)
        else:
            os.environ[ENV] = expected
        if "bistable_gripper.params" in sys.modules:
            raise RuntimeError(f"{ENV} must be set before bistable_gripper is imported")
    from bistable_gripper import params

    if expected is not None and name not in params.OVERRIDES:
        raise RuntimeError(f"the override {expected!r} was not applied")
    value = getattr(params, name) if name != BASELINE else None
    res = compute_figures(objects, bench_blocks, edge_gaps_m, edge_tol_m)
    return {"name": name, "factor": factor,
            "value": list(value) if isinstance(value, tuple) else value,
            **res, "wall_s": round(time.perf_counter() - t0, 3)}


# --- Parent: run the workers, tabulate -----------------------------------------------------


def run_worker(name: str, factor: float, *, objects: Sequence[str],
               bench_blocks: Sequence[str] = (), edge_gaps_m: Sequence[float] = (),
               edge_tol_mm: float = 0.25, timeout_s: float = 1800.0) -> dict[str, Any]:
    """Runs one worker in a fresh process (``NAME*=FACTOR`` set) and returns its result.

    A failure comes back as ``{"name", "factor", "error"}``, never as an exception.
    """
    cmd = [sys.executable, "-m", MODULE, "--worker", name, repr(factor),
           "--objects", ",".join(objects) or "-", "--bench-blocks", ",".join(bench_blocks) or "-",
           "--edge-gaps-mm", ",".join(f"{g * 1e3:g}" for g in edge_gaps_m) or "-",
           "--edge-tol-mm", repr(edge_tol_mm)]
    res = _run_worker_once(cmd, name, factor, timeout_s)
    if "ModelError" in json.dumps(res):
        # Not a physics outcome: the process could not run the model at all (seen once in
        # 50 processes: a bad struct-offset discovery, `bistable_gripper.sim.native`, that
        # fails every trial of that process). One fresh process more, and it is recorded.
        first = json.dumps(res)[:300]
        res = _run_worker_once(cmd, name, factor, timeout_s)
        res["retried_after"] = first
    return res


def _run_worker_once(cmd: list[str], name: str, factor: float,
                     timeout_s: float) -> dict[str, Any]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
    env.pop(ENV, None)
    if name != BASELINE:
        env[ENV] = f"{name}*={factor!r}"
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return {"name": name, "factor": factor, "error": f"timed out after {timeout_s:g} s"}
    lines = p.stdout.strip().splitlines()
    if p.returncode == 0 and lines:
        try:
            res: dict[str, Any] = json.loads(lines[-1])
            return res
        except json.JSONDecodeError:
            pass
    err = (p.stderr.strip().splitlines() or [f"exit code {p.returncode}, no output"])[-1]
    return {"name": name, "factor": factor, "error": err,
            "wall_s": round(time.perf_counter() - t0, 3)}


def flatten(res: dict[str, Any]) -> dict[str, tuple[float | None, str]]:
    """Figure key -> (value, outcome or note) of one result."""
    out: dict[str, tuple[float | None, str]] = {}
    for obj, d in res.get("objects", {}).items():
        for fig in ("hold_kpa", "peak_kpa", "snap_s"):
            out[f"{fig}:{obj}"] = (d.get(fig), d.get("outcome", "error"))
    for block, d in res.get("bench", {}).items():
        out[f"bench_kpa:{block}"] = (d.get("reading_kpa"), "ok" if "error" not in d else "error")
    for gap, d in res.get("edges", {}).items():
        for side in ("lower", "upper"):
            e = d.get(side, {})
            out[f"{side}_mm:{gap}"] = (e.get("edge_mm"), "ok" if e.get("edge_mm") is not None
                                       else "none")
    return out


GROUPS = (("hold pressure, change [%]", "hold_kpa"), ("peak pressure, change [%]", "peak_kpa"),
          ("snap duration, change [%]", "snap_s"),
          ("bench reading [%], window edges of rigid cylinders [mm]",
           "bench_kpa lower_mm upper_mm"))
SHORT = {"centrifuge-tube": "centrifuge", "effervescent-tube": "effervescent",
         "biscuit-pack": "biscuit", "fish-oil-bottle": "fish-oil", "dragon-skin-30": "DS30",
         "ecoflex-00-30": "Eco00-30"}
UNIT = {"hold_kpa": "kPa", "peak_kpa": "kPa", "snap_s": "s", "bench_kpa": "kPa",
        "lower_mm": "mm", "upper_mm": "mm"}


def column_label(key: str) -> str:
    fig, what = key.split(":", 1)
    what = SHORT.get(what, what)
    if fig == "bench_kpa":
        return f"bench {what}"
    if fig in ("lower_mm", "upper_mm"):
        return f"{fig[:5]} {what}"
    return what


def change(key: str, base: tuple[float | None, str],
           new: tuple[float | None, str]) -> tuple[float | None, str]:
    """(numeric change or None, cell text) of one figure: % or, for edges, mm."""
    (b, _), (v, outcome) = base, new
    if v is None:
        return None, "—" if b is None else (outcome if outcome not in ("ok", "grasped")
                                            else "none")
    if b is None:
        return None, "new"
    if key.startswith(("lower_mm", "upper_mm")):
        d = v - b
        return d, f"{d:+.2f}"
    if b == 0:
        return None, f"{v:+.3g}abs"
    d = 100.0 * (v - b) / b
    return d, f"{d:+.1f}"


def value_text(v: Any) -> str:
    if isinstance(v, list | tuple):
        return "(" + ", ".join(f"{e:.3g}" for e in v) + ")"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def build_tables(baseline: dict[str, Any], rows: list[dict[str, Any]], markdown: bool,
                 edge_tol_mm: float | None = None) -> str:
    """The tables as text (or Markdown), one per figure group."""
    base = flatten(baseline)
    keys = list(base)
    out: list[str] = []
    for title, figs in GROUPS:
        cols = [k for k in keys if k.split(":")[0] in figs.split()]
        if not cols:
            continue
        header = ["parameter (value, source)"] + [column_label(k) for k in cols]
        brow = ["baseline"]
        for k in cols:
            v = base[k][0]
            brow.append("—" if v is None else f"{v:.3g} {UNIT[k.split(':')[0]]}"
                        if not k.startswith(("lower", "upper")) else f"{v:.2f} mm")
        body: list[list[str]] = []
        effects: list[list[float]] = []
        for row in rows:
            label = f"{row['name']} ({value_text(row['value'])}, {row['source']})"
            cells, mags = [], []
            for k in cols:
                parts, mag = [], 0.0
                for f in FACTORS:
                    r = row["results"].get(repr(f))
                    if r is None:
                        parts.append("skip")
                    elif "error" in r:
                        parts.append("error")
                    else:
                        d, text = change(k, base[k], flatten(r).get(k, (None, "missing")))
                        parts.append(text)
                        if d is not None:
                            mag = max(mag, abs(d))
                cells.append(" / ".join(parts))
                mags.append(mag)
            body.append([label, *cells])
            effects.append(mags)
        for j in range(len(cols)):
            top = max((m[j] for m in effects), default=0.0)
            if top <= 0:
                continue
            for i, m in enumerate(effects):
                if m[j] == top:
                    c = body[i][j + 1]
                    body[i][j + 1] = f"**{c}**" if markdown else f"*{c}"
        res = (f" (edges bisected to {edge_tol_mm:g} mm)"
               if edge_tol_mm is not None and "lower_mm" in figs else "")
        out.append(f"{'### ' if markdown else ''}{title}: -20 % / +20 %{res}")
        out.append("")
        table = [header, brow, *body]
        if markdown:
            out.append("| " + " | ".join(header) + " |")
            out.append("|" + "|".join("---" if i == 0 else "---:" for i in range(len(header)))
                       + "|")
            out.extend("| " + " | ".join(r) + " |" for r in table[1:])
        else:
            widths = [max(len(r[i]) for r in table) for i in range(len(header))]
            for r in table:
                out.append("  ".join(c.ljust(widths[i]) if i == 0 else c.rjust(widths[i])
                                     for i, c in enumerate(r)))
        out.append("")
    return "\n".join(out)


def build_parser() -> argparse.ArgumentParser:
    """``bistable-gripper sensitivity``'s arguments."""
    ap = Parser(prog="bistable-gripper sensitivity",
        description=__doc__.splitlines()[0] if __doc__ else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Each run is a fresh process with BISTABLE_GRIPPER_PARAMS=NAME*=FACTOR.")
    ap.add_argument("--params", metavar="A,B,...",
                    help="parameters to study (default: every chosen/fitted constant)")
    ap.add_argument("--jobs", type=int, default=2, help="workers run at a time (default 2)")
    ap.add_argument("--out", metavar="FILE.json", help="write every raw number here")
    ap.add_argument("--markdown", action="store_true", help="print the tables as Markdown")
    ap.add_argument("--doc", metavar="FILE.md",
                    help="write the tables as a result page (how it was made on top; "
                         "docs/sensitivity.md is the documentation's) instead of printing")
    ap.add_argument("--no-bench", action="store_true", help="leave out the syringe bench")
    ap.add_argument("--objects", metavar="A,B,...",
                    help="paper objects (default: all six; '-' for none)")
    ap.add_argument("--edge-tol-mm", type=float, default=None,
                    help="bisection tolerance of the window edges [mm] (default 0.25)")
    ap.add_argument("--no-edges", action="store_true", help="leave out the window edges")
    ap.add_argument("--quick", action="store_true",
                    help=f"{len(QUICK_PARAMS)} parameters, {len(QUICK_OBJECTS)} objects, no "
                         "bench, edges to 1 mm (development)")
    ap.add_argument("--timeout-s", type=float, default=1800.0, help="per worker (default 1800)")
    ap.add_argument("--worker", nargs=2, metavar=("NAME", "FACTOR"), help=argparse.SUPPRESS)
    ap.add_argument("--bench-blocks", help=argparse.SUPPRESS)
    ap.add_argument("--edge-gaps-mm", help=argparse.SUPPRESS)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    def csv(text: str | None) -> list[str]:
        return [s.strip() for s in (text or "").split(",") if s.strip() and s.strip() != "-"]

    try:
        if args.jobs < 1:
            raise UsageError(f"--jobs={args.jobs} must be at least 1")
        tol = args.edge_tol_mm if args.edge_tol_mm is not None else 1.0 if args.quick else 0.25
        if not (math.isfinite(tol) and 0.01 <= tol <= 10.0):
            raise UsageError(f"--edge-tol-mm={tol:g} must be in [0.01, 10]")
        if args.worker is not None:
            name, factor_text = args.worker
            try:
                factor = float(factor_text)
            except ValueError:
                raise UsageError(f"factor {factor_text!r} is not a number") from None
            gaps = [float(g) * 1e-3 for g in csv(args.edge_gaps_mm)]
            res = worker_main(name, factor, csv(args.objects), csv(args.bench_blocks), gaps,
                              tol * 1e-3)
            print(json.dumps(res))
            return 0

        params = load_params()
        from bistable_gripper.task.objects import PAPER_OBJECTS

        names, default, notes = candidates(params)
        quick = [n for n in QUICK_PARAMS if n in names] or default[:2]
        chosen = pick_params(args.params, names, quick if args.quick else default)
        objects = (csv(args.objects) if args.objects is not None
                   else [o for o in QUICK_OBJECTS if o in PAPER_OBJECTS] or list(PAPER_OBJECTS)[:2]
                   if args.quick else list(PAPER_OBJECTS))
        for o in objects:
            if o not in PAPER_OBJECTS:
                raise UsageError(f"unknown paper object {o!r}; valid: {', '.join(PAPER_OBJECTS)}")
        blocks = [] if args.no_bench or args.quick else list(BENCH_BLOCKS)
        gaps = [] if args.no_edges else list(EDGE_GAPS_M)
        doc = None
        if args.doc is not None:
            from bistable_gripper.exceptions import ConfigError
            from bistable_gripper.interfaces.paths import check_output_path

            try:
                doc = check_output_path("--doc", args.doc, (".md",))
            except ConfigError as exc:
                raise UsageError(str(exc)) from None
    except UsageError as e:
        print(f"bistable-gripper sensitivity: error: {e}", file=sys.stderr)
        return 2

    for n in notes:
        print(f"note: {n}", file=sys.stderr)
    jobs: list[tuple[str, float]] = [(BASELINE, 1.0)]
    rows: list[dict[str, Any]] = []
    for n in chosen:
        value = getattr(params, n)
        row: dict[str, Any] = {"name": n, "source": names[n],
                               "value": list(value) if isinstance(value, tuple) else value,
                               "results": {}, "notes": []}
        for f in FACTORS:
            lo, hi = BOUNDS.get(n, (-math.inf, math.inf))
            vals = value if isinstance(value, tuple) else (value,)
            if not all(lo < v * f < hi for v in vals):
                msg = f"x{f:g} skipped: {value_text(value)} x {f:g} leaves ({lo:g}, {hi:g})"
                row["notes"].append(msg)
                print(f"note: {n} {msg}", file=sys.stderr)
                continue
            jobs.append((n, f))
        rows.append(row)

    results: dict[tuple[str, float], dict[str, Any]] = {}
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futs = {pool.submit(run_worker, n, f, objects=objects, bench_blocks=blocks,
                            edge_gaps_m=gaps, edge_tol_mm=tol, timeout_s=args.timeout_s): (n, f)
                for n, f in jobs}
        for done, fut in enumerate(as_completed(futs), 1):
            n, f = futs[fut]
            try:
                res = fut.result()
            except Exception as e:  # a failure to run it at all: a row, not a crash
                res = {"name": n, "factor": f, "error": f"{type(e).__name__}: {e}"}
            results[(n, f)] = res
            status = f"error: {res['error']}" if "error" in res else "ok"
            if "retried_after" in res:
                status += " (retried once after a ModelError)"
            print(f"[{done:3d}/{len(jobs)}] {n} x{f:g}: {status} "
                  f"({res.get('wall_s', 0):.1f} s; {time.perf_counter() - t0:.0f} s elapsed)",
                  file=sys.stderr, flush=True)
    baseline = results[(BASELINE, 1.0)]
    for row in rows:
        for f in FACTORS:
            if (row["name"], f) in results:
                row["results"][repr(f)] = results[(row["name"], f)]
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            json.dump({"factors": FACTORS, "objects": objects, "bench_blocks": blocks,
                       "edge_gaps_mm": [g * 1e3 for g in gaps], "edge_tol_mm": tol,
                       "baseline": baseline, "params": rows, "notes": notes,
                       "wall_s": round(time.perf_counter() - t0, 1)}, fh, indent=1)
    if "error" in baseline:
        print(f"bistable-gripper sensitivity: error: the baseline failed: {baseline['error']}",
              file=sys.stderr)
        return 1
    tables = build_tables(baseline, rows, args.markdown or doc is not None,
                          tol if gaps else None)
    if doc is None:
        print(tables)
        return 0
    from bistable_gripper.tools.pages import write_page

    line = " ".join(["bistable-gripper sensitivity", *(argv if argv is not None
                                                         else sys.argv[1:])])
    write_page(doc, "Sensitivity of the headline figures (±20 %)", line, DOC_INTRO + tables,
               time.perf_counter() - t0)
    print(f"bistable-gripper sensitivity: wrote {doc}", file=sys.stderr)
    return 0


#: What a sensitivity page's cells mean (its opening paragraph).
DOC_INTRO = (
    "Each chosen and fitted constant of `params.py` at 0.8 and 1.2 times its value, each "
    "run a fresh process with `BISTABLE_GRIPPER_PARAMS=NAME*=FACTOR` (the module's own "
    "lines recompute what follows from it, so a derived mass or area follows its inputs). "
    "Cells: the relative change at −20 % / +20 % (window edges: the absolute change in mm, "
    "bisected to the page's tolerance); bold marks each column's largest. "
    "`TRIAL_AIR_FRACTION` is fitted to its bound, 0, so ±20 % of it is nothing; `PAD_MASS` "
    "and `CONTACT_PAD_MASS` are derived from the geometry and varied as masses.\n\n")


if __name__ == "__main__":
    sys.exit(main())
