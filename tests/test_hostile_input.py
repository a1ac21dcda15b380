"""Hostile input: every class of bad, huge or broken input gives one clear line and exit 2.

Each class of hostile input is a list of cases below. Every case runs in process
(``main``, output captured at the file-descriptor level, so C-level messages count too) and
the first case of every class also through the entry point (``python -m parallelgrasp`` in a
subprocess). A refusal must: exit with status 2, print nothing on stdout, exactly one line on
stderr starting ``parallelgrasp: error:`` that matches the case's pattern, no traceback, no
warning, and leave every file it was given as it was. Answers (exit 0) must print no NaN or
infinity and keep their JSON strict with percentages in [0, 100]. New cases of a class are
added to its list as they are found.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import hashlib
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pytest
import yaml

from parallelgrasp.cli import main
from parallelgrasp.files import owned_prefix, remove_leftovers
from parallelgrasp.model import generate_urdf

from .builders import paper_sidecar

SRC = str(Path(__file__).resolve().parents[1] / "src")
HOME = ["--pose", "0", "0", "1.15", "0", "0", "0"]
SMALL_STEPS = ["--steps", "K2=2,K3=2,delta2=1,delta3=1,r=2"]
STRETCHED = ["--pose", "0", "0", "1.5454009188556865", "0", "0", "0"]  # every finger straight
RESUME = ["explore", "orientation", "--resolution", "7", *SMALL_STEPS, "--resume"]  # good.npz's
NON_FINITE = re.compile(r"\b(nan|inf|infinity)\b", re.IGNORECASE)

# Refusals, per class: (argv, pattern of the one stderr line). ``{name}`` is a file of FILES.
REFUSALS: dict[str, list[tuple[list[str], str]]] = {
    "numbers that look like options": [
        (["statics", *HOME, "--load", "0", "0", "-inf", "0", "0", "0"], "load: contains NaN"),
        (["screws", "--pose", "0", "0", "-1e-3"], "--pose: expected 6 arguments"),
        (["workspace", "orientation", "--pitch-range", "-1e-1", "-2e-1"], "empty range"),
    ],
    "grids with no reachable grasp": [
        (["explore", "orientation", "--resolution", "2", *SMALL_STEPS], "no grasp to search"),
        (["explore", "orientation", "--z", "5", *SMALL_STEPS], "no grasp to search"),
        (
            ["explore", "position", "--resolution", "11", "--box", *"5 6 5 6 5 6".split()]
            + SMALL_STEPS,
            "no grasp to search",
        ),
        (
            ["explore", "orientation", "--resolution", "7", "--sample-stride", "7", *SMALL_STEPS],
            r"no grasp to search.*smaller --sample-stride",
        ),
        (["explore", "orientation", "--sample-stride", str(10**20)], "--sample-stride: 1000"),
    ],
    "work too large for the machine": [
        (["workspace", "orientation", "--resolution", "100000"], r"--resolution: .*needs about"),
        (["workspace", "position", "--resolution", "2000"], r"needs about .* TB .* available"),
        (["explore", "orientation", "--steps", "K2=100000,K3=100000"], r"--steps: .*needs about"),
        (["indices", "position", "--resolution", "5000"], "needs about"),
        (["explore", "position", "--resolution", "3000"], "needs about"),
        (["view", "--resolution", "100000", "--export", "{tmp}/v.html"], "needs about"),
        (["workspace", "orientation", "--resolution", str(10**30)], "needs about"),
    ],
    "broken checkpoints": [
        ([*RESUME, "{empty_npz}"], "not an npz"),
        ([*RESUME, "{npy_npz}"], "not an npz"),
        ([*RESUME, "{missing_npz}"], "no 'done'"),
        ([*RESUME, "{json_npz}"], "not JSON"),
        ([*RESUME, "{deep_json_npz}"], "identity is nested too deeply"),
        ([*RESUME, "{huge_header_npz}"], r"done.npy declares 100,000,000,000 bytes of data in"),
        ([*RESUME, "{shape_npz}"], "has shape"),
        ([*RESUME, "{text_npz}"], "not an npz"),
        ([*RESUME, "{tmp}"], "is a folder"),
        ([*RESUME, "{truncated_npz}"], "not an npz"),
    ],
    "files that are not text or not models": [
        (["info", "--model", "{binary_urdf}"], "not a text file"),
        (["info", "--model", "{binary_xacro}"], "malformed XML"),
        (["info", "--model", "{undefined_xacro}"], r"palm_radiusX.* is not defined"),
        (["info", "--model", "{empty_urdf}"], "malformed XML: no element found"),
        (["info", "--model", "{tmp}"], "is a folder"),
        (["model", "--model", "{tmp}"], "is a folder"),
        (["info", "--model", "{two_stiffness_urdf}"], "stiffness: expected one finite number"),
        (["info", "--model", "{no_reduction_urdf}"], "mechanicalReduction: expected one"),
        (["info", "--model", "{infinite_friction_urdf}"], "friction: expected one finite"),
    ],
    "singular or overflowing numbers": [
        (["screws", *STRETCHED], r"singular grasp: finger1, finger2, finger3"),
        (["statics", *HOME, "--load", "0", "0", "1e160", "0", "0", "0"], "1e160 is too large"),
        (["statics", *HOME, "--K3", "1e308"], "--K3: 1e308 is too large"),
        (["statics", *HOME, "--torque-limit", "1e300"], "too large"),
        (["statics", *HOME, "--K2", "1e999"], "invalid value inf for K2: not finite"),
        (["statics", *HOME, "--contact", "soft", "--torsional-friction", "nan"], "torsional"),
        (["workspace", "position", "--box", "0", "1e200", *"0 1 0 1".split()], "too large"),
        (["workspace", "orientation", "--z", "-1e101"], "too large"),
        (["info", "--set", "palm_diameter=1e200"], "palm_diameter: magnitudes above"),
        (["explore", "orientation", "--ranges", "K2=0:1e300"], "--ranges: K2: magnitudes"),
        (["screws", "--position", "0", "0", "1", "--rotation", *["1e300"] * 9], "too large"),
    ],
    "flags that do not apply": [
        (["workspace", "orientation", "--box", *"0 1 0 1 0 1".split()], "--box: applies to the"),
        (["workspace", "position", "--z", "0.5"], "--z: applies to the orientation slice"),
        (["workspace", "position", "--roll-range", "0", ".1"], "--roll-range: applies"),
        (["indices", "position", "--pitch-range", "0", ".1"], "--pitch-range: applies"),
        (["explore", "position", "--z", "1"], "--z: applies"),
        (["view", "--port", "7001", "--export", "{tmp}/v.html"], "--port: applies when"),
        (["statics", *HOME, "--torsional-friction", "0.1"], "applies to --contact soft only"),
    ],
    "objectives": [
        (["statics", *HOME, "--objective", "max_margin"], "argument --objective: invalid choice"),
        (["statics", *HOME, "--actuation", "full", "--objective", "max-margin"],
         "objective max-margin: needs a torque limit"),
        (["workspace", "orientation", "--resolution", "3", "--actuation", "full",
          "--torque-limit", "none", "--objective", "max-margin"], "needs a torque limit"),
        (["indices", "orientation", "--resolution", "3", "--objective", "min"], "invalid choice"),
        (["stiffness", *HOME, "--objective", "least-force"], "--objective: invalid choice"),
    ],
    "inconsistent refusals": [
        (["view", "--pose", "9", "9", "9", "0", "0", "0", "--export", "{tmp}/v.html"], "outside"),
        (["reproduce", "--out", ""], "argument --out: an empty value"),
        (["workspace", "orientation", "--save", ""], "argument --save: an empty value"),
        (["explore", "orientation", "--steps", ""], "argument --steps: an empty value"),
        (["model", "-o", ""], "argument -o/--output: an empty value"),
        (["reproduce", "--out", "{binary_urdf}/out"], "is a file, not a folder"),
    ],
    "work that cannot finish": [
        (
            ["reproduce", "--quick", "--out", "{tmp}/out", "--set", "proximal_length=0.4"]
            + ["--set", "distal_length=0.3"],
            "holds no grasp of the orientation slice",
        ),
    ],
    "smaller things": [
        (["statics", "--load", "1"], r"^parallelgrasp: error: statics: argument --load: expected"),
        ([], "^parallelgrasp: error: the following arguments are required: COMMAND$"),
        (["info", "--set", "palm_diameter=2", "--set", "palm_diameter=2.1"], "given twice"),
        (["explore", "orientation", "--steps", "K2=3,K2=4"], "--steps: K2 given twice"),
        (["explore", "orientation", "--ranges", "K2=0:1,K2=0:2"], "--ranges: K2 given twice"),
        (
            ["screws", "--position", "0", "0", "1", "--rotation", *"0 1 0 1 0 0 0 0 1".split()],
            r"det R = -1, a reflection",
        ),
        (
            ["screws", "--position", "0", "0", "1", "--rotation", *"1 0 0 0 1 0 0 0.01 1".split()],
            r"\|R\^T R - I\| = 1.00e-02, above 1e-06",
        ),
        (["info", "--model", "{negative_spring_urdf}"], "a stiffness must be >= 0, got -1"),
        (["info", "--model", "{tmp}/nothing.urdf"], "file not found"),
    ],
}

FROM_TO = ["--from", *"0 0 1.15 0 0 0".split(), "--to", *"0 0.05 1.15 0 0 0".split()]
REFUSALS.update({
    "tracebacks: text that is not UTF-8, nesting, bad integers": [
        (["info", "--model", "{latin1_yaml}"], r"latin1.yaml: not a text file \(byte \d+ is"),
        (["info", "--model", "{latin1_toml}"], r"latin1.toml: not a text file"),
        (["info", "--model", "{binary_part_yaml}"], r"key urdf\[0\]: .*bin.urdf: not a text"),
        (["statics", "--model", "{binary_part_yaml}", *HOME], r"key urdf\[0\]: .*not a text"),
        (["manipulate", "--actuator-path", "{latin1_csv}"], r"latin1.csv: not a text file"),
        (["info", "--model", "{deep_yaml}"], r"nested more than 32 levels deep \(line 1\)"),
        (["info", "--model", "{deep_yaml_tables}"], r"nested more than 32 levels"),
        (["info", "--model", "{deep_toml}"], r"nested more than 32 levels"),
        (["info", "--model", "{deep_toml_tables}"], r"nested more than 32 levels"),
        (["info", "--model", "{huge_yaml}"], r"larger than 1,000,000 bytes"),
        (["manipulate", *FROM_TO, "--planner", "sampling", "--seed", "-1"], "--seed: need an"),
        (["manipulate", *FROM_TO, "--seed", "1e3"], "--seed: expected an integer"),
        (["manipulate", *FROM_TO, "--samples", "0"], "--samples: need an integer >= 1"),
        (["manipulate", *FROM_TO, "--steps", "-5"], "--steps: need an integer >= 1"),
        (["manipulate", *FROM_TO, "--max-step", "0"], "--max-step: need a positive"),
    ],
    "work without an estimate": [
        (["manipulate", *FROM_TO, "--steps", "100000000"], r"--steps: .* needs about .* GB"),
        (["manipulate", *FROM_TO, "--max-step", "1e-300"], r"--max-step: .*5e\+298 steps\) needs"),
        (["manipulate", *FROM_TO, "--max-step", "1e-9"], r"--max-step: .* needs about"),
        (["manipulate", *FROM_TO, "--samples", "900000000"], r"--samples: .* needs about"),
        (["manipulate", *FROM_TO, "--map", "position", "--map-resolution", "5000"],
         r"--map-resolution: .* needs about"),
        (["quality", *HOME, "--cone-edges", "2000"], r"--cone-edges: 2000 edges on 3 contacts"),
        (["quality", *HOME, "--cone-edges", "19"], r"8,000 points, more than 6,561"),
        (["quality", *HOME, "--cone-edges", str(10**7)], r"--cone-edges: at most 1,000,000"),
        (["indices", "orientation", "--quality", "--cone-edges", "30"],
         r"--cone-edges: 30 edges on 3 contacts make every grasp's epsilon L1 a hull of 90"),
        (["indices", "orientation", "--cone-edges", "12"], r"--cone-edges: applies with --quality"),
        (["indices", "orientation", "--torque-scale", "1"], r"--torque-scale: applies with"),
        (["indices", "orientation", "--quality", "--torque-scale", "1e-300"], r"1e-300 is more"),
        (["info", "--model", "{alias_bomb_yaml}"], r"more than 100,000 values \(YAML aliases"),
        (["info", "--model", "{alias_wide_yaml}"], r"more than 100,000 values"),
        (["info", "--model", "{alias_loop_yaml}"], r"alias refers to a table or list holding"),
    ],
    "wrong messages: sidecar names": [
        (["info", "--model", "{joint_twice_yaml}"],
         r"fingers\[0\].joints: joint 'finger1_joint1' listed twice"),
        (["info", "--model", "{joint_shared_yaml}"],
         r"fingers\[1\].joints: joint 'finger1_joint1' listed in fingers\[0\] too"),
        (["info", "--model", "{palm_joint_yaml}"],
         r"palm.link: no link named 'finger1_joint1' .*is a joint; name a link"),
        (["info", "--model", "{palm_missing_yaml}"], r"palm.link: no link named 'nolink' in"),
        (["info", "--model", "{tip_shared_yaml}"],
         r"fingers\[1\].tip: 'finger1_tip' is also the tip of fingers\[0\]"),
        (["info", "--model", "{tip_joint_yaml}"], r"fingers\[0\].tip: .*is a joint; name a link"),
        (["info", "--model", "{spring_twice_yaml}"], r"springs\[0\].joints: .* once \('finger1_j"),
        (["info", "--model", "{spring_two_yaml}"], r"springs\[1\].joints: expected a joint in one"),
    ],
    "files: outputs over inputs": [
        (["manipulate", "--actuator-path", "{good_csv}", "--out", "{good_csv}"],
         r"--out: .*good.csv is the --actuator-path input"),
        (["manipulate", "--actuator-path", "{good_csv}", "--out", "{tmp}/../{tmp_name}/good.csv"],
         r"is the --actuator-path input"),
        (["manipulate", "--actuator-path", "{good_csv}", "--out", "{linked_csv}"],
         r"linked.csv is the --actuator-path input"),
        (["model", "--model", "{good_yaml}", "-o", "{good_yaml}"], r"-o/--output: .* --model"),
        (["workspace", "orientation", "--model", "{local_part_yaml}", "--save",
          "{tmp}/models/three_urs_hand.urdf.xacro"], r"is the --model sidecar's urdf\[0\] input"),
        (["workspace", "orientation", "--model", "{two_stiffness_urdf}", "--save",
          "{two_stiffness_urdf}"], r"--save: .* is the --model input"),
        (["manipulate", *FROM_TO, "--figure", "{tmp}/a.png", "--screenshot", "{tmp}/a.png"],
         r"--screenshot: .*a.png is also the --figure output"),
    ],
    "numbers accepted that should not be": [
        (["manipulate", "--from", "0", "0", "1e200", "0", "0", "0", "--to", *HOME[1:]],
         r"--from: 1e200 is too large"),
        (["manipulate", *FROM_TO[:7], "--to", "0", "0", "1.15", "0", "0", "1e200"],
         r"--to: 1e200 is too large"),
        (["forward", "--actuators", "1e308", "0", "0", "0", "0", "0"], r"--actuators: 1e308 is"),
        (["forward", "--actuators", "1_0", "0", "0", "0", "0", "0"], r"invalid float value: '1_0'"),
        (["quality", *HOME, "--mu", "1e60"], r"--mu: 1e60 is not a friction coefficient"),
        (["statics", *HOME, "--mu", "1000"], r"--mu: 1000 is not a friction coefficient"),
        (["explore", "orientation", "--mu", "1e60"], r"--mu: 1e60 is not a friction coeff"),
        (["info", "--model", "{huge_friction_yaml}"], r"contact.friction: expected a number <="),
        (["info", "--model", "{huge_friction_urdf}"], r"friction 1e\+60 is above 100"),
        (["quality", *HOME, "--torque-scale", "1e-300"], r"--torque-scale: 1e-300 is more than"),
        (["quality", *HOME, "--torque-scale", "1e9"], r"--torque-scale: 1e\+09 is more than"),
        (["quality", *HOME, "--torque-scale", "-1"], r"--torque-scale: need a positive"),
        (["statics", *HOME, "--K2", "1_0"], r"--K2: invalid float value: '1_0'"),
        (["statics", *HOME, "--torque-limit", "1_0"], r"--torque-limit: expected a number"),
        (["manipulate", *FROM_TO, "--map-resolution", "5"], "--map-resolution: applies with"),
        (["manipulate", *FROM_TO, "--near", *HOME[1:]], "--near: applies with --actuator-path"),
        (["manipulate", "--actuator-path", "{good_csv}", "--steps", "5"],
         "--steps: applies to a path between --from and --to, not to --actuator-path"),
        (["manipulate", *FROM_TO, "--map", "orientation", "--samples", "9"],
         r"--samples: does not apply with --map"),
        (["manipulate", *FROM_TO, "--planner", "straight", "--seed", "3"],
         r"--seed: applies to the sampling search, not --planner straight"),
        (["manipulate", *FROM_TO, "--steps", "5", "--max-step", "0.01"],
         r"--steps: does not apply with --max-step"),
        (["info", "--model", "{duplicate_key_yaml}"], r"key name given twice \(lines \d+ and"),
        (["info", "--model", "{duplicate_nested_yaml}"], r"key link given twice"),
        (["info", "--model", "{duplicate_key_toml}"], r"malformed TOML"),
        (["manipulate", "--actuator-path", "{repeated_csv}"],
         r"column 'finger1_base_motor_position' given twice \(columns 1 and 7\)"),
        (["manipulate", "--actuator-path", "{both_names_csv}"], r"both '.*_position' and"),
        (["manipulate", "--actuator-path", "{underscore_csv}"], r"line 2: expected a decimal"),
        (["manipulate", "--actuator-path", "{unicode_digit_csv}"], r"line 2: expected a decimal"),
        (["manipulate", "--actuator-path", "{extra_cells_csv}"], r"line 3: 7 cells, the header"),
        (["manipulate", "--actuator-path", "{short_row_csv}"], r"line 2: 5 cells, the header"),
        (["manipulate", "--actuator-path", "{long_cell_csv}"], r"not a CSV table \(field larger"),
    ],
})  # fmt: skip

SWEEP = ["synthesize", "--vary", "palm_diameter=1.8:2.2:2", "--resolution", "5", "--workers", "0"]
REFUSALS.update({
    "a corrupt synthesize store": [
        ([*SWEEP, "--out", "{store_zarr_json_garbage}", "--resume"],
         r"--resume: .*synthesis.zarr is damaged \(JSONDecodeError"),
        ([*SWEEP, "--out", "{store_status_removed}", "--resume"], r"damaged \(KeyError: 'status'"),
        ([*SWEEP, "--out", "{store_chunk_garbled}", "--resume"], r"is damaged \(RuntimeError"),
        ([*SWEEP, "--out", "{store_chunk_empty}", "--resume"], r"is damaged"),
        ([*SWEEP, "--out", "{store_count_chunk_garbled}", "--resume"], r"is damaged"),
        ([*SWEEP, "--out", "{store_identity_not_json}", "--resume"], r"is damaged \(JSONDecode"),
        ([*SWEEP, "--out", "{store_identity_a_list}", "--resume"], r"identity is not a JSON obj"),
        ([*SWEEP, "--out", "{store_status_metadata}", "--resume"], r"is damaged"),
        ([*SWEEP, "--out", "{store_status_values}", "--resume"], r"status holds values other"),
        ([*SWEEP, "--out", "{store_invalid_json}", "--resume"], r"invalid.json is damaged"),
        ([*SWEEP, "--out", "{store_invalid_json_deep}", "--resume"], r"invalid.json is damaged"),
        ([*SWEEP, "--out", "{store_no_zarr_json}", "--resume"],
         r"--resume: cannot resume: .* is not a sweep store \(it has no zarr.json\)"),
        ([*SWEEP, "--out", "{store_no_zarr_json}"],
         r"--out: cannot write: .* is not a sweep store \(it has no zarr.json\)"),
        ([*SWEEP, "--out", "{store_good}"], r"already holds synthesis.zarr: add --resume"),
        ([*SWEEP, "--out", "{tmp}/none", "--resume"], r"nothing to resume: .* does not exist"),
        ([*SWEEP, "--out", "{store_other_sweep}", "--resume"],
         r"different run: varied parameters.palm_diameter is 3 values .* there, 2 values"),
    ],
    "synthesize: work, folders and numbers": [
        ([*SWEEP[:-2], "--workers", "1000", "--out", "{tmp}/s"], r"--workers: at most \d+ \(4 a"),
        ([*SWEEP, "--out", "{tmp}/s", "--scheduler", "tcp://127.0.0.1:99999"],
         r"--scheduler: port 99999 of tcp://127.0.0.1:99999 is not from 1 to 65535"),
        ([*SWEEP[:-2], "--out", "{tmp}/s", "--scheduler", "tcp://127.0.0.1"], r"expected tcp://HOST"),
        ([*SWEEP[:-2], "--out", "{tmp}/s", "--scheduler", "tcp://127.0.0.1:1"],
         r"cannot reach a Dask scheduler at tcp://127.0.0.1:1: Connection refused"),
        (["synthesize", "--vary", "palm_diameter=1.6:3.2:1000000000", "--out", "{tmp}/s"],
         r"--vary: N = 1,000,000,000 .* at most 1,000,000"),
        (["synthesize", "--vary", "palm_diameter=1:1e200:2", "--out", "{tmp}/s"],
         r"--vary: invalid value 1e\+200 for palm_diameter: magnitudes above"),
        (["synthesize", "--vary", "palm_diameter=2:2:3", "--out", "{tmp}/s"],
         r"--vary: 3 values from 2 to 2 are not distinct"),
        (["synthesize", "--vary", "palm_diameter=1:1.0000000000000002:3", "--out", "{tmp}/s"],
         r"not distinct"),
        (["synthesize", "--vary", "palm_diameter=1_0:2:2", "--out", "{tmp}/s"], "--vary: expect"),
        (["synthesize", "--vary", "palm_diameter=1:2:1_0", "--out", "{tmp}/s"], "--vary: expect"),
        ([*SWEEP, "--out", "{tmp}/s", "--steps", "r=3"], r"--steps: applies with --search springs"),
        ([*SWEEP, "--out", "{tmp}/s", "--ranges", "r=1:2"], r"--ranges: applies with --search"),
        ([*SWEEP, "--out", "{tmp}/s", "--sample-stride", "2"], r"--sample-stride: applies with"),
        ([*SWEEP, "--out", "{tmp}/s", "--sample", "whole"], r"--sample: applies with"),
        ([*SWEEP, "--out", "{tmp}/s", "--ratio", "2", "--actuation", "full"], "--ratio: --actu"),
        ([*SWEEP, "--out", "{user_folder}"], r"holds feasible_palm_diameter.png, invalid.json, "
         r"summary.json, which the sweep would overwrite"),
        ([*SWEEP, "--out", "{binary_urdf}"], r"--out: .*bin.urdf is a file, not a folder"),
        (["statics", "--model", "trifinger", "--pose", *"0 0 0.2505 0 0 0".split(), "--ratio", "2"],
         r"--ratio: hand 'trifinger' has no cable coupling joints"),
        (["statics", *HOME, "--ratio", "2", "--actuation", "full"], r"--ratio: --actuation full"),
    ],
})  # fmt: skip

# Answers (exit 0) to inputs of the same classes: what must hold of their output.
ANSWERS: list[tuple[list[str], str]] = [
    (["statics", "--pose", "0.1", "0", "1.0", "0", "0.2", "0", *"--load 0 0 -1e-3 0 0 0".split()],
     "feasible"),
    (["screws", "--pose", "0.1", "0", "1.0", "0", "-2E-1", "0"], "J\\^T"),
    (["statics", *STRETCHED], "no screw Jacobian"),  # regular: solved on the equilibrium
    (["workspace", "orientation", "--resolution", "2"], "0 of 4 poses reachable"),
    (["workspace", "orientation", "--z", "5", "--resolution", "5", "--actuation", "full"],
     "0 of 25 poses reachable"),
    (["indices", "position", "--resolution", "3", "--box", *"5 6 5 6 5 6".split()],
     "0 feasible of 0 reachable"),
    (["info", "--set", "proximal_length=0.4", "--set", "distal_length=0.3"],
     r"home grasp \(PX PY PZ YAW PITCH ROLL\) = \(0, 0, 1.15, 0, 0, 0\): out of reach"),
    (["info", "--model", "{zero_reduction_urdf}"], "singular grasp"),
    (["info", "--model", "{good_yaml}"], "hand 'paper_by_sidecar'"),
    (["quality", *HOME, "--torque-scale", "0.5", "--mu", "100"], "mu = 100"),
    (["screws", "--position", "0", "0", "1.1", "--rotation",
      *"0.7071068 -0.7071068 0 0.7071068 0.7071068 0 0 0 1".split()], "J\\^T"),
]  # fmt: skip

JSON_ANSWERS: list[list[str]] = [
    ["statics", *STRETCHED],
    ["statics", *HOME, "--contact", "soft", "--torsional-friction", "0.05"],
    ["statics", *HOME, "--actuation", "full", "--torque-limit", "0.01"],
    ["statics", *HOME, "--actuation", "full", "--torque-limit", "3", "--objective", "max-margin"],
    ["statics", *HOME, "--contact", "soft", "--torsional-friction", "0.05", "--objective",
     "min-force"],
    ["screws", *HOME],
    ["workspace", "orientation", "--resolution", "2"],
    ["workspace", "position", "--resolution", "5", "--torque-limit", "0.5"],
    ["indices", "orientation", "--resolution", "7"],
    ["indices", "position", "--resolution", "3", "--box", *"5 6 5 6 5 6".split()],
    ["explore", "orientation", "--resolution", "11", *SMALL_STEPS, "--torque-limit", "1e-6"],
]


# ---------------------------------------------------------------------------------------------
# the files the cases are given


def _checkpoint(folder: Path) -> dict[str, np.ndarray]:
    good = folder / "good.npz"
    assert main(["explore", "orientation", "--resolution", "7", *SMALL_STEPS, "--save", str(good),
                 "--json"]) == 0  # fmt: skip
    with np.load(good) as data:
        return {key: data[key] for key in data.files}


def _write_huge_header(path: Path, saved: dict[str, np.ndarray]) -> None:
    """A checkpoint whose ``done`` header declares 10^11 elements over its few bytes."""
    import io
    import zipfile

    with zipfile.ZipFile(path, "w") as archive:
        for key, array in saved.items():
            stream = io.BytesIO()
            header = np.lib.format.header_data_from_array_1_0(array)
            if key == "done":
                header["shape"] = (10**11,)
            np.lib.format.write_array_header_1_0(stream, header)
            archive.writestr(f"{key}.npy", stream.getvalue() + array.tobytes())


def _write_files(folder: Path) -> dict[str, str]:
    rng = np.random.default_rng(11)
    urdf = generate_urdf()
    files = {"tmp": folder}
    binary = rng.integers(128, 256, 300, dtype=np.uint8).tobytes()  # never valid UTF-8 at 0
    for name, data in (("binary_urdf", binary), ("binary_xacro", binary)):
        files[name] = folder / ("bin.urdf" if name == "binary_urdf" else "bin.urdf.xacro")
        files[name].write_bytes(data)
    files["empty_urdf"] = folder / "empty.urdf"
    files["empty_urdf"].write_text("")
    models = Path(__file__).resolve().parents[1] / "models"
    shutil.copytree(models, folder / "models")
    source = (models / "three_urs_hand.urdf.xacro").read_text()
    broken = source.replace("${1.15 * palm_radius}", "${1.15 * palm_radiusX}")
    assert broken != source
    files["undefined_xacro"] = folder / "models" / "undefined.urdf.xacro"
    files["undefined_xacro"].write_text(broken)
    edits = {
        "two_stiffness_urdf": (r'stiffness="[^"]*"', 'stiffness="1 2"'),
        "negative_spring_urdf": (r'stiffness="[^"]*"', 'stiffness="-1"'),
        "no_reduction_urdf": (r"<mechanicalReduction>[^<]*<", "<mechanicalReduction><"),
        "zero_reduction_urdf": (r"<mechanicalReduction>[^<]*<", "<mechanicalReduction>0<"),
        "infinite_friction_urdf": (r'friction="[^"]*"', 'friction="inf"'),
        "huge_friction_urdf": (r'friction="[^"]*"', 'friction="1e60"'),
    }
    for name, (pattern, replacement) in edits.items():
        text, count = re.subn(pattern, replacement, urdf, count=1)
        assert count == 1, name
        files[name] = folder / f"{name}.urdf"
        files[name].write_text(text)
    saved = _checkpoint(folder)
    files["empty_npz"] = folder / "empty.npz"
    files["empty_npz"].write_bytes(b"")
    np.save(folder / "array.npy", np.arange(3))
    files["npy_npz"] = (folder / "array.npy").rename(folder / "array.npz")
    variants = {
        "missing_npz": {k: v for k, v in saved.items() if k != "done"},
        "json_npz": {**saved, "identity": np.array("{not json")},
        "deep_json_npz": {**saved, "identity": np.array("[" * 100_000 + "]" * 100_000)},
        "shape_npz": {**saved, "feasible_counts": np.zeros((3, 3), np.int64)},
    }
    for name, arrays in variants.items():
        files[name] = folder / f"{name}.npz"
        np.savez(files[name], **arrays)
    files["huge_header_npz"] = folder / "huge_header.npz"
    _write_huge_header(files["huge_header_npz"], saved)
    files["text_npz"] = folder / "text.npz"
    files["text_npz"].write_text("not an archive")
    files["truncated_npz"] = folder / "truncated.npz"
    files["truncated_npz"].write_bytes((folder / "good.npz").read_bytes()[:400])
    return {name: str(path) for name, path in files.items()}


ACTUATORS = [f"finger{k}_{m}_motor" for k in (1, 2, 3) for m in ("base", "cable")]
BOMB = ['a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]'] + [
    f"{b}: &{b} [{', '.join([f'*{a}'] * 9)}]" for a, b in zip("abcdefgh", "bcdefghi", strict=True)
]  # nine levels of nine: 387 million strings once expanded, 9 lines


def _sidecar_files(folder: Path) -> dict[str, Path]:
    """Sidecars of the paper's hand, each broken in one way."""
    good = paper_sidecar()
    fingers = good["fingers"]
    text = yaml.safe_dump(good)
    documents = {
        "good_yaml": text,
        "binary_part_yaml": yaml.safe_dump({**good, "urdf": "bin.urdf"}),
        "joint_twice_yaml": yaml.safe_dump({**good, "fingers": [
            {**fingers[0], "joints": ["finger1_joint1", "finger1_joint1", "finger1_joint3"]},
            *fingers[1:]]}),
        "joint_shared_yaml": yaml.safe_dump({**good, "fingers": [
            fingers[0], {**fingers[1], "joints": ["finger1_joint1", *fingers[1]["joints"][1:]]},
            fingers[2]]}),
        "palm_joint_yaml": yaml.safe_dump({**good, "palm": {"link": "finger1_joint1"}}),
        "palm_missing_yaml": yaml.safe_dump({**good, "palm": {"link": "nolink"}}),
        "huge_friction_yaml": yaml.safe_dump({**good, "contact": {"friction": 1e60}}),
        "local_part_yaml": yaml.safe_dump(
            {**good, "urdf": str(folder / "models" / "three_urs_hand.urdf.xacro")}),
        "tip_shared_yaml": yaml.safe_dump({**good, "fingers": [
            fingers[0], {**fingers[1], "tip": fingers[0]["tip"]}, fingers[2]]}),
        "tip_joint_yaml": yaml.safe_dump({**good, "fingers": [
            {**fingers[0], "tip": "finger1_joint3"}, *fingers[1:]]}),
        "spring_twice_yaml": yaml.safe_dump({**good, "springs": [
            {"joints": ["finger1_joint2", "finger1_joint2"], "stiffness": 1.0}]}),
        "spring_two_yaml": yaml.safe_dump({**good, "springs": [
            {"joints": ["finger1_joint2"], "stiffness": 1.0},
            {"joints": ["finger1_joint2"], "stiffness": 2.0}]}),
        "deep_yaml": "[" * 100_000 + "]" * 100_000,
        "deep_yaml_tables": "".join(f"{'  ' * i}k{i}:\n" for i in range(40)) + "  " * 40 + "1\n",
        "huge_yaml": text + "#" * 1_000_000 + "\n",
        "alias_bomb_yaml": text + "description:\n" + "".join(f"  {line}\n" for line in BOMB),
        "alias_wide_yaml": text + "description: [" + "0, " * 150_000 + "0]\n",
        "alias_loop_yaml": text + "description: &loop [1, *loop]\n",
        "duplicate_key_yaml": text + "name: another\n",
        "duplicate_nested_yaml": text.replace("  link: palm\n", "  link: palm\n  link: base\n"),
    }  # fmt: skip
    paths = {}
    for name, content in documents.items():
        paths[name] = folder / f"{name.removesuffix('_yaml')}.yaml"
        paths[name].write_text(content)
    assert "link: base" in documents["duplicate_nested_yaml"]
    toml = {
        "deep_toml": "a = " + "[" * 100_000 + "]" * 100_000 + "\n",
        "deep_toml_tables": "[" + ".".join(f"k{i}" for i in range(40)) + "]\nx = 1\n",
        "duplicate_key_toml": 'name = "a"\nname = "b"\n',
    }
    for name, content in toml.items():
        paths[name] = folder / f"{name.removesuffix('_toml')}.toml"
        paths[name].write_text(content)
    latin1 = text.replace("paper_by_sidecar", "paper_by_sidecar_\xe9").encode("latin-1")
    for name, data in (("latin1_yaml", latin1), ("latin1_toml", b'name = "\xe9"\n')):
        paths[name] = folder / f"latin1.{name[-4:]}"
        paths[name].write_bytes(data)
    return paths


