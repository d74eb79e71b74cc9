"""The benchmark's result page (docs/benchmarks_results.md): `run_benchmarks`' figures as
Markdown tables, each with its target."""

from __future__ import annotations

from typing import Any

__all__ = ["benchmark_page"]


def benchmark_page(out: dict[str, Any]) -> str:
    """The result page's body (Markdown) for `run_benchmarks`' output."""
    def f(v: Any, fmt: str = ".2f") -> str:
        return "-" if v is None else format(v, fmt)

    d = out["work_precision"]["default"]
    env = out.get("env", {})
    lay = out.get("layout", {})
    rows = [
        ("`plugin_step_ratio`: mid-grasp `mj_step` with the compiled callback over the same "
         "steps with its forces held fixed (implicitfast / RK4 / derived law)",
         f"{f(out['plugin_step_ratio'])} / {f(out['plugin_step_ratio_rk4'])} / "
         f"{f(out['plugin_step_ratio_derived'])}", "≤ 1.10"),
        ("`trial_vs_physics_ratio`: a default trial (scene reused) over bare `mj_step` for "
         "its steps; caches cleared", f"{f(out['trial_vs_physics_ratio'])}; "
         f"{f(out['trial_vs_physics_ratio_cold'])}", "≤ 1.3"),
        ("`rk4_trial_ratio`: an RK4 trial over an implicitfast one", f(out["rk4_trial_ratio"]),
         "≤ 5"),
        ("`observer_ratio`: a trial whose observer reads the state every step over one "
         "without", f(out["observer_ratio"]), "≤ 1.5"),
        ("`recorded_trial_ratio`: a recorded trial over the same on the visual scene",
         f(out["recorded_trial_ratio"]), ""),
        ("`adaptive_speedup`: a default trial (adaptive policy, arm collisions off, table "
         "a plane, no constraint islands) over the same trial as before (fixed 0.25 ms "
         "step, arm collisions on, table a box, islands); each change alone: the policy; "
         "the arm's collisions off; the plane; the islands off",
         f"{f(out['adaptive_speedup'], '.3f')}; {f(out['policy_alone_ratio'])}; "
         f"{f(out['arm_collisions_off_ratio'])}; {f(out['table_plane_ratio'])}; "
         f"{f(out['islands_off_ratio'])}", "≤ 0.30"),
        ("steps per default trial: adaptive, fixed",
         f"{out['steps_per_trial']['adaptive']}, {out['steps_per_trial']['fixed']}", ""),
        ("`realtime_factor`: simulated over wall time, default trial (adaptive); fixed; "
         "the trial as before (`adaptive_speedup`'s baseline, this run's machine speed)",
         f"{f(out['realtime_factor'], '.1f')}; {f(out['realtime_factor_fixed'], '.1f')}; "
         f"{f(out.get('realtime_factor_baseline'), '.1f')}", "≥ 50"),
        ("`suite_seconds`: the 180-trial suite on every core; `suite_speedup` 1 over 2 "
         "workers; `suite_ratio`: over the same suite as before (`adaptive_speedup`'s "
         "baseline trial), next in this run",
         f"{f(out.get('suite_seconds'), '.1f')} s; {f(out.get('suite_speedup'))}; "
         f"{f(out.get('suite_ratio'), '.3f')}", "≤ 10 s"),
        (f"default ({d['timestep_ms']:g} ms {d['integrator']} {d['circuit_variant']}): worst "
         "error over the paper objects against 1/16 of the step, hold / peak / snap",
         f"{100 * d['hold_error_rel']:.2f} / {100 * d['peak_error_rel']:.2f} / "
         f"{100 * d['snap_error_rel']:.2f} %", "1 / 1 / 2 %"),
        ("the standard suite's outcomes against the reference suite",
         "all equal" if out["suite_outcomes"]["outcomes_match"] else
         f"{len(out['suite_outcomes'].get('mismatches', []))} differ", "all equal"),
        ("wall time against simulated hold: slope, r²",
         f"{1e3 * out['hold_scaling']['slope_s_per_s']:.1f} ms/s, "
         f"{out['hold_scaling']['r2']:.4f}", "linear"),
        ("dm_env: a control step over its bare physics (IK aside; DLS mapping), fixed policy",
         f"{f(env.get('ratio_ik_aside'))}; {f(env.get('ratio_dls'))}", "≤ 1.3; ≤ 2"),
        ("dm_env: control steps per second, adaptive / fixed (their ratio)",
         f"{f(env.get('env_steps_per_s_adaptive'), '.0f')} / "
         f"{f(env.get('env_steps_per_s_fixed'), '.0f')} "
         f"({f(env.get('env_adaptive_speedup'))})", "≥ 1.5×"),
        ("start-up, fresh process, warm caches: `--help`; a first `trial` end to end [s]",
         f"{f(out.get('startup', {}).get('help_s'))}; "
         f"{f(out.get('startup', {}).get('first_trial_s'))}", "≤ 0.5; ≤ 1.5"),
        ("struct layouts: derive and verify (once per process); a bind's check [ms]",
         f"{f(lay.get('derive_verify_ms'))}; {f(lay.get('bind_check_ms'), '.3f')}",
         "bind ≤ 50 ms"),
    ]
    table = ["| figure | measured | target |", "|---|---|---|",
             *(f"| {a} | {b} | {c} |" for a, b, c in rows)]
    wp = ["| policy | step [ms] | integrator | circuit | status | wall [s] | steps | hold | "
          "peak | snap |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in out["work_precision"]["rows"]:
        def e(k: str, r: dict[str, Any] = r) -> str:
            v = r.get(k)
            return "-" if v is None else f"{100 * v:.2f} %"
        wp.append(f"| {r['step_policy']} | {r['timestep_ms']:g} | {r['integrator']} | "
                  f"{r['circuit_variant']} | {r['status']} | {r.get('wall_time_s', 0.0):.2f} | "
                  f"{r.get('steps', '-')} | {e('hold_error_rel')} | {e('peak_error_rel')} | "
                  f"{e('snap_error_rel')} |")
    pb = ["| policy | part | simulated [s] | simulated share | steps | wall share | µs/step |",
          "|---|---|---|---|---|---|---|"]
    for policy, b in out.get("phase_budget", {}).items():
        for part in ("phases", "kinds"):
            for name, v in b[part].items():
                pb.append(f"| {policy} | {part[:-1]} {name} | {v['sim_s']:.3f} | "
                          f"{v['sim_share']:.1f} % | {v['steps']} | {v['wall_share']:.1f} % | "
                          f"{v['us_per_step']:.1f} |")
        pb.append(f"| {policy} | set-up and planning | | | | {1e3 * b['setup_s']:.1f} ms | |")
    mode = "quick" if out.get("quick") else "full"
    return ("Every figure a ratio or a median measured in one process against its baseline "
            f"({mode} mode; the machine is shared: read ratios). What each measures and "
            "why the misses miss: [Benchmarks](benchmarks.md).\n\n" + "\n".join(table)
            + "\n\n## Work against precision\n\nWall time and worst relative error over "
            "the paper objects against a reference at 1/16 of the default step:\n\n"
            + "\n".join(wp) + "\n\n## Where a trial's time goes\n\nThe default trial (centrifuge "
            "tube, 40 mm) under each step policy, per script phase and per kind of step "
            "(`phase_budget`):\n\n" + "\n".join(pb) + "\n")
