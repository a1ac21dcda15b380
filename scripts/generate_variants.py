"""Generate hand variants from xacro parameters and compare their workspaces.

    python scripts/generate_variants.py [OUT_DIR]

Writes one URDF per variant (loadable by Pinocchio and yourdfpy) and prints, for each, the
feasible share of the orientation workspace under the paper's load.
"""

import sys
from pathlib import Path

from parallelgrasp import generate_urdf, load_urdf, make_slice, map_workspace
from parallelgrasp.model import load_with_yourdfpy

VARIANTS = {
    "paper": {},
    "wide_palm": {"palm_diameter": 2.4},
    "long_distal": {"distal_length": 0.8},
    "small_object": {"object_diameter": 0.6},
}


def main(out_dir: str = "variants") -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for name, params in VARIANTS.items():
        urdf = generate_urdf(params=params)
        (out / f"{name}.urdf").write_text(urdf)
        load_with_yourdfpy(urdf)  # a second parser must accept it too
        hand = load_urdf(urdf, name)
        result = map_workspace(hand, make_slice(hand, "orientation", resolution=61))
        print(
            f"{name:13s} {hand.finger_count} fingers  kinematic {result.kinematic_count:5d}  "
            f"feasible {result.feasible_percent:6.2f} %  -> {out / (name + '.urdf')}"
        )


if __name__ == "__main__":
    main(*sys.argv[1:])