def _csv_files(folder: Path) -> dict[str, Path]:
    """Actuator trajectories of the paper's hand, each broken in one way."""
    header = [f"{a}_position" for a in ACTUATORS]
    row = "0," * 5 + "0"
    tables = {
        "good_csv": [header, row.split(",")],
        "repeated_csv": [[*header, header[0]], [*row.split(","), "1"]],
        "both_names_csv": [[*header, ACTUATORS[0]], [*row.split(","), "1"]],
        "underscore_csv": [header, ["1_0", *row.split(",")[1:]]],
        "unicode_digit_csv": [header, ["\u0661", *row.split(",")[1:]]],
        "extra_cells_csv": [header, row.split(","), [*row.split(","), "9"]],
        "short_row_csv": [header, row.split(",")[1:]],
        "long_cell_csv": [header, ["1" * 200_000, *row.split(",")[1:]]],
    }
    paths = {}
    for name, rows in tables.items():
        paths[name] = folder / f"{name.removesuffix('_csv')}.csv"
        paths[name].write_text("".join(",".join(r) + "\n" for r in rows))
    paths["latin1_csv"] = folder / "latin1.csv"
    paths["latin1_csv"].write_bytes(",".join(header).encode() + b"\n\xe9,0,0,0,0,0\n")
    paths["linked_csv"] = folder / "linked.csv"
    os.link(paths["good_csv"], paths["linked_csv"])  # one file, two names
    return paths


