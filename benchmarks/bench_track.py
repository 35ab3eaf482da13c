"""Physics tracking of every shared clip on flat ground and of edited walks on the shipped terrains.

For each clip and controller: whether the whole clip was tracked, the time tracked (and of how
much), the global and root-relative MPJPE over the tracked frames, the simulated feet's slip (the
tracking metric foot_slip_speed_mean [m/s]: MPJPE alone does not show feet that slide) and how deep
they sink (foot_depth_median and foot_depth_p95 [mm], the deepest foot contact per frame), and the
speed as a multiple of real time (simulated seconds over wall seconds of the simulation, measured in
the same run; the baseline is real time itself). Each clip is cut to its first --max-seconds so that
the run stays bounded on the shared 2-core machine; the load average is printed with the table
because wall time follows it. The sampler's outcome on one clip is chaotic in its seed (and in any
setting): a search that falls starts again with the next seed, up to SamplerSettings.restarts (2)
times, the k-th from k x SamplerSettings.rewind (3 s) before the longest fall (--restarts N, --rewind
S; the "why" column names the restart that gave a result and where it started); --seeds N tracks each
clip with seeds 0..N-1, one row each (use --restarts 0 with it), so that the summary counts a share
of searches.

Each shared clip is tracked on the ground it was captured on (``physedit.terrain.captured_terrain``,
built from the whole clip before it is cut): for 10 of the 13 a floor plane 2.6-5.0 cm above z = 0,
tilted by up to 2 % (where their feet rest, as contact detection and the humanoid's soles place
them), for the 03_0x clips raised blocks on a floor. --z0 tracks them on the plane z = 0 instead,
3-5 cm below where their feet stand.

Edited walks: each walk (--walks) edited onto each shipped terrain with ``physedit.edit`` (spline
solver, path laid along +x), then tracked on that terrain (a plane for flat and slope, else its
height field).

--residual tracks in residual mode (the sampler only) and adds the help the root residual gave:
mean and 95th percentile of its force [%BW], next to the least help the clip's inverse dynamics
asks for (the check's residual_force_mean, the "ID %BW" column). The search without help comes
first; "search with help" in the "why" column marks the clips it did not keep up.

Run: /work/venv/bin/python benchmarks/bench_track.py [--controllers qp servo sampling] [--max-seconds 6]
     [--terrains] [--skip-flat] [--z0] [--residual] [--walks 02_01-walk 07_01-walk 08_01-walk]
     [--terrain-names NAME ...] [--clips NAME ...] [--samples N] [--beam N] [--restarts N] [--rewind S]
     [--window S] [--lookahead S] [--knee-sigma RAD] [--seeds N]
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from pathlib import Path

import numpy as np

from physedit.errors import PhyseditWarning
from physedit.motion import read_bvh
from physedit.physics import check
from physedit.physics.tracking import SamplerSettings, track
from physedit.terrain import captured_terrain

ROOT = Path(__file__).resolve().parents[1]
MOCAP = ROOT.parent / "shared" / "mocap"
TERRAINS = ("flat", "bumps", "rough_bumps", "slope", "stairs_up", "stairs_down", "rubble", "plateau")
WALKS = ("02_01-walk", "07_01-walk", "08_01-walk")


def _rows(label: str, controller: str, motion, terrain, sampler: SamplerSettings, seeds: int, residual: bool) -> list[dict]:  # noqa: ANN001
    """One row per seed for the sampler (its outcome is chaotic in the seed), one for the deterministic controllers."""
    if controller != "sampling" or seeds == 1:
        return [_row(label, controller, motion, terrain, sampler, residual=residual)]
    return [_row(f"{label} seed {seed}", controller, motion, terrain, sampler, seed, residual) for seed in range(seeds)]


def _row(label: str, controller: str, motion, terrain=None, sampler: SamplerSettings | None = None, seed: int = 0,  # noqa: ANN001
         residual: bool = False) -> dict:
    started = time.perf_counter()
    result = track(motion, terrain, controller, residual, seed=seed, sampler=sampler)
    wall = time.perf_counter() - started
    fall = result.fall
    help_ = {} if not residual else {
        "help_pct": result["residual_force_mean"], "help_p95": result["residual_force_p95"],
        "least_help_pct": check(motion, terrain)["residual_force_mean"],
    }
    return {**help_,
        "clip": label, "controller": controller, "success": fall is None, "tracked_s": result["time_tracked"],
        "duration_s": motion.duration, "mpjpe_mm": result["mpjpe_global"],
        "relative_mm": result["mpjpe_root_relative"], "slip_mps": result["foot_slip_speed_mean"],
        "depth_mm": result["foot_depth_median"], "depth_p95_mm": result["foot_depth_p95"],
        "rt": result.meta["real_time_factor"],
        "wall_s": wall, "why": " ".join(filter(None, ["" if fall is None else f"{fall.reason} at {fall.time:.2f} s", _restart_note(result)])),
    }


def _outcome(row: dict) -> str:
    return row["why"] if not row["success"] else " ".join(filter(None, ["tracked", row["why"]]))


def _restart_note(result) -> str:  # noqa: ANN001
    """Which of the sampler's searches gave the result, when not the first (unaided) one."""
    search = result.meta["sampler"]
    if not search:
        return ""
    seed = result.meta["seed"] + search["restart"]
    if search["helped"]:
        return f"(search with help, seed {seed})"
    start = search["restart_frame"] / result.motion.fps
    return f"(restart {search['restart']}: seed {seed}, from {start:.2f} s)" if search["restart"] else ""


