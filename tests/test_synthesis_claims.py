"""The literature claims' reading of a sweep: plateaus, edges and verdicts on made-up values."""

import numpy as np
import pytest

from parallelgrasp.synthesis.literature.claims import best_of, palm_verdict, ratio_verdict

GRID = np.array([0.6, 0.8, 1.0, 1.2, 1.4])


@pytest.mark.parametrize(
    ("values", "best", "ties", "edge"),
    [
        ([np.nan, 3, 5, 4, 1], 1.0, [1.0, 1.0], None),  # inside
        ([np.nan, 5, 4, 4, 1], 0.8, [0.8, 0.8], "buildable"),  # first valid, NaN before it
        ([5, 4, 4, 4, 1], 0.6, [0.6, 0.6], "sweep"),  # the grid's first value
        ([1, 2, 3, 4, 5], 1.4, [1.4, 1.4], "sweep"),  # the grid's last value
        ([np.nan, 2, 5, 5, 1], 1.0, [1.0, 1.2], None),  # a plateau inside
    ],
)
def test_best_of_finds_the_largest_its_plateau_and_its_edge(values, best, ties, edge):
    found = best_of(np.array(values, dtype=float), GRID)
    assert (found["best"], found["ties"], found["edge"]) == (best, ties, edge)


def test_best_of_without_any_geometry_and_with_every_one_tied():
    assert best_of(np.full(5, np.nan), GRID)["best"] is None
    assert best_of(np.array([np.nan, 4, 4, 4, 4.0]), GRID)["all_tie"]
    assert not best_of(np.array([4, 2, 4, 4, 4.0]), GRID)["all_tie"]


def _row(best, ties, edge=None, whole=False, all_tie=False, **extra):
    return {"kinematic_count_best_at": best, "kinematic_count_ties": ties,
            "kinematic_count_edge": edge,
            "kinematic_count_all_tie": all_tie, "whole_slice_reached": whole,
            **extra}  # fmt: skip


def test_palm_verdicts_read_the_step_the_plateau_and_the_edge():
    near = dict(predicted=2.4, tolerance=0.2)
    assert palm_verdict(_row(2.2, [2.2, 2.2], **near)) == "agrees"
    assert palm_verdict(_row(1.8, [1.8, 1.8], **near)) == "smaller palm"
    edge = palm_verdict(_row(0.8, [0.8, 0.8], "buildable", **near))
    assert edge == "smaller palm (at the smallest palm the object allows)"
    flat = palm_verdict(_row(0.8, [0.8, 2.6], "buildable", whole=True, **near))
    assert flat.startswith("agrees (plateau D_b 0.8 to 2.6: the whole slice is reached")
    assert palm_verdict(_row(None, None, **near)) == "no reachable geometry"
    tied = palm_verdict(_row(0.8, [0.8, 3.6], "buildable", whole=True, all_tie=True, **near))
    assert tied == "no optimum (every geometry of the row ties: the whole slice is reached)"


def test_ratio_verdicts_use_the_band_or_the_nearest_ratio():
    ratios = dict(ratios=[0.5, 0.8, 1.1, 1.5])
    assert ratio_verdict(_row(1.1, [1.1, 1.1], **ratios), "kinematic_count") == "agrees"
    assert ratio_verdict(_row(0.5, [0.5, 0.5], "sweep", **ratios), "kinematic_count") == (
        "shorter distal (at the sweep's edge)")  # fmt: skip
    outside = dict(ratios=[0.5, 0.9, 1.3, 1.6])  # none inside 1 to 1.2: 0.9, 1.3 as near
    for nearest in (0.9, 1.3):
        assert ratio_verdict(_row(nearest, [nearest] * 2, **outside), "kinematic_count") == "agrees"
    assert ratio_verdict(_row(1.6, [1.6, 1.6], **outside), "kinematic_count") == "longer distal"
    flat = ratio_verdict(_row(0.5, [0.5, 1.6], "sweep", all_tie=True, **outside), "kinematic_count")
    assert flat == "no optimum (every geometry of the row ties)"


def test_the_summary_counts_verdicts_ties_and_edges_apart():
    from parallelgrasp.synthesis.literature.text import _tally

    verdicts = [
        "agrees (plateau D_b 1 to 2: the whole slice is reached)",
        "smaller palm (at the smallest palm the object allows)",
        "smaller palm",
    ]
    assert _tally(verdicts) == (
        "agrees x1, smaller palm x2; 1 with tied geometries (1 reaching the whole slice), "
        "1 at an edge of the sweep or of what can be built")  # fmt: skip


def _dataset(palms, objects, kinematic):
    """A made-up palm x object study: the measures and what the claims read of a Dataset."""
    from types import SimpleNamespace

    from parallelgrasp.synthesis.store import DONE

    shape = (len(palms), len(objects))
    kinematic = np.asarray(kinematic, dtype=float)
    columns = {
        "palm_diameter": palms,
        "object_diameter": objects,
        "status": np.full(shape, DONE),
        "sample_count": np.full(shape, 121),
        "kinematic_count": kinematic,
        "feasible_count": kinematic // 2,
        "feasible_percent": 50.0 * np.ones(shape),
    }
    return {name: SimpleNamespace(values=np.asarray(v)) for name, v in columns.items()}


def test_palm_rows_give_the_best_palm_and_the_count_under_their_own_names():
    from parallelgrasp.synthesis.literature.claims import palm_rows
    from parallelgrasp.synthesis.literature.study import StudySweep

    palms = np.linspace(1.4, 2.6, 7)  # 1.5999999999999999 and 2.4000000000000004 on it
    assert repr(float(palms[1])) != "1.6"  # the noise the output must not show
    counts = np.array([[10], [40], [30], [20], [5], [3], [1]])
    study = StudySweep("orientation", "palm", None, _dataset(palms, [0.75], counts))
    row = palm_rows(study, 1.667)[0]
    assert repr(row["kinematic_count_best_at"]) == "1.6"
    assert row["kinematic_count_largest"] == 40.0  # a count, not a palm diameter
    assert "kinematic_count" not in row
    assert [repr(p) for p in row["palms"]] == ["1.4", "1.6", "1.8", "2.0", "2.2", "2.4", "2.6"]
    assert repr(row["tolerance"]) == "0.2" and repr(row["predicted"]) == "2.417"
