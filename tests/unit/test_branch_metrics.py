"""Branch metrics against hand-made logs on a three-lane chain."""

from __future__ import annotations

import math

import numpy as np

from sim.outputs.branch_metrics import branch_metrics

CHAIN = ("a", ":j", "b")
STARTS = (0.0, 100.0, 110.0)
ROADS = ("A", ":J", "B")
TRUTH_T = np.array([0.0, 30.0])
TRUTH_POS = np.array([0.0, 300.0])  # 10 m/s


def metrics(best, committed):
    """Committed lanes given as lane ids: their roads are the upper-cased ids."""
    committed = [c.upper() for c in committed]
    t = np.arange(len(best)) * 3.0  # every 30 m
    return branch_metrics(t, np.array(best, object), np.array(committed, object), TRUTH_T,
                          TRUTH_POS, CHAIN, STARTS, ROADS, fork_m=100.0)


def test_right_all_along_but_late_at_the_junction() -> None:
    # at 120 m the truth is 10 m into b: the estimate on the junction lane is off the true lane
    m = metrics(["a"] * 4 + [":j"] + ["b"] * 5, ["a"] * 4 + [""] + ["b"] * 5)
    assert m["exit_correct"] == 1.0 and m["true_lane_share"] == 0.9
    assert m["wrong_branch_distance_m"] == 0.0
    assert m["commit_distance_m"] == 50.0  # committed at 150 m, the fork at 100 m


def test_a_wrong_branch_then_the_true_one() -> None:
    best = ["a"] * 4 + ["x", "x", "b", "b", "b", "b"]
    m = metrics(best, best)
    assert m["wrong_branch_distance_m"] == 60.0
    assert m["commit_distance_m"] == 80.0
    assert m["true_lane_share"] == 0.8


def test_never_on_the_true_branch() -> None:
    m = metrics(["a"] * 4 + ["x"] * 6, ["a"] * 4 + ["x"] * 6)
    assert m["exit_correct"] == 0.0 and math.isnan(m["commit_distance_m"])


def test_the_lane_before_counts_near_the_boundary_only() -> None:
    t = np.array([10.2, 11.5])  # 102 m and 115 m: 2 m and 15 m past the start of :j / b
    m = branch_metrics(t, np.array(["a", ":j"], object), np.array(["A", ":J"], object),
                       TRUTH_T, TRUTH_POS, CHAIN, STARTS, ROADS, fork_m=100.0)
    assert m["true_lane_share"] == 0.5
