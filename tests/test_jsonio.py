import json

import numpy as np

from parallelgrasp.jsonio import jsonable


def test_arrays_and_numpy_scalars_become_plain_json_values():
    value = {
        "angles": np.array([[0.5, np.nan], [np.inf, -1.0]]),
        "count": np.int64(3),
        "feasible": np.bool_(True),
        "names": ("a", "b"),
        1: np.float32(0.25),
    }
    out = jsonable(value)
    assert out == {
        "angles": [[0.5, None], [None, -1.0]],
        "count": 3,
        "feasible": True,
        "names": ["a", "b"],
        "1": 0.25,
    }
    assert type(out["count"]) is int and type(out["feasible"]) is bool
    json.dumps(out, allow_nan=False)  # raises if a NaN or infinity slipped through
