"""``indices --actuator-model``: the stability margin as an index and the stable count."""

import json

import numpy as np

from parallelgrasp.cli import main
from parallelgrasp.indices import workspace_indices
from parallelgrasp.workspace import make_slice, map_workspace

from .builders import paper_hand

BASES_HELD = "position,force,position,force,position,force"
SLICE = ["position", "--resolution", "15"]


def run_json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_indices_stable_count_is_the_workspace_s(capsys):
    flags = [*SLICE, "--actuator-model", BASES_HELD]
    indices = run_json(capsys, "indices", *flags)
    workspace = run_json(capsys, "workspace", *flags)
    assert 0 < indices["stable_count"] < indices["feasible_count"]
    for key in ("stable_count", "stable_percent", "actuator_model", "length_scale"):
        assert indices[key] == workspace[key], key
    margin = indices["indices"]["stability_margin"]
    assert margin["min"] < 0 < margin["max"]  # stable and unstable grasps both
    assert indices["spearman"]["stability_margin"]["rho"] is not None
    plain = run_json(capsys, "indices", *SLICE)
    assert "stability_margin" not in plain["indices"] and "stable_count" not in plain


def test_per_grasp_margin_and_stable_follow_the_map():
    hand = paper_hand()
    result = map_workspace(hand, make_slice(hand, "position", 15), actuator_model=BASES_HELD)
    indices = workspace_indices(result)
    rows = np.searchsorted(result.grasps.indices, result.stable_indices)
    assert np.array_equal(indices.stability_margin[rows], result.stability.margin)
    others = np.setdiff1d(np.arange(len(indices)), rows)
    assert np.isnan(indices.stability_margin[others]).all()  # only feasible grasps have one
    assert np.array_equal(indices.stable, result.stable[result.grasps.indices])
    # the paper's hand is symmetric (a force at the centre): stable exactly where positive
    assert np.array_equal(indices.stable[rows], indices.stability_margin[rows] > 0)
    assert indices.summary()["stable_count"] == result.stable_count


def test_indices_text_has_the_margin_row_and_the_stable_share(capsys):
    assert main(["indices", "orientation", "--resolution", "9", "--actuator-model", "force"]) == 0
    out = capsys.readouterr().out
    assert "stability margin" in out
    assert "stable and feasible (actuators force, force, force, force, force, force): 0 = " in out
