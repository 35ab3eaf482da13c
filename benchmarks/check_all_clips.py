"""The physics check on every shared clip on flat ground, and on the walks fitted to each shipped terrain.

Part 1: each clip of the mocap folder on the plane z = 0, as captured. Part 2: each straight walk on
each shipped terrain, naive (the clip laid along +x and raised onto the terrain under its stance
feet, no joint changed: ``physedit.editing.edit.prepare(...).baseline()``) against edited
(``physedit.edit``, spline solver). Prints Markdown tables of the summary figures, the verdict and
the metrics that failed.

Run: /work/venv/bin/python benchmarks/check_all_clips.py [MOCAP_FOLDER] [--flat-only] [--json OUT.json]
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from pathlib import Path

import physedit
from physedit.editing.edit import prepare
from physedit.errors import PhyseditWarning
from physedit.motion import read_bvh
from physedit.physics import build_humanoid, check
from physedit.reports import report_to_dict
from physedit.terrain import shipped, shipped_names

ROOT = Path(__file__).resolve().parents[1]
MOCAP = ROOT.parent / "shared" / "mocap"
#: The straight walks (CMU index "walk"; 09_12 turns and leaves a 20 m terrain's features).
WALKS = ("02_01-walk", "07_01-walk", "08_01-walk", "07_04-slow_walk", "07_12-brisk_walk")
#: Columns: metric, heading, scale from the metric's unit, format.
COLUMNS = (
    ("penetration_feet_max", "feet pen. max [mm]", 1000, ".0f"),
    ("penetration_body_max", "body pen. max [mm]", 1000, ".0f"),
    ("floating_mean", "float mean [mm]", 1000, ".0f"),
    ("floating_p95", "float p95 [mm]", 1000, ".0f"),
    ("skate_max", "skate max [mm]", 1000, ".0f"),
    ("gmd_skating_ratio", "GMD skate", 1, ".3f"),
    ("physdiff_phys_err", "PhysDiff err [mm]", 1, ".0f"),
    ("zmp_inside_share", "ZMP inside", 1, ".2f"),
    ("residual_force_mean", "resid. F mean [%BW]", 1, ".1f"),
    ("residual_force_p95", "resid. F p95 [%BW]", 1, ".1f"),
    ("residual_moment_p95", "resid. M p95 [%BW*h]", 1, ".1f"),
    ("torque_peak_ratio", "torque/limit", 1, ".2f"),
)


def _row(label: str, report) -> str:
    cells = [f"{report[name] * scale:{fmt}}" for name, _, scale, fmt in COLUMNS]
    failed = ", ".join(m.name for m in report.failed) or "-"
    return (
        f"| {label} | {'pass' if report.passed else 'FAIL'} | "
        + " | ".join(cells)
        + f" | {failed} |"
    )


def _header(first: str) -> str:
    headings = [heading for _, heading, _, _ in COLUMNS]
    return (
        f"| {first} | verdict | "
        + " | ".join(headings)
        + " | failed |\n|"
        + "---|" * (len(COLUMNS) + 3)
    )


def _load(path: Path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhyseditWarning)
        return read_bvh(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mocap", nargs="?", type=Path, default=MOCAP, help="folder of BVH clips")
    parser.add_argument("--flat-only", action="store_true", help="only part 1")
    parser.add_argument("--json", type=Path, help="write every report's JSON document here")
    args = parser.parse_args()
    documents: dict = {"flat": {}, "terrains": {}}

    print("## Part 1: every clip on flat ground (z = 0), as captured\n")
    print(_header("clip"))
    started = time.perf_counter()
    for path in sorted(args.mocap.glob("*.bvh")):
        report = check(_load(path))
        documents["flat"][path.stem] = report_to_dict(report)
        print(_row(path.stem, report))
    print(f"\n({time.perf_counter() - started:.1f} s)")
    if args.flat_only:
        return _write(args.json, documents)

    print("\n## Part 2: walks on the shipped terrains, naive vs edited (spline solver)\n")
    print(_header("walk on terrain, naive / edited"))
    started = time.perf_counter()
    terrains = {name: shipped(name) for name in shipped_names()}
    for walk in WALKS:
        path = args.mocap / f"{walk}.bvh"
        if not path.exists():
            continue
        motion = _load(path)
        humanoid = build_humanoid(motion.skeleton)
        for name, terrain in terrains.items():
            naive = prepare(motion, terrain).baseline()
            edited = physedit.edit(motion, terrain).motion
            naive_report = check(naive, terrain, humanoid=humanoid)
            edited_report = check(edited, terrain, humanoid=humanoid)
            documents["terrains"][f"{walk} on {name}"] = {
                "naive": report_to_dict(naive_report),
                "edited": report_to_dict(edited_report),
            }
            print(_row(f"{walk} on {name}, naive", naive_report))
            print(_row(f"{walk} on {name}, edited", edited_report))
    print(f"\n({time.perf_counter() - started:.1f} s)")
    _write(args.json, documents)


def _write(path: Path | None, documents: dict) -> None:
    if path is not None:
        path.write_text(json.dumps(documents, indent=1) + "\n")


if __name__ == "__main__":
    main()
