"""The spline solver on every walking, running and stepping clip and every shipped terrain.

For each clip in ../shared/mocap (seen from the repository root; tests/data when absent) and each
terrain, in one run: detect the contacts, transplant them (placed along +x, across the features),
solve with physedit.edit, and print the acceptance figures of physedit.editing.evaluation next to
those of the baseline measured in the same run: the transplanted clip before editing (placed and
raised by the transplant's smooth root offset, nothing else). Then the solve time of a 1200-frame
clip (median of repeats) and its ratio to the clip's duration.

Columns: planted = max distance of a planted point from its target [mm]; pen = deepest foot point
below the terrain [mm]; slide = max drift of a planted point within its contact [mm]; jerk = RMS
angular jerk edited / original; hf = share of the change's spectral energy above 1 / (finest knot
spacing); dev = mean / max joint-angle change [deg]; root = mean root path change [mm].

Run: python benchmarks/bench_edit.py [--clips NAME,...] [--terrains NAME,...] [--repeats N] [--solver S]
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings
from dataclasses import replace
from pathlib import Path

import physedit
from physedit.editing.edit import edit, evaluate_result, prepare, solver_function
from physedit.editing.result import EditReport
from physedit.terrain import shipped

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "mocap"
#: The walking, running and stepping clips of ../shared/mocap (not the jump or the punches).
CLIPS = (
    "02_01-walk",
    "07_01-walk",
    "08_01-walk",
    "07_04-slow_walk",
    "07_12-brisk_walk",
    "09_12-navigate_walk_forward_backward_sideways",
    "02_03-run_jog",
    "09_01-run",
    "03_01-walk_on_uneven_terrain",
    "03_02-walk_on_uneven_terrain",
    "03_03-walk_on_uneven_terrain_long",
)
TERRAINS = ("flat", "bumps", "rough_bumps", "slope", "stairs_up", "stairs_down", "rubble")
TIMING_FRAMES = 1200


def clip_paths(names: list[str]) -> list[Path]:
    folder = SHARED if SHARED.is_dir() else ROOT / "tests" / "data"
    return [p for name in names if (p := folder / f"{name}.bvh").exists()]


def evaluate_motion(result, motion, terrain):
    """The acceptance figures of ``motion`` in place of the result's edited one."""
    return evaluate_result(replace(result, motion=motion), terrain)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clips", default=",".join(CLIPS))
    parser.add_argument("--terrains", default=",".join(TERRAINS))
    parser.add_argument("--repeats", type=int, default=5, help="repeats of the 1200-frame timing")
    parser.add_argument("--solver", default="spline")
    args = parser.parse_args()
    warnings.simplefilter("ignore", physedit.PhyseditWarning)
    terrains = {name: shipped(name) for name in args.terrains.split(",")}
    header = (
        f"{'clip':<14}{'terrain':<12}{'frames':>6}{'ms':>6}{'lv':>3}{'cl':>3} | {'planted':>7}{'pen':>7}{'slide':>6}"
        f"{'jerk':>6}{'hf%':>6}{'dev':>11}{'root':>6} | {'base planted':>12}{'pen':>7} | ok"
    )
    print(header)
    print("-" * len(header))
    rows = []
    for path in clip_paths(args.clips.split(",")):
        motion = physedit.read_bvh(path)
        for name, terrain in terrains.items():
            prepared = prepare(motion, terrain)
            result = replace(
                solver_function(args.solver)(prepared.start, terrain, prepared.problem),
                constraints=prepared.constraints,
                original=prepared.start,
            )
            figures = evaluate_result(result, terrain)
            base = evaluate_motion(result, prepared.baseline(), terrain)
            report: EditReport = result.report
            rows.append((figures, report, base))
            print(
                f"{path.stem[:13]:<14}{name:<12}{motion.num_frames:>6}{report.time_s * 1000:>6.0f}{report.levels:>3}"
                f"{report.details.get('clearance_rounds', 0):>3} | {figures.planted_error_max_mm:>7.2f}"
                f"{figures.penetration_max_mm:>7.2f}{figures.slide_max_mm:>6.2f}{figures.jerk_ratio_rms:>6.2f}"
                f"{100 * figures.hf_fraction_of_change:>6.2f}{figures.joint_angle_change_mean_deg:>5.1f}/"
                f"{figures.joint_angle_change_max_deg:<5.0f}{figures.root_change_mean_mm:>6.0f} | "
                f"{base.planted_error_max_mm:>12.1f}{base.penetration_max_mm:>7.1f} | {'yes' if figures.passed else 'NO'}",
                flush=True,
            )
    if rows:
        passed = sum(f.passed for f, _, _ in rows)
        med = lambda values: statistics.median(values)
        print(
            f"\n{passed}/{len(rows)} cases pass (planted <= 2 mm, penetration <= 2 mm, slide <= 5 mm). Medians: "
            f"planted {med([f.planted_error_max_mm for f, _, _ in rows]):.2f} mm (baseline "
            f"{med([b.planted_error_max_mm for _, _, b in rows]):.1f}), penetration "
            f"{med([f.penetration_max_mm for f, _, _ in rows]):.2f} mm (baseline {med([b.penetration_max_mm for _, _, b in rows]):.1f}), "
            f"jerk ratio {med([f.jerk_ratio_rms for f, _, _ in rows]):.2f} (max {max(f.jerk_ratio_rms for f, _, _ in rows):.2f}), "
            f"solve {med([r.time_s for _, r, _ in rows]) * 1000:.0f} ms"
        )
    timing(args.repeats, args.solver)


def timing(repeats: int, solver: str) -> None:
    """Median solve time of a 1200-frame clip on the bumps, against the clip's duration."""
    paths = [p for p in clip_paths(list(CLIPS)) if physedit.read_bvh(p).num_frames >= TIMING_FRAMES]
    if not paths:
        print(f"\nno clip of {TIMING_FRAMES} frames for the timing")
        return
    motion = physedit.read_bvh(paths[0])[:TIMING_FRAMES]
    terrain = shipped("bumps")
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        edit(motion, terrain, solver=solver)
        times.append(time.perf_counter() - started)
    seconds = statistics.median(times)
    print(
        f"\n{TIMING_FRAMES} frames of {paths[0].stem} ({motion.duration:.1f} s) on bumps: edit (detection, transplant and "
        f"solve) {seconds * 1000:.0f} ms median of {repeats}, {motion.duration / seconds:.1f}x real time"
    )


if __name__ == "__main__":
    main()
