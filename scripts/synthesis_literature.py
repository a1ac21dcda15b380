"""Test the follow-up literature's synthesis claims with our sweeps; write docs/synthesize.md.

    python scripts/synthesis_literature.py [--quick] [--workers N] [--data DIR] [--out FILE.md]

Runs four ``synthesize`` sweeps of the paper's hand (palm x object diameter and proximal x
distal length, on the orientation and the position slice) on a Dask LocalCluster (``--workers
0``: in this process), resuming any found in ``--data``. The section replaces the text between
the markers of ``--out`` (a new file gets a title and the section); its heat map is copied
beside it as ``synthesize_literature.png``. ``parallelgrasp reproduce`` computes the same section
into its report.
"""

import argparse
import shutil
import time
from pathlib import Path

from parallelgrasp.synthesis.literature import literature_section

ROOT = Path(__file__).resolve().parents[1]
BEGIN, END = "<!-- literature:begin -->", "<!-- literature:end -->"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny grids")
    parser.add_argument("--workers", type=int, help="LocalCluster workers; 0: in this process")
    parser.add_argument("--data", default=str(ROOT / "out" / "synthesis-literature"))
    parser.add_argument("--out", default=str(ROOT / "docs" / "synthesize.md"))
    args = parser.parse_args()
    data, target = Path(args.data), Path(args.out)
    started = time.perf_counter()

    def step(label, work):
        print(f"{label} ...", flush=True)
        return work()

    section = literature_section(data, data, quick=args.quick, workers=args.workers, step=step)
    markdown = section["markdown"]
    name = "synthesize_literature.png"  # beside the page, under the name the page links
    shutil.copyfile(data / section["figure"], target.parent / name)
    markdown = markdown.replace(f"]({section['figure']})", f"]({name})")
    seconds = time.perf_counter() - started
    note = f"This run: {seconds:.0f} s (sweeps already stored in --data are resumed, not redone)."
    block = f"{BEGIN}\n## {section['title']}\n\n{markdown}\n\n{note}\n{END}"
    text = target.read_text() if target.exists() else "# Dimensional synthesis\n\n" + BEGIN + END
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{target} has no {BEGIN} ... {END} markers")
    head, rest = text.split(BEGIN, 1)
    target.write_text(head + block + rest.split(END, 1)[1])
    print(f"wrote {target} ({len(section['rows'])} rows) in {seconds:.0f} s")


if __name__ == "__main__":
    main()
