"""Browse the orientation workspace of the paper's hand in a meshcat page.

    python scripts/browse_grasps.py                   # writes out/browse_grasps.html
    python scripts/browse_grasps.py PAGE.html         # writes PAGE.html (no server, no network)
    python scripts/browse_grasps.py --serve           # serves http://127.0.0.1:7000/static/

The page steps through the slice's grasps (slider, arrow keys): hand, object, friction cones,
fingertip forces, and the slice as a cloud of contact-plane normals coloured by torque.
"""

import argparse
import time
from pathlib import Path

from parallelgrasp import load_hand, make_slice, map_workspace
from parallelgrasp.viewer import GraspViewer

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("page", nargs="?", default="out/browse_grasps.html", help="page to write")
parser.add_argument("--serve", action="store_true", help="serve on 127.0.0.1 until Ctrl-C")
args = parser.parse_args()

hand = load_hand()
result = map_workspace(hand, make_slice(hand, "orientation", 121))
with GraspViewer(hand, serve=args.serve) as viewer:
    frames = viewer.show_workspace(result)
    print(f"{frames.count} grasps to browse; {result.feasible_percent:.2f} % feasible")
    viewer.show([0.0, 0.0, 2.5, 0.0, 0.0, 0.0])  # out of reach: a message, nothing changes
    if args.serve:
        print(f"open {viewer.url}  (Ctrl-C stops)")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    else:
        Path(args.page).parent.mkdir(parents=True, exist_ok=True)
        print(f"wrote {viewer.export(args.page)}")
