"""The robust design search: the compiled box kernel held to the general path pair by pair."""

import numpy as np

from parallelgrasp.design.affine import box_affine_statics, evaluate_box
from parallelgrasp.design.kernel import count_feasible
from parallelgrasp.design.sample import sample_grasps
from parallelgrasp.statics import PAPER_LOAD, LoadBox, hand_design
from parallelgrasp.workspace import make_slice, map_workspace, reachable_grasps
from tests.builders import paper_hand

BOX = LoadBox(np.array([0.15, 0.15, 0.15, 0.02, 0.02, 0.02]))  # 64 vertices


def test_the_box_kernel_counts_what_the_general_path_maps():
    hand = paper_hand()
    workspace_slice = make_slice(hand, "orientation", 31)
    _, whole = reachable_grasps(hand, workspace_slice.poses)
    sample = sample_grasps(hand, workspace_slice, whole, "whole", 2)
    k2, delta2, k3, delta3 = (np.array(v) for v in ([0.2, 0.5], [0.0, 0.3], [1.0, 2.0], [0.0]))
    for ratio in (0.8, 1.0):
        fixed = hand_design(hand, {"mu": 0.7})
        args = (sample.joint_angles, sample.screws, sample.positions, sample.contact_points)
        affines = box_affine_statics(hand, *args, ratio, PAPER_LOAD, fixed, BOX)
        assert len(affines) == 1 + 64
        counts, _ = count_feasible(affines[0], k2, delta2, k3, delta3, 1, None, affines[1:])
        plain, _ = count_feasible(affines[0], k2, delta2, k3, delta3, 1)
        assert np.all(counts <= plain) and np.any(counts < plain)  # the box removes grasps
        for index in np.ndindex(counts.shape):
            values = {"K2": k2[index[0]], "delta2": delta2[index[1]], "K3": k3[index[2]],
                      "delta3": delta3[index[3]], "r": ratio}  # fmt: skip
            mapped = map_workspace(
                hand, workspace_slice, hand_design(hand, values), grasps=sample, load_box=BOX
            )
            robust = mapped.robust.feasible
            sets = np.array([[values[k] for k in ("K2", "delta2", "K3", "delta3")]])
            per_grasp = evaluate_box(affines, sets)[0][:, 0]
            assert np.array_equal(per_grasp, robust)  # grasp by grasp
            assert counts[index] == robust.sum()