def _print(rows: list[dict], title: str) -> None:
    print(f"\n{title}")
    helped = "help_pct" in rows[0]
    print(f"{'clip':44s} {'ctrl':8s} {'ok':3s} {'tracked':>15s} {'MPJPE mm':>9s} {'rel. mm':>9s} {'slip m/s':>8s} {'sink mm':>11s} {'x real time':>11s}"
          + (f" {'help %BW':>9s} {'p95 %BW':>8s} {'ID %BW':>7s}" if helped else "") + "  why")
    for row in rows:
        tracked = f"{row['tracked_s']:.2f}/{row['duration_s']:.2f} s"
        print(f"{row['clip']:44s} {row['controller']:8s} {'yes' if row['success'] else 'no':3s} {tracked:>15s} "
              f"{row['mpjpe_mm']:9.1f} {row['relative_mm']:9.1f} {row['slip_mps']:8.2f} {row['depth_mm']:5.1f}/{row['depth_p95_mm']:5.1f} {row['rt']:11.2f}"
              + (f" {row['help_pct']:9.1f} {row['help_p95']:8.1f} {row['least_help_pct']:7.1f}" if helped else "") + f"  {row['why']}")
    for controller in sorted({row["controller"] for row in rows}):
        mine = [row for row in rows if row["controller"] == controller]
        share = np.mean([row["tracked_s"] / row["duration_s"] for row in mine])
        print(f"  {controller}: {sum(r['success'] for r in mine)}/{len(mine)} runs tracked to the end, "
              f"mean tracked share {share:.2f}, median MPJPE {np.median([r['mpjpe_mm'] for r in mine]):.1f} mm "
              f"(root-relative {np.median([r['relative_mm'] for r in mine]):.1f} mm), "
              f"median foot slip {np.nanmedian([r['slip_mps'] for r in mine]):.2f} m/s, "
              f"median sinking {np.nanmedian([r['depth_mm'] for r in mine]):.1f} mm (p95 {np.nanmedian([r['depth_p95_mm'] for r in mine]):.1f} mm), "
              f"median speed {np.median([r['rt'] for r in mine]):.2f}x real time"
              + (f", median help {np.median([r['help_pct'] for r in mine]):.1f} %BW" if helped else ""))


def _cut(motion, max_seconds: float):  # noqa: ANN001, ANN202
    frames = min(motion.num_frames, int(round(max_seconds * motion.fps)) + 1)
    return motion[:frames]


