"""Benchmarks: run time against error, measured in one process against a baseline.

Every figure is a ratio or a median over repeats, measured on this machine in the same
process as its baseline (machines here are shared and noisy):

* ``plugin_step_ratio``: time per step of the grasp scene stepped from a saved mid-grasp
  state (pads on the object) with the gripper plugin, over the same scene and states
  stepped with the plugin's forces held fixed and no callback;
* ``trial_vs_physics_ratio``: a whole trial's wall time (build, plan, simulate; caches
  cleared) over bare stepping of the same scene for the same number of steps;
* ``realtime_factor``: simulated over wall time of a default trial (scene reused);
* ``suite_seconds`` and ``suite_speedup``: the standard 180-trial suite on all cores, and
  a subset's wall time on 1 worker over 2 workers;
* ``work_precision``: per timestep, integrator and circuit variant, the wall time and the
  relative errors of hold and peak pressure, snap duration and final object height
  against a reference at 1/16 of the default timestep, on the paper objects;
* ``hold_scaling``: wall time against simulated hold time, with a linear fit.
"""

from __future__ import annotations

import copy
import math
import os
import statistics
import time
from typing import Any

import mujoco
import numpy as np

from bistable_gripper import params
from bistable_gripper.exceptions import DivergenceError
from bistable_gripper.objects import PAPER_GAPS, PAPER_OBJECTS, get_object
from bistable_gripper.plugin import ControlDispatcher
from bistable_gripper.stability import StabilityError
from bistable_gripper.suite import SuiteConfig, run_suite
from bistable_gripper.trial import GraspTrial, Phase, TrialConfig, clear_caches, run_trial

__all__ = ["run_benchmarks"]

def _default(name: str = "centrifuge-tube", **kw: Any) -> TrialConfig:
    return TrialConfig(obj=get_object(name), gap_m=PAPER_GAPS[name], record=False, **kw)


def plugin_step_ratio(steps: int = 2000, repeats: int = 7) -> dict[str, float]:
    """Per-step cost of the plugin from a saved mid-grasp state (median of repeats)."""
    trial = GraspTrial(_default())
    m, d = trial.scene.model, trial.scene.data
    with ControlDispatcher() as dispatch:
        dispatch.add(trial.plugin)
        while trial.phase is not Phase.HOLD:
            trial.step()
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    circuit = copy.deepcopy(trial.circuit)
    ctrl = d.ctrl.copy()
    with_cb, without = [], []
    for _ in range(repeats):
        mujoco.mj_setState(m, d, state, spec)
        trial.plugin.circuit = copy.deepcopy(circuit)
        trial.plugin._last_time = None
        trial.circuit = trial.plugin.circuit
        with ControlDispatcher() as dispatch:
            dispatch.add(trial.plugin)
            t0 = time.perf_counter()
            for _ in range(steps):
                mujoco.mj_step(m, d)
            with_cb.append((time.perf_counter() - t0) / steps)
        mujoco.mj_setState(m, d, state, spec)
        d.ctrl[:] = ctrl  # the plugin's forces at the saved state, held fixed
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        without.append((time.perf_counter() - t0) / steps)
    ratios = [a / b for a, b in zip(with_cb, without, strict=True)]
    return {"plugin_step_ratio": statistics.median(ratios),
            "step_us_with_plugin": statistics.median(with_cb) * 1e6,
            "step_us_fixed_forces": statistics.median(without) * 1e6}


def trial_vs_physics() -> dict[str, float]:
    """A whole trial (build, plan, simulate, caches cleared) over bare stepping."""
    cfg = _default()
    clear_caches()
    t0 = time.perf_counter()
    res = run_trial(cfg)
    whole = time.perf_counter() - t0
    sc = GraspTrial(cfg).scene  # the cached scene, placed, the arm at its pre-grasp pose
    m, d = sc.model, sc.data
    t0 = time.perf_counter()
    for _ in range(res.steps):
        mujoco.mj_step(m, d)
    bare = time.perf_counter() - t0
    t0 = time.perf_counter()
    warm = run_trial(cfg)
    reused = time.perf_counter() - t0
    return {"trial_vs_physics_ratio": whole / bare, "trial_wall_s": whole,
            "bare_physics_s": bare, "steps": res.steps,
            "realtime_factor": warm.sim_time_s / reused, "trial_reused_wall_s": reused}


def suite_timing(quick: bool) -> dict[str, float]:
    """The standard suite on all cores, and the 1 -> 2 worker speed-up of a subset."""
    out: dict[str, float] = {}
    if not quick:
        t0 = time.perf_counter()
        run_suite(SuiteConfig(workers=os.cpu_count() or 1))
        out["suite_seconds"] = time.perf_counter() - t0
    sub = SuiteConfig(gaps_m=(0.040,), shapes=("box", "sphere"), materials=("rigid",),
                      sizes_m=tuple(s * 1e-3 for s in (17, 22, 27, 32, 37, 42)))
    t1 = time.perf_counter()
    run_suite(SuiteConfig(**{**sub.__dict__, "workers": 1}))
    one = time.perf_counter() - t1
    t2 = time.perf_counter()
    run_suite(SuiteConfig(**{**sub.__dict__, "workers": 2}))
    two = time.perf_counter() - t2
    out.update(suite_speedup=one / two, subset_one_worker_s=one, subset_two_workers_s=two)
    return out


