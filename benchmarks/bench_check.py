"""Speed of ``physedit.check`` as a multiple of real time, on 120 fps clips (goal: 50x or faster).

For each clip: the median over REPEATS runs of the whole check (as the CLI calls it: the humanoid
comes from ``shared_humanoid``, built in the first run), as wall-clock and CPU-time multiples of
the clip's duration, and the same for MuJoCo's ``mj_inverse`` alone over the clip's frames (a
reference: the check's own rigid-body inverse dynamics, ``mj_rne``, costs a third of it), measured
in the same run. The machine's load average is printed with the table: the 2-core
machines this runs on are shared, and wall time follows the load.

Run: /work/venv/bin/python benchmarks/bench_check.py [MOCAP_FOLDER] [--terrain NAME]
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from pathlib import Path

import mujoco
import numpy as np

from physedit.errors import PhyseditWarning
from physedit.motion import read_bvh
from physedit.physics import build_humanoid, check, replay

ROOT = Path(__file__).resolve().parents[1]
MOCAP = ROOT.parent / "shared" / "mocap"
BUNDLED = ROOT / "tests" / "data"
REPEATS = 5


def _timed(function) -> tuple[float, float]:
    """Median wall and CPU seconds of REPEATS calls."""
    walls, cpus = [], []
    for _ in range(REPEATS):
        wall, cpu = time.perf_counter(), time.process_time()
        function()
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return float(np.median(walls)), float(np.median(cpus))


def _inverse_only(motion, humanoid) -> None:
    replayed = replay(motion, humanoid)
    data = mujoco.MjData(humanoid.model)
    for frame in range(replayed.num_frames):
        data.qpos[:], data.qvel[:], data.qacc[:] = (
            replayed.qpos[frame],
            replayed.qvel[frame],
            replayed.qacc[frame],
        )
        mujoco.mj_inverse(humanoid.model, data)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mocap", nargs="?", type=Path, default=MOCAP, help="folder of BVH clips")
    parser.add_argument(
        "--terrain", help="check on this shipped terrain instead of the plane z = 0"
    )
    args = parser.parse_args()
    clips = sorted(args.mocap.glob("*.bvh")) or sorted(BUNDLED.glob("*.bvh"))
    terrain = None
    if args.terrain:
        from physedit.terrain import shipped

        terrain = shipped(args.terrain)
    print(
        f"physedit check speed, {REPEATS} runs each (median); load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"
    )
    print(
        f"{'clip':<34} {'frames':>6} {'s':>6} {'check wall':>11} {'check cpu':>10} {'mj_inverse':>11}"
    )
    walls, cpus = [], []
    for path in clips:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhyseditWarning)
            motion = read_bvh(path)
        if abs(motion.fps - 120.0) > 0.5:
            continue
        wall, cpu = _timed(lambda motion=motion: check(motion, terrain))
        humanoid = build_humanoid(motion.skeleton)
        inverse_wall, _ = _timed(
            lambda motion=motion, humanoid=humanoid: _inverse_only(motion, humanoid)
        )
        walls.append(motion.duration / wall)
        cpus.append(motion.duration / cpu)
        print(
            f"{path.name[:34]:<34} {motion.num_frames:>6} {motion.duration:>6.2f} "
            f"{motion.duration / wall:>10.1f}x {motion.duration / cpu:>9.1f}x {motion.duration / inverse_wall:>10.1f}x"
        )
    print(
        f"median over clips: {np.median(walls):.1f}x real time (wall), {np.median(cpus):.1f}x (CPU time), "
        f"goal 50x; load average now {os.getloadavg()[0]:.2f}"
    )


if __name__ == "__main__":
    main()
