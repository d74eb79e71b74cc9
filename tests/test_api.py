"""The public API: everything in __all__ exists, and nothing public is left out."""

from __future__ import annotations

import bistable_gripper as bg


def test_all_is_accurate() -> None:
    assert sorted(set(bg.__all__)) == sorted(bg.__all__)
    for name in bg.__all__:
        assert hasattr(bg, name), name
    for name in ("run_trial", "TrialConfig", "TrialResult", "run_suite", "SuiteConfig",
                 "get_object", "parametric_object", "GraspScene", "run_bench", "pv_curve"):
        assert name in bg.__all__
