"""Write the example meshes of ``models/examples/meshes/`` with trimesh (nothing downloaded).

    python scripts/make_example_meshes.py

``capsule.stl``: a capsule of radius 32.5 mm whose hemispheres' centres are 50 mm apart,
along z, 32 segments round, turned half a segment about z so that a flat side faces each of
+-x and +-y; the file's origin is 30 mm below its middle (where a CAD file might put it, at
the part's base), so the loader's move to the mass centre is not a no-op. Binary STL, 50
bytes a face.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

MESHES = Path(__file__).resolve().parents[1] / "models" / "examples" / "meshes"


def capsule():
    """The example capsule, its origin 30 mm below its middle."""
    import trimesh

    mesh = trimesh.creation.capsule(height=0.05, radius=0.0325, count=[16, 32])
    mesh.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 32, [0, 0, 1]))
    mesh.apply_translation([0.0, 0.0, 0.03])
    return mesh


def main(argv: list[str] | None = None) -> int:
    """Write the meshes (``--out`` another folder)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=MESHES)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "capsule.stl"
    capsule().export(path)
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