def _damage(store: Path, name: str) -> None:
    """Break one thing of a copied synthesize store (``store`` is its synthesis.zarr)."""
    meta = json.loads((store / "zarr.json").read_text())
    actions = {
        "zarr_json_garbage": lambda: (store / "zarr.json").write_text("garbage{"),
        "no_zarr_json": lambda: (store / "zarr.json").unlink(),
        "status_removed": lambda: shutil.rmtree(store / "status"),
        "chunk_garbled": lambda: (store / "status/c/0").write_bytes(b"\x00\x01garbage"),
        "chunk_empty": lambda: (store / "status/c/0").write_bytes(b""),
        "count_chunk_garbled": lambda: (store / "kinematic_count/c/0").write_bytes(b"\x01" * 9),
        "identity_not_json": lambda: (store / "zarr.json").write_text(json.dumps(
            {**meta, "attributes": {**meta["attributes"], "identity": "{not json"}})),
        "identity_a_list": lambda: (store / "zarr.json").write_text(json.dumps(
            {**meta, "attributes": {**meta["attributes"], "identity": "[1, 2]"}})),
        "status_metadata": lambda: (store / "status/zarr.json").write_text("[]"),
        "invalid_json": lambda: (store.parent / "invalid.json").write_text("{broken"),
        "invalid_json_deep": lambda: (store.parent / "invalid.json").write_text("[" * 10**5),
    }  # fmt: skip
    if name == "status_values":
        import zarr

        zarr.open_group(str(store), mode="r+")["status"][0] = 7
        return
    actions[name]()


