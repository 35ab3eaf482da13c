"""BVH load, forward kinematics and write times of physedit against peer Python BVH libraries.

For every clip in ../shared/mocap (seen from the repository root; else tests/data), in one run:
- load: physedit.read_bvh against bvhio.readAsBvh (parse, Euler angles to quaternions per joint),
  bvhio.readAsHierarchy (that plus the joint tree bvhio poses) and PyPI ``bvh`` 0.3 (tokenise, then
  the MOTION strings to floats with numpy, so that it too ends with numbers);
- FK: physedit.forward_kinematics of every frame against bvhio's loadPose + PositionWorld per frame
  (timed on the first frames, given per frame);
- write: physedit.write_bvh against bvhio.writeBvh, per frame, and physedit's per-frame write time
  as a clip grows (a streaming writer keeps it flat).

Times are medians over repeats, the libraries taking turns round by round; ratios are
peer / physedit (above 1: physedit is faster).
Run: python benchmarks/bench_bvh.py [--repeats N] [--peer-repeats N] [FOLDER]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
import warnings
from functools import partial
from pathlib import Path

import numpy as np

import physedit

ROOT = Path(__file__).resolve().parents[1]
FK_PEER_FRAMES = 60


def median_seconds(action, repeats: int) -> float:
    return interleaved_medians({"action": action}, repeats, repeats)["action"]


def interleaved_medians(actions: dict, repeats: int, peer_repeats: int) -> dict[str, float]:
    """Median seconds of each action, taking turns round by round so that a busy spell on a shared
    machine lands on all of them; the first action (physedit) runs ``repeats`` times, the others
    ``peer_repeats`` times."""
    times: dict[str, list[float]] = {name: [] for name in actions}
    for round_index in range(max(repeats, peer_repeats)):
        for position, (name, action) in enumerate(actions.items()):
            if round_index >= (repeats if position == 0 else peer_repeats):
                continue
            start = time.perf_counter()
            action()
            times[name].append(time.perf_counter() - start)
    return {name: statistics.median(values) for name, values in times.items()}


def load_physedit(path: Path) -> physedit.Motion:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", physedit.PhyseditWarning)
        return physedit.read_bvh(path)


def load_bvh03(path: Path) -> np.ndarray:
    import bvh

    parsed = bvh.Bvh(path.read_text())
    return np.asarray(parsed.frames, dtype=float)


def bvhio_fk_per_frame(path: Path) -> float:
    import bvhio

    root = bvhio.readAsHierarchy(str(path))
    layout = root.layout()

    def pose_frames() -> None:
        for frame in range(FK_PEER_FRAMES):
            root.loadPose(frame)
            [tuple(joint.PositionWorld) for joint, _, _ in layout]

    return median_seconds(pose_frames, 3) / FK_PEER_FRAMES


def clip_row(path: Path, repeats: int, peer_repeats: int, folder: Path) -> dict:
    import bvhio

    motion = load_physedit(path)
    row = {"clip": path.name, "frames": motion.num_frames}
    loaders = {
        "physedit": lambda: load_physedit(path),
        "bvhio": lambda: bvhio.readAsBvh(str(path)),
        "bvhio_tree": lambda: bvhio.readAsHierarchy(str(path)),
        "bvh03": lambda: load_bvh03(path),
    }
    row.update(interleaved_medians(loaders, repeats, peer_repeats))
    row["fk"] = median_seconds(lambda: physedit.forward_kinematics(motion), repeats)
    row["bvhio_fk_frame"] = bvhio_fk_per_frame(path)
    out = folder / path.name
    container = bvhio.readAsBvh(str(path))
    writers = {
        "write": lambda: physedit.write_bvh(motion, out),
        "bvhio_write": lambda: bvhio.writeBvh(str(folder / ("bvhio_" + path.name)), container),
    }
    row.update(interleaved_medians(writers, repeats, peer_repeats))
    return row


def write_scaling(path: Path, repeats: int, folder: Path) -> list[tuple[int, float]]:
    """(frames, write seconds per frame) for growing prefixes of one clip."""
    motion = load_physedit(path)
    out = folder / "prefix.bvh"
    sizes = sorted({max(1, motion.num_frames * k // 8) for k in (1, 2, 4, 8)})
    return [
        (n, median_seconds(partial(physedit.write_bvh, motion[:n], out), repeats) / n)
        for n in sizes
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "folder", nargs="?", type=Path, help="folder of .bvh clips (default ../shared/mocap)"
    )
    parser.add_argument(
        "--repeats", type=int, default=7, help="repeats of each physedit timing (default 7)"
    )
    parser.add_argument(
        "--peer-repeats", type=int, default=3, help="repeats of each peer timing (default 3)"
    )
    args = parser.parse_args()
    folder = args.folder or ROOT.parent / "shared" / "mocap"
    if not folder.is_dir():
        print(f"{folder} not found; using the bundled clips in tests/data")
        folder = ROOT / "tests" / "data"
    clips = sorted(folder.glob("*.bvh"))
    # Other work on the machine slows every library alike but spreads the figures: say how busy it was.
    print(f"load average at start: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(
        f"{len(clips)} clips in {folder}; medians of {args.repeats} (physedit) / {args.peer_repeats} (peers) runs\n"
    )
    header = (
        f"{'clip':<48} {'frames':>6} | {'physedit':>9} {'bvhio':>9} {'ratio':>6} {'bvhio+tree':>10} {'ratio':>6}"
        f" {'bvh 0.3':>9} {'ratio':>6} | {'FK':>7} {'us/frame':>8} {'bvhio':>8} {'ratio':>6}"
        f" | {'write':>7} {'us/frame':>8} {'bvhio':>8} {'ratio':>6}"
    )
    print(
        "load [ms], ratio = peer / physedit; FK [ms] for all frames and per frame; write [ms] and per frame"
    )
    print(header)
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for clip in clips:
            r = clip_row(clip, args.repeats, args.peer_repeats, Path(scratch))
            rows.append(r)
            n = r["frames"]
            print(
                f"{r['clip']:<48} {n:>6} | {r['physedit'] * 1e3:>9.1f} {r['bvhio'] * 1e3:>9.1f} {r['bvhio'] / r['physedit']:>6.1f}"
                f" {r['bvhio_tree'] * 1e3:>10.1f} {r['bvhio_tree'] / r['physedit']:>6.1f}"
                f" {r['bvh03'] * 1e3:>9.1f} {r['bvh03'] / r['physedit']:>6.1f}"
                f" | {r['fk'] * 1e3:>7.2f} {r['fk'] / n * 1e6:>8.2f} {r['bvhio_fk_frame'] * 1e6:>8.0f}"
                f" {r['bvhio_fk_frame'] * n / r['fk']:>6.0f}"
                f" | {r['write'] * 1e3:>7.1f} {r['write'] / n * 1e6:>8.1f} {r['bvhio_write'] / n * 1e6:>8.1f}"
                f" {r['bvhio_write'] / r['write']:>6.1f}",
                flush=True,
            )
        longest = max(clips, key=lambda c: next(r["frames"] for r in rows if r["clip"] == c.name))
        scaling = write_scaling(longest, args.repeats, Path(scratch))
    for key, name in (
        ("bvhio", "bvhio.readAsBvh"),
        ("bvhio_tree", "bvhio.readAsHierarchy"),
        ("bvh03", "bvh 0.3"),
    ):
        ratios = [r[key] / r["physedit"] for r in rows]
        print(
            f"\nload ratio {name} / physedit: median {statistics.median(ratios):.1f}, min {min(ratios):.1f} over {len(rows)} clips",
            end="",
        )
    print(f"\nload average at end: {os.getloadavg()[0]:.2f}", end="")
    slowest = max(rows, key=lambda r: r["physedit"])
    print(
        f"\nslowest physedit load: {slowest['clip']} ({slowest['frames']} frames) {slowest['physedit'] * 1e3:.1f} ms"
    )
    longest_row = max(rows, key=lambda r: r["frames"])
    print(
        f"FK of {longest_row['clip']}: {longest_row['fk'] * 1e3:.2f} ms for {longest_row['frames']} x 31 joints"
    )
    print(
        f"write per frame as {longest.name} grows: "
        + ", ".join(f"{n} frames {s * 1e6:.1f} us" for n, s in scaling)
    )
    if any(r["physedit"] >= min(r["bvhio"], r["bvh03"]) for r in rows):
        raise SystemExit("physedit was not the faster loader on every clip")


if __name__ == "__main__":
    main()