def _figures(cfg: TrialConfig) -> tuple[dict[str, float | None], float, str]:
    t0 = time.perf_counter()
    r = run_trial(cfg)
    wall = time.perf_counter() - t0
    return ({"hold": r.hold_pressure_pa, "peak": r.peak_pressure_pa,
             "snap": r.snap_duration_s, "height": r.lift_height_m}, wall, r.outcome)


def _rel(a: float | None, b: float | None) -> float | None:
    if a is None or b is None or b == 0:
        return None
    return abs(a - b) / abs(b)


def work_precision(quick: bool) -> dict[str, Any]:
    """Wall time and relative errors per setting against a 1/16-timestep reference."""
    names = ("centrifuge-tube", "paper-cup") if quick else tuple(PAPER_OBJECTS)
    h0 = params.TIMESTEP
    ref = {n: _figures(_default(n, timestep_s=h0 / 16))[0] for n in names}
    timesteps = (0.5e-3, 1e-3, 2e-3) if quick else (0.25e-3, 0.5e-3, 1e-3, 2e-3, 4e-3, 8e-3)
    rows = []
    for h in timesteps:
        for integ in ("implicitfast", "rk4", "discrete"):
            for variant in ("tubes", "single-node"):
                row: dict[str, Any] = {"timestep_ms": h * 1e3, "integrator": integ,
                                       "circuit_variant": variant}
                errs: dict[str, list[float]] = {k: [] for k in ("hold", "peak", "snap",
                                                                 "height")}
                wall = 0.0
                outcomes_match = True
                try:
                    for n in names:
                        fig, w, outcome = _figures(_default(n, timestep_s=h, integrator=integ,
                                                            circuit_variant=variant))
                        wall += w
                        outcomes_match &= outcome == "grasped"
                        for k in errs:
                            e = _rel(fig[k], ref[n][k])
                            if e is not None:
                                errs[k].append(e)
                    row.update(status="ran", wall_time_s=wall, outcomes_match=outcomes_match,
                               **{f"{k}_error_rel": (max(v) if v else None)
                                  for k, v in errs.items()})
                except StabilityError as exc:
                    row.update(status="refused", reason=str(exc))
                except DivergenceError as exc:
                    row.update(status="diverged", reason=str(exc))
                rows.append(row)
    default = next(r for r in rows if r["timestep_ms"] == h0 * 1e3
                   and r["integrator"] == "implicitfast" and r["circuit_variant"] == "tubes")
    return {"objects": list(names), "reference_timestep_ms": h0 / 16 * 1e3, "rows": rows,
            "default": default}


def hold_scaling(holds: tuple[float, ...] = (0.5, 2.0, 4.0, 8.0)) -> dict[str, Any]:
    """Wall time of a trial against its simulated hold, least-squares line."""
    walls = []
    for hold in holds:
        run_trial(_default(hold_time_s=hold))  # warm
        t0 = time.perf_counter()
        run_trial(_default(hold_time_s=hold))
        walls.append(time.perf_counter() - t0)
    slope, intercept = np.polyfit(holds, walls, 1)
    pred = slope * np.asarray(holds) + intercept
    ss_res = float(np.sum((np.asarray(walls) - pred) ** 2))
    ss_tot = float(np.sum((np.asarray(walls) - np.mean(walls)) ** 2))
    return {"hold_s": list(holds), "wall_s": walls, "slope_s_per_s": float(slope),
            "intercept_s": float(intercept), "r2": 1.0 - ss_res / ss_tot if ss_tot else 1.0}


def run_benchmarks(quick: bool = False) -> dict[str, Any]:
    """Every benchmark; the JSON of ``bistable-gripper bench``."""
    t0 = time.perf_counter()
    out: dict[str, Any] = {}
    out.update(plugin_step_ratio(steps=500 if quick else 2000, repeats=5 if quick else 7))
    out.update(trial_vs_physics())
    out.update(suite_timing(quick))
    out["work_precision"] = work_precision(quick)
    out["hold_scaling"] = hold_scaling((0.5, 2.0, 4.0) if quick else (0.5, 2.0, 4.0, 8.0))
    out["quick"] = quick
    out["mujoco_version"] = mujoco.__version__
    out["bench_wall_s"] = time.perf_counter() - t0
    return {k: (round(v, 6) if isinstance(v, float) and math.isfinite(v) else v)
            for k, v in out.items()}