def _store_files(folder: Path) -> dict[str, Path]:
    """A small synthesize store, copies of it broken in one way each, and a user's folder."""
    good = folder / "store_good"
    assert main([*SWEEP, "--out", str(good), "--json"]) == 0
    other = folder / "store_other_sweep"
    assert main(["synthesize", "--vary", "palm_diameter=1.8:2.2:3", "--resolution", "5",
                 "--workers", "0", "--out", str(other), "--json"]) == 0  # fmt: skip
    paths = {"store_good": good, "store_other_sweep": other}
    for name in ("zarr_json_garbage", "no_zarr_json", "status_removed", "chunk_garbled",
                 "chunk_empty", "count_chunk_garbled", "identity_not_json", "identity_a_list",
                 "status_metadata", "status_values", "invalid_json",
                 "invalid_json_deep"):  # fmt: skip
        copy = folder / f"store_{name}"
        shutil.copytree(good, copy)
        _damage(copy / "synthesis.zarr", name)
        paths[f"store_{name}"] = copy
    user = folder / "user_folder"
    user.mkdir()
    for name in ("summary.json", "invalid.json", "feasible_palm_diameter.png", "notes.txt"):
        (user / name).write_text("the user's own file")
    paths["user_folder"] = user
    return paths


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hostile")
    written = _write_files(folder)
    written.update({k: str(v) for k, v in _store_files(folder).items()})
    written.update({k: str(v) for k, v in _sidecar_files(folder).items()})
    written.update({k: str(v) for k, v in _csv_files(folder).items()})
    written["tmp_name"] = folder.name
    return written


