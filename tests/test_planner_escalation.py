"""Before "no path" the planner samples again, more densely, within a stated budget."""

import json

import numpy as np

from parallelgrasp.cli import main
from parallelgrasp.manipulation import planner
from parallelgrasp.manipulation.planner import ESCALATION, SAMPLE_BUDGET, plan_path

from .builders import paper_hand

# two feasible poses whose straight path leaves the feasible workspace (test_manipulation's)
START, GOAL = [-0.6996, 0, 0.7144, 0, 0, 0], [0.3274, 0.1608, 0.2381, 0, 0, 0]


def test_a_roadmap_too_sparse_to_join_the_ends_is_sampled_again():
    # 10 samples give a roadmap of 7 feasible poses that does not join the ends (seed 0);
    # the planner escalates instead of answering "no path"
    path = plan_path(paper_hand(), START, GOAL, steps=50, samples=10, seed=0)
    assert path.reached and path.planner == "sampling"
    attempts = path.search_attempts
    assert len(attempts) >= 2
    assert [a["samples"] for a in attempts] == [10 * ESCALATION**i for i in range(len(attempts))]
    assert [a["seed"] for a in attempts] == list(range(len(attempts)))
    assert sum(a["samples"] for a in attempts) <= SAMPLE_BUDGET * 10
    np.testing.assert_allclose(path.poses[[0, -1]], [START, GOAL], atol=0)


def test_no_path_says_every_round_it_tried(monkeypatch):
    # a roadmap that never joins the ends: every round of the budget is tried, then named
    calls = []

    def never(hand, start, goal, conditions, bound, samples, seed):
        calls.append(samples)
        return None, samples // 2

    monkeypatch.setattr(planner, "roadmap_path", never)
    path = plan_path(paper_hand(), START, GOAL, steps=50, samples=10)
    assert not path.reached
    assert calls == [10, 40, 160] and sum(calls) <= SAMPLE_BUDGET * 10
    assert "10 (5 feasible), 40 (20 feasible), 160 (80 feasible) samples" in path.blocked_by


def test_the_command_reports_the_rounds(capfd):
    argv = ["manipulate", "--from", *map(str, START), "--to", *map(str, GOAL), "--steps", "50",
            "--samples", "10"]  # fmt: skip
    assert main(argv) == 0
    text = capfd.readouterr().out
    assert "found after escalating the search: 10 samples" in text
    assert main([*argv, "--json"]) == 0
    data = json.loads(capfd.readouterr().out)
    assert [a["samples"] for a in data["search_attempts"]][:2] == [10, 40]


def test_a_map_whose_ends_are_not_joined_is_refined(monkeypatch, capfd):
    # plan_on_map stood in by one that joins the ends only on a map of 9 or more per axis:
    # the command maps again at 2 r - 1 (5 -> 9) and says what it tried
    import dataclasses

    from parallelgrasp.commands import manipulate

    seen = []
    real = manipulate.plan_on_map

    def only_fine(hand, result, start, goal, max_step, shortcut_path):
        seen.append(result.slice.grid_shape[0])
        path = real(hand, result, start, goal, max_step, shortcut_path=shortcut_path)
        if result.slice.grid_shape[0] < 9:
            return dataclasses.replace(path, reached=False, blocked_by="not connected")
        return path

    monkeypatch.setattr(manipulate, "plan_on_map", only_fine)
    home, goal = ["0", "0", "1.15", "0", "0", "0"], ["0", "0", "1.15", "0", "0.2", "0.1"]
    argv = ["manipulate", "--from", *home, "--to", *goal, "--map", "orientation",
            "--map-resolution", "5", "--json"]  # fmt: skip
    assert main(argv) == 0
    data = json.loads(capfd.readouterr().out)
    assert seen == [5, 9] and data["reached"] is True
    assert [a["resolution"] for a in data["search_attempts"]] == [5, 9]
