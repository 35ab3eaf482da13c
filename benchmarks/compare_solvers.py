"""Both editing solvers side by side on the same clips, terrains and constraints.

For every walking, running and stepping clip in ../shared/mocap (seen from the project root) and every
shipped terrain, runs ``physedit.edit`` with solver="spline" and solver="spacetime" on the same detected
and transplanted constraints and prints the acceptance figures of ``physedit.editing.evaluation`` for
each: planted error, penetration, slide [mm], jerk ratio, high-frequency share of the change, mean and
max joint-angle change [deg], mean root change [mm], and the solve time [s], with the ratios
spacetime / spline of the deviation and the time. The high-frequency cutoff is the spline solver's
finest knot spacing for both (4 frames at 120 fps), so the two are measured alike.

Then the solve time of a 1200-frame clip (09_12, the first 1200 frames, on bumps) for both.

Usage (from the project root):
    python benchmarks/compare_solvers.py [--clips 02_01 09_01 ...] [--terrains bumps slope ...]
        [--json results.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
import warnings
from pathlib import Path

import physedit
from physedit.contacts import find_foot_points
from physedit.editing.edit import constraint_samples, edit, foot_point_set
from physedit.editing.evaluation import evaluate_edit
from physedit.terrain import shipped, shipped_names

MOCAP = Path(__file__).resolve().parents[1] / ".." / "shared" / "mocap"
#: Walking, running and stepping clips (MANIFEST.md); 02_04 (jump) and 02_05 (punches) are left out.
LOCOMOTION = ("02_01", "07_01", "08_01", "07_04", "07_12", "09_12", "02_03", "09_01", "03_01", "03_02", "03_03")
SOLVERS = ("spline", "spacetime")
FINEST_SPACING_FRAMES = 4.0
LONG_CLIP, LONG_FRAMES = "09_12", 1200


def clip_path(prefix: str) -> Path:
    matches = sorted(MOCAP.glob(f"{prefix}-*.bvh"))
    if not matches:
        sys.exit(f"compare_solvers: no clip {prefix}-*.bvh in {MOCAP}")
    return matches[0]


def run_case(motion, terrain) -> dict:  # noqa: ANN001
    """Both solvers on one clip and terrain: {solver: figures}."""
    out = {}
    found = find_foot_points(motion.skeleton)
    points = foot_point_set(motion.skeleton, found)
    for solver in SOLVERS:
        started = time.perf_counter()
        result = edit(motion, terrain, solver=solver)
        elapsed = time.perf_counter() - started
        samples = constraint_samples(motion.skeleton, result.constraints, found)
        figures = evaluate_edit(result.original, result.motion, terrain, samples, points, FINEST_SPACING_FRAMES)
        out[solver] = {
            **figures.to_dict(),
            "solve_s": result.report.time_s,
            "edit_s": elapsed,
            "iterations": result.report.iterations,
            "converged": result.report.converged,
        }
    return out


HEADER = (
    f"{'clip':6s} {'terrain':12s} {'solver':9s} {'plant':>6s} {'pen':>7s} {'slide':>6s} {'jerk':>5s} "
    f"{'hf%':>5s} {'ang':>5s} {'angmax':>6s} {'root':>6s} {'time':>6s} {'ok':>3s}"
)


def row(clip: str, terrain: str, solver: str, f: dict) -> str:
    return (
        f"{clip:6s} {terrain:12s} {solver:9s} {f['planted_error_max_mm']:6.2f} {f['penetration_max_mm']:7.2f} "
        f"{f['slide_max_mm']:6.2f} {f['jerk_ratio_rms']:5.2f} {100 * f['hf_fraction_of_change']:5.2f} "
        f"{f['joint_angle_change_mean_deg']:5.2f} {f['joint_angle_change_max_deg']:6.1f} "
        f"{f['root_change_mean_mm']:6.1f} {f['solve_s']:6.2f} {'yes' if f['passed'] else 'NO':>3s}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clips", nargs="+", default=list(LOCOMOTION), help="clip prefixes, e.g. 02_01")
    parser.add_argument("--terrains", nargs="+", default=list(shipped_names()), help="shipped terrain names")
    parser.add_argument("--json", type=Path, help="write every figure to this JSON file")
    parser.add_argument("--skip-long", action="store_true", help="leave out the 1200-frame timing")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore", physedit.PhyseditWarning)
    terrains = {name: shipped(name) for name in args.terrains}
    results: dict = {}
    print(HEADER)
    for prefix in args.clips:
        motion = physedit.read_bvh(clip_path(prefix))
        for name, terrain in terrains.items():
            try:
                case = run_case(motion, terrain)
            except physedit.PhyseditError as error:
                print(f"{prefix:6s} {name:12s} failed: {error}")
                continue
            results[f"{prefix}/{name}"] = case
            for solver in SOLVERS:
                print(row(prefix, name, solver, case[solver]), flush=True)
    if results:
        summarize(results)
    if not args.skip_long:
        results["long_clip"] = long_clip_timing()
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    return 0


def summarize(results: dict) -> None:
    """Pass counts and median ratios spacetime / spline over all cases."""
    cases = list(results.values())
    print()
    for solver in SOLVERS:
        passed = sum(case[solver]["passed"] for case in cases)
        print(f"{solver:9s} passed {passed}/{len(cases)}; median solve time {statistics.median(c[solver]['solve_s'] for c in cases):.2f} s")
    for key, label in (
        ("joint_angle_change_mean_deg", "mean joint-angle change"),
        ("root_change_mean_mm", "mean root change"),
        ("jerk_ratio_rms", "jerk ratio"),
        ("solve_s", "solve time"),
    ):
        ratios = [c["spacetime"][key] / c["spline"][key] for c in cases if c["spline"][key] > 0]
        if ratios:
            print(f"median ratio spacetime / spline, {label}: {statistics.median(ratios):.2f}")


def long_clip_timing() -> dict:
    motion = physedit.read_bvh(clip_path(LONG_CLIP))[:LONG_FRAMES]
    terrain = shipped("bumps")
    out = {}
    print(f"\n{LONG_FRAMES}-frame clip ({LONG_CLIP}, {motion.duration:.1f} s of motion) on bumps:")
    for solver in SOLVERS:
        result = edit(motion, terrain, solver=solver)
        out[solver] = {"solve_s": result.report.time_s, "iterations": result.report.iterations}
        print(f"  {solver:9s} solve {result.report.time_s:.2f} s ({result.report.iterations} iterations, "
              f"{result.report.time_s / motion.duration:.2f} x real time)")
    print(f"  ratio spacetime / spline: {out['spacetime']['solve_s'] / out['spline']['solve_s']:.1f}")
    return out


if __name__ == "__main__":
    raise SystemExit(main())