def _snapshot(folder: str) -> dict[str, str]:
    """Every file under ``folder`` (names and sha256), to prove none was touched."""
    out = {}
    for path in sorted(Path(folder).rglob("*")):
        out[str(path)] = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else "/"
    return out


def _fill(argv: list[str], files: dict[str, str]) -> list[str]:
    return [a.format(**files) for a in argv]


# ---------------------------------------------------------------------------------------------
# checks


def assert_refused(status: int, out: str, err: str, pattern: str) -> None:
    assert status == 2, (status, out, err)
    assert out == "", out
    lines = err.splitlines()
    assert len(lines) == 1, err  # one line: no traceback, no warning, nothing from C code
    assert lines[0].startswith("parallelgrasp: error: "), lines[0]
    assert "parallelgrasp: error: parallelgrasp" not in lines[0]
    assert re.search(pattern, lines[0]), (pattern, lines[0])


def _strict(text: str) -> object:
    def refuse(constant: str) -> None:
        raise AssertionError(f"{constant} in JSON")

    return json.loads(text, parse_constant=refuse)


def percentages(value: object, key: str = "") -> list[tuple[str, float]]:
    """Every share in a JSON value: ``*_percent`` keys and ``*_percents`` maps (not gains)."""
    found = []
    if isinstance(value, dict):
        for k, v in value.items():
            found += percentages(v, k if "percent" in k else key)
    elif isinstance(value, list):
        for v in value:
            found += percentages(v, key)
    elif isinstance(value, (int, float)) and "percent" in key and "gain" not in key:
        found.append((key, value))
    return found