def _clip(path: Path, max_seconds: float):  # noqa: ANN202
    return _cut(read_bvh(path), max_seconds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mocap", type=Path, default=MOCAP, help="folder of the shared clips")
    parser.add_argument("--clips", nargs="*", help="clip names (without .bvh); default all")
    parser.add_argument("--controllers", nargs="+", default=["servo", "sampling"], choices=["qp", "servo", "sampling"])
    parser.add_argument("--max-seconds", type=float, default=6.0, help="track at most this much of each clip [s]")
    parser.add_argument("--terrains", action="store_true", help="also track edited walks on the shipped terrains")
    parser.add_argument("--skip-flat", action="store_true", help="skip the shared clips on flat ground")
    parser.add_argument(
        "--z0", action="store_true",
        help="track the shared clips on the plane z = 0 instead of the ground each was captured on",
    )
    parser.add_argument("--residual", action="store_true", help="track in residual mode and report the help (sampling only)")
    parser.add_argument("--walks", nargs="+", default=list(WALKS), help="walks to edit onto the terrains")
    parser.add_argument("--terrain-names", nargs="+", default=list(TERRAINS), choices=TERRAINS, help="shipped terrains to edit onto (default all)")
    parser.add_argument("--samples", type=int, help="the sampler's rollouts per window (default: SamplerSettings')")
    parser.add_argument("--beam", type=int, help="the sampler's states kept per window (default: SamplerSettings')")
    parser.add_argument("--restarts", type=int, help="the sampler's restarts after a fall (default: SamplerSettings')")
    parser.add_argument("--rewind", type=float, help="seconds each restart goes back from the longest fall, k x this for the k-th; inf: from the first frame (default: SamplerSettings')")
    parser.add_argument("--window", type=float, help="the sampler's window [s] (default: SamplerSettings')")
    parser.add_argument("--lookahead", type=float, help="the sampler's look-ahead after each window [s] (default: SamplerSettings')")
    parser.add_argument("--knee-sigma", type=float, help="the sampler's offsets' spread on the knees [rad] (default: SamplerSettings')")
    parser.add_argument("--seeds", type=int, default=1, help="track with the sampler's seeds 0..N-1, one row each (default 1)")
    args = parser.parse_args()
    if args.seeds < 1:
        parser.error("--seeds must be at least 1")
    if args.residual and args.controllers != ["sampling"]:
        parser.error("--residual tracks with --controllers sampling alone")
    chosen = {"samples": args.samples, "beam": args.beam, "restarts": args.restarts, "rewind": args.rewind, "window": args.window,
              "lookahead": args.lookahead, "knee_sigma": args.knee_sigma}
    sampler = SamplerSettings(**{name: value for name, value in chosen.items() if value is not None})
    warnings.simplefilter("ignore", PhyseditWarning)
    print(f"load average at start: {os.getloadavg()}")
    paths = [] if args.skip_flat else sorted(args.mocap.glob("*.bvh"))
    if args.clips:
        paths = [p for p in paths if p.stem in args.clips]
    rows = []
    for path in paths:
        whole = read_bvh(path)
        # The ground comes from the whole clip: the cut one lacks the footprints of its later steps.
        ground = None if args.z0 else captured_terrain(whole)
        motion = _cut(whole, args.max_seconds)
        for controller in args.controllers:
            for row in _rows(path.stem, controller, motion, ground, sampler, args.seeds, args.residual):
                rows.append(row)
                print(f"  done {row['clip']} {controller}: {_outcome(row)} ({row['wall_s']:.1f} s)", flush=True)
    if rows:
        where = "The plane z = 0" if args.z0 else "Captured ground (each clip's own, rebuilt from its footprints)"
        _print(rows, f"{where}, first {args.max_seconds:g} s of each clip")
    if args.terrains:
        from physedit import edit
        from physedit.terrain import shipped

        rows = []
        for name in args.terrain_names:
            terrain = shipped(name)
            for walk in args.walks:
                edited = edit(_clip(args.mocap / f"{walk}.bvh", args.max_seconds), terrain).motion
                for controller in args.controllers:
                    for row in _rows(f"{walk} on {name}", controller, edited, terrain, sampler, args.seeds, args.residual):
                        rows.append(row)
                        print(f"  done {row['clip']} {controller}: {_outcome(row)}", flush=True)
        _print(rows, "Edited walks on the shipped terrains")
    print(f"\nload average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
