"""Cost of the HTML report over the work it reports on, per clip and terrain.

For each clip on each terrain: the wall-clock seconds of ``compare`` (the edit and the two physics
checks: the baseline any report pays), of the plots and of the pictures, the report's total as a
multiple of that baseline, and the file size. Run in one process, one after another; the machine's
load average is printed with the table (the 2-core machines are shared, wall time follows load).

Run: MUJOCO_GL=egl /work/venv/bin/python benchmarks/bench_report.py [CLIP.bvh ...] [--terrain NAME ...]
     [--frames N] [--out FOLDER]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import warnings
from pathlib import Path

import numpy as np

from physedit.errors import PhyseditWarning
from physedit.motion import read_bvh
from physedit.reports.comparison import compare
from physedit.reports.html import write_report
from physedit.terrain import shipped

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = sorted((ROOT / "tests" / "data").glob("*.bvh"))
TERRAINS = ("bumps", "rough_bumps", "slope", "stairs_up", "stairs_down", "rubble")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("clips", nargs="*", type=Path, default=BUNDLED)
    parser.add_argument("--terrain", action="append", dest="terrains")
    parser.add_argument("--frames", type=int, default=6)
    parser.add_argument(
        "--out", type=Path, help="keep the reports here (default: a temporary folder)"
    )
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="physedit-reports-"))
    out.mkdir(parents=True, exist_ok=True)
    print(f"load average {os.getloadavg()[0]:.2f}; reports in {out}")
    print(
        f"{'clip':34} {'terrain':12} {'frames':>6} {'compare s':>9} {'plots s':>7} {'pictures s':>10} "
        f"{'total s':>7} {'x compare':>9} {'MB':>5}  naive/edited failed"
    )
    ratios = []
    for clip in args.clips:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhyseditWarning)
            motion = read_bvh(clip)
        for name in args.terrains or TERRAINS:
            terrain = shipped(name)
            comparison = compare(motion, terrain)
            baseline = sum(comparison.seconds.values())
            written = write_report(out / f"{clip.stem}-{name}.html", comparison, frames=args.frames)
            stages = written.seconds
            total = sum(stages.values())
            ratios.append(total / baseline)
            print(
                f"{clip.stem:34} {name:12} {motion.num_frames:6d} {baseline:9.2f} {stages.get('plots', 0):7.2f} "
                f"{stages.get('pictures', 0):10.2f} {total:7.2f} {total / baseline:9.2f} "
                f"{written.path.stat().st_size / 1e6:5.2f}  {len(comparison.naive_check.failed)}/{len(comparison.edited_check.failed)}"
            )
    print(f"median report / compare: {np.median(ratios):.2f}x over {len(ratios)} reports")


if __name__ == "__main__":
    main()