def entry_point(argv: list[str], cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run(
        [sys.executable, "-m", "parallelgrasp", *argv],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        timeout=timeout,
        check=False,
    )


CASES = [
    pytest.param(kind, argv, pattern, id=f"{kind}: {' '.join(argv)[:70]}")
    for kind, cases in REFUSALS.items()
    for argv, pattern in cases
]


@pytest.mark.parametrize(("kind", "argv", "pattern"), CASES)
def test_every_case_is_one_line_and_exit_2(capfd, files, kind, argv, pattern):
    before = _snapshot(files["tmp"])
    status = main(_fill(argv, files))
    out, err = capfd.readouterr()
    assert_refused(status, out, err, pattern)
    assert _snapshot(files["tmp"]) == before  # nothing written, nothing changed


def test_every_class_through_the_entry_point(files):
    """The first case of every class, as a user runs it (2 at a time: startup is ~2 s)."""
    before = _snapshot(files["tmp"])
    firsts = {kind: cases[0] for kind, cases in REFUSALS.items()}
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        runs = {
            kind: pool.submit(entry_point, _fill(argv, files), Path(files["tmp"]))
            for kind, (argv, _) in firsts.items()
        }
    for kind, run in runs.items():
        done = run.result()
        assert "Traceback" not in done.stderr, (kind, done.stderr)
        assert_refused(done.returncode, done.stdout, done.stderr, firsts[kind][1])
    assert _snapshot(files["tmp"]) == before


@pytest.mark.parametrize(("argv", "pattern"), ANSWERS, ids=lambda v: " ".join(v)[:60])
def test_answers_print_no_nan_and_no_warning(capfd, files, argv, pattern):
    status = main(_fill(argv, files))
    out, err = capfd.readouterr()
    assert status == 0 and err == "", err
    assert not NON_FINITE.search(out), NON_FINITE.search(out)
    assert re.search(pattern, out), out


@pytest.mark.parametrize("argv", JSON_ANSWERS, ids=lambda v: " ".join(v)[:60])
def test_json_is_strict_and_percentages_are_shares(capfd, argv):
    status = main([*argv, "--json"])
    out, err = capfd.readouterr()
    assert status == 0 and err == "", err
    shares = percentages(_strict(out))
    assert shares or argv[0] in ("statics", "screws")
    for key, value in shares:
        assert 0.0 <= value <= 100.0, (key, value)


def test_info_prints_nothing_of_a_hand_it_then_refuses(capfd, monkeypatch):
    """The description is printed once the home grasp is known, never half of it."""
    from parallelgrasp.commands import info
    from parallelgrasp.errors import ModelError

    def fail(hand):
        print("home grasp ...")
        raise ModelError(hand.source, "finger chains do not match Pinocchio")

    monkeypatch.setattr(info, "_print_home_grasp", fail)
    status = main(["info"])
    out, err = capfd.readouterr()
    assert_refused(status, out, err, "finger chains do not match")


def test_numbers_are_decimal_and_nothing_else():
    """The one number parser of flags and CSV cells: what float() accepts beyond decimals."""
    from parallelgrasp.files import parse_float

    for text in ("1", "-1.5e-3", ".5", "5.", "+2E+3", "inf", "-Infinity", "nan"):
        assert parse_float(text) == float(text) or math.isnan(parse_float(text))
    for text in ("1_0", "\u0661", " 1", "1 ", "0x10", "1e", "", "--1", "in f", "1,5"):
        with pytest.raises(ValueError, match="not a number"):
            parse_float(text)


def test_version_comes_from_the_package_metadata():
    done = entry_point(["--version"], Path.cwd(), timeout=60)
    assert done.returncode == 0 and done.stderr == ""
    assert done.stdout.strip() == f"parallelgrasp {version('parallelgrasp')}"


def test_top_level_help_speaks_to_users(capfd):
    with pytest.raises(SystemExit) as exited:
        main(["--help"])
    out = capfd.readouterr().out
    assert exited.value.code == 0
    assert "thin wrappers" not in out and "Command line:" not in out
    with pytest.raises(SystemExit):
        main(["workspace", "--help"])
    out = capfd.readouterr().out
    assert "{'orientation'" not in out and "orientation 181, position 61" in out


# ---------------------------------------------------------------------------------------------
# long jobs killed: nothing partial, nothing temporary


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def _temporaries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def _wait_clean(folder: Path, seconds: float = 10.0) -> list[str]:
    """Hidden entries left in ``folder`` once the killed job's watcher had time to act."""
    deadline = time.monotonic() + seconds
    while _temporaries(folder) and time.monotonic() < deadline:
        time.sleep(0.05)
    return _temporaries(folder)


def _kill_when(argv: list[str], folder: Path, ready, timeout: float = 120) -> bool:
    """Start the command, SIGKILL it once ``ready()`` holds; True if it was killed running."""
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    process = subprocess.Popen(
        [sys.executable, "-m", "parallelgrasp", *argv],
        cwd=folder,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + timeout
    try:
        while process.poll() is None and time.monotonic() < deadline:
            if ready():
                process.send_signal(signal.SIGKILL)
                break
            time.sleep(0.001)
        process.wait(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    return process.returncode == -signal.SIGKILL


def test_killed_explore_leaves_a_checkpoint_or_nothing_and_no_temporary_file(tmp_path, capfd):
    argv = ["explore", "orientation", "--resolution", "61", "--sample-stride", "2"]
    argv += ["--steps", "r=40", "--save", "run.npz", "--json"]

    def writing() -> bool:  # a checkpoint being written, or one written
        names = os.listdir(tmp_path)
        return any(n.endswith(".tmp") for n in names) or "run.npz" in names

    assert _kill_when(argv, tmp_path, writing)
    assert _wait_clean(tmp_path) == []
    if (tmp_path / "run.npz").exists():  # complete, resumable
        with np.load(tmp_path / "run.npz") as data:
            assert str(data["result"]) == "" and data["done"].sum() < 40


def test_killed_workspace_save_leaves_the_old_file_or_the_new_one(tmp_path):
    target = tmp_path / "map.npz"
    target.write_bytes(b"previous")
    argv = ["workspace", "position", "--resolution", "41", "--save", "map.npz"]

    def writing() -> bool:
        return any(n.endswith(".tmp") for n in os.listdir(tmp_path))

    killed = _kill_when(argv, tmp_path, writing)
    assert _wait_clean(tmp_path) == []
    data = target.read_bytes()
    if killed and data == b"previous":
        return  # killed while writing: the previous file stands
    with np.load(target) as saved:  # or the write had completed: the whole new file
        assert saved["poses"].shape == (41**3, 6)


def test_killed_reproduce_leaves_no_output_folder_and_no_staging(tmp_path):
    argv = ["reproduce", "--quick", "--out", "out"]

    def staged() -> bool:
        return any(n.startswith(".reproduce-") for n in os.listdir(tmp_path))

    assert _kill_when(argv, tmp_path, staged)
    assert _wait_clean(tmp_path) == []
    assert not (tmp_path / "out").exists()


def test_leftovers_of_a_killed_run_are_removed_and_live_ones_kept(tmp_path, capfd):
    dead = _dead_pid()
    leftover = tmp_path / f".map.npz.{dead}.abcd1234.tmp"
    leftover.write_bytes(b"partial")
    live = tmp_path / f"{owned_prefix('.map.npz.')}live5678.tmp"  # our own: a running writer
    live.write_bytes(b"in progress")
    other = tmp_path / f".map.npz.extra.{dead}.abcd1234.tmp"  # another file's name
    other.write_bytes(b"not ours")
    staging = tmp_path / f".reproduce-{dead}.wxyz9876"
    staging.mkdir()
    (staging / "report.md").write_text("partial")
    argv = ["workspace", "orientation", "--resolution", "3", "--save", str(tmp_path / "map.npz")]
    assert main(argv) == 0
    capfd.readouterr()
    assert not leftover.exists() and live.exists() and other.exists()
    assert remove_leftovers(tmp_path, ".reproduce-") == [staging]
    assert not staging.exists()


def test_memory_refusal_names_the_estimate_and_the_limit(capfd):
    assert main(["workspace", "position", "--resolution", "2000"]) == 2
    line = capfd.readouterr().err.strip()
    figures = re.findall(r"([\d.]+) (kB|MB|GB|TB|PB)", line)
    assert len(figures) == 2, line
    scale = {"kB": 1e3, "MB": 1e6, "GB": 1e9, "TB": 1e12, "PB": 1e15}
    estimate, limit = (float(v) * scale[u] for v, u in figures)
    assert estimate > limit
    # 2000^3 poses at the stated 5 kiB a pose; three significant digits in the message
    assert math.isclose(estimate, 2000**3 * 5 * 1024, rel_tol=5e-3)


# ---------------------------------------------------------------------------------------------
# schedulers that are not: refused in bounded time, naming the address


@pytest.fixture
def fake_scheduler():
    """A TCP server on 127.0.0.1 that answers like ``kind`` ("silent" or "http")."""
    import socket
    import threading

    servers = []

    def start(kind: str) -> str:
        server = socket.create_server(("127.0.0.1", 0))
        servers.append(server)

        def serve() -> None:
            with contextlib.suppress(OSError):
                while True:
                    connection, _ = server.accept()
                    servers.append(connection)
                    if kind == "http":
                        connection.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")

        threading.Thread(target=serve, daemon=True).start()
        return f"tcp://127.0.0.1:{server.getsockname()[1]}"

    yield start
    for item in servers:
        item.close()


@pytest.mark.parametrize(
    ("kind", "pattern"),
    [
        ("silent", r"tcp://127.0.0.1:\d+ did not answer within 0.5 s: not a Dask scheduler"),
        ("http", r"tcp://127.0.0.1:\d+ answered 'HTTP/1.1'\.\.\., not as a Dask scheduler"),
    ],
)
def test_a_server_that_is_no_scheduler_is_refused_in_bounded_time(
    capfd, tmp_path, monkeypatch, fake_scheduler, kind, pattern
):
    from parallelgrasp.synthesis import cluster

    monkeypatch.setattr(cluster, "PROBE_SECONDS", 0.5)
    address = fake_scheduler(kind)
    started = time.monotonic()
    status = main([*SWEEP[:-2], "--out", str(tmp_path / "s"), "--scheduler", address])
    seconds = time.monotonic() - started
    out, err = capfd.readouterr()
    assert_refused(status, out, err, pattern)
    assert seconds < 10, seconds  # the probe's 0.5 s and the checks; never Dask's 20 s wait
    assert not (tmp_path / "s").exists()  # nothing partial: no folder, no store


# ---------------------------------------------------------------------------------------------
# a killed synthesize: its LocalCluster's workers end with it


def _descendants(pid: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            with contextlib.suppress(OSError, ValueError, IndexError):
                parent = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
                children.setdefault(parent, []).append(int(entry.name))
    found, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def _running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _is_worker(pid: int) -> bool:
    with contextlib.suppress(OSError):
        return b"multiprocessing.spawn" in Path(f"/proc/{pid}/cmdline").read_bytes()
    return False


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="Linux /proc")
def test_killed_synthesize_leaves_no_worker_running(tmp_path):
    """SIGKILL while the workers start: every worker process ends within seconds."""
    argv = ["synthesize", "--vary", "palm_diameter=1.8:2.2:4", "--resolution", "5"]
    argv += ["--workers", "2", "--out", "out"]
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    process = subprocess.Popen(
        [sys.executable, "-m", "parallelgrasp", *argv], cwd=tmp_path, env=env,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    workers: set[int] = set()
    deadline = time.monotonic() + 120
    try:
        while process.poll() is None and time.monotonic() < deadline and not workers:
            workers = {p for p in _descendants(process.pid) if _is_worker(p)}
            time.sleep(0.005)
        assert workers, "no worker process was seen starting"
        time.sleep(0.3)  # the workers are importing now (about a second): Dask cannot see yet
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == -signal.SIGKILL
    deadline = time.monotonic() + 1.0  # a worker importing Dask takes longer than this
    while any(_running(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    left = [p for p in workers if _running(p)]
    for pid in left:  # do not leave them behind for the next test either
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)
    assert left == [], "workers outlived their parent"


def test_a_store_garbled_while_the_sweep_runs_stops_it_in_one_line(capfd, tmp_path, monkeypatch):
    """A chunk found garbled on writing: one line; the cells stored before it stand."""
    from parallelgrasp.synthesis import run

    original = run._Work._store
    stored = []

    def store_then_garble(self, batch, records, client, bar):
        original(self, batch, records, client, bar)
        stored.extend(batch)
        (self.store.path / "status" / "c" / "0").write_bytes(b"\x00\x01garbage")

    monkeypatch.setattr(run._Work, "_store", store_then_garble)
    out = tmp_path / "s"
    status = main(["synthesize", "--vary", "palm_diameter=1.8:2.2:3", "--resolution", "5",
                   "--workers", "0", "--out", str(out)])  # fmt: skip
    printed, err = capfd.readouterr()
    assert_refused(status, printed, err, r"--out: .*synthesis.zarr was damaged while the sweep")
    assert len(stored) == 1  # the second write found the damage
    assert not (out / "summary.json").exists()  # no summary of a sweep that did not finish


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="Linux /proc")
def test_a_lifeline_child_dies_with_its_killed_parent_and_no_other(tmp_path):
    """The mechanism alone: a child started inside lifeline() dies when its parent is killed
    inside it; one started outside any lifeline is left alone."""
    program = (
        "import subprocess, sys, time\n"
        "from parallelgrasp.lifeline import lifeline\n"
        "sleep = [sys.executable, '-c', 'import time; time.sleep(120)']\n"
        "outside = subprocess.Popen(sleep)\n"
        "with lifeline():\n"
        "    inside = subprocess.Popen(sleep)\n"
        "    print(inside.pid, outside.pid, flush=True)\n"
        "    time.sleep(120)\n"
    )
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    parent = subprocess.Popen([sys.executable, "-c", program], env=env, stdout=subprocess.PIPE,
                              text=True)  # fmt: skip
    try:
        inside, outside = (int(v) for v in parent.stdout.readline().split())
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=30)
        deadline = time.monotonic() + 5
        while _running(inside) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert not _running(inside), "the child of the lifeline outlived its parent"
        assert _running(outside)  # not marked: nothing but its own end ends it
    finally:
        for pid in (inside, outside):
            with contextlib.suppress(OSError, NameError, UnboundLocalError):
                os.kill(pid, signal.SIGKILL)
