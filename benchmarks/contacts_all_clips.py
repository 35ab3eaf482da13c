"""Contact detection on the 13 shared CMU clips, against the literature's fixed-threshold baseline.

For each clip: steps found, mean stance duration, mean foot speed inside detected contacts, double
support share of a gait cycle, flight share, and how often the left/right alternation breaks; the
same counts for the baseline (per point: height under 5 cm above its own lowest level of the clip
and raw speed under 0.5 m/s, no hysteresis, no minimum duration), measured in the same run. Then
the estimated capture ground (how many steps its floor plane holds, its tilt, the largest distance
of a step's level from it) and how still the constraints' points are: the largest distance of a
constrained point from its target over its constraint's frames in the clip.

Run: /work/venv/bin/python benchmarks/contacts_all_clips.py [MOCAP_FOLDER]
"""

from __future__ import annotations

import functools
import itertools
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from physedit.contacts import (
    REQUIRED_POINT_NAMES,
    constraints_from_contacts,
    detect_contacts,
    point_positions,
    summarize,
)
from physedit.contacts.signals import runs
from physedit.errors import PhyseditWarning
from physedit.motion import read_bvh

MOCAP = Path(__file__).resolve().parents[1] / ".." / "shared" / "mocap"
BASELINE_HEIGHT_M = 0.05
BASELINE_SPEED_MPS = 0.5
BASELINE_FLOOR_PERCENTILE = 5.0


def baseline_steps(motion) -> list[tuple[str, int]]:
    """(foot, first frame) of each step the fixed thresholds find."""
    positions = point_positions(motion, REQUIRED_POINT_NAMES)
    heights = positions[..., 2] - np.percentile(
        positions[..., 2], BASELINE_FLOOR_PERCENTILE, axis=0
    )
    speeds = np.linalg.norm(np.gradient(positions, axis=0), axis=-1) * motion.fps
    planted = (heights < BASELINE_HEIGHT_M) & (speeds < BASELINE_SPEED_MPS)
    steps = []
    for foot in ("left", "right"):
        columns = [i for i, name in enumerate(REQUIRED_POINT_NAMES) if name.startswith(foot)]
        steps += [(foot, first) for first, _ in runs(planted[:, columns].any(axis=1))]
    return sorted(steps, key=lambda s: s[1])


def alternation_breaks(steps: list[tuple[str, int]]) -> int:
    """Consecutive steps (by first frame, those starting inside the clip) of the same foot."""
    feet = [foot for foot, first in steps if first > 0]
    return sum(a == b for a, b in itertools.pairwise(feet))


def floor_figures(ground) -> tuple[str, float, float]:
    """(steps on the floor plane / steps, its tilt [deg], largest step level off it [mm])."""
    steps = len(ground.levels) // 3 if hasattr(ground, "levels") else 0
    floor = getattr(ground, "floor", None)
    if floor is None:
        return f"-/{steps}", float("nan"), float("nan")
    on = floor.on_floor
    tilt = np.degrees(np.arccos(floor.normal[2]))
    residual = np.abs(ground.levels[on] - floor.height_at(ground.xy[on])).max()
    return f"{on.sum() // 3}/{steps}", float(tilt), float(1000 * residual)


def hold_drift_mm(motion, contacts) -> float:
    """Largest distance of a constrained point from its target over the constraint's frames [mm]."""
    constraints = constraints_from_contacts(motion, contacts)
    if not len(constraints):
        return float("nan")
    names = sorted({c.point for c in constraints})
    positions = point_positions(motion, names, contacts.foot_points)
    return 1000 * max(
        float(
            np.linalg.norm(
                positions[c.first : c.last + 1, names.index(c.point)] - c.target, axis=1
            ).max()
        )
        for c in constraints
    )


def median_seconds(action, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        action()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def main() -> None:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else MOCAP
    clips = sorted(folder.glob("*.bvh"))
    if not clips:
        print(f"no BVH clips in {folder}")
        return
    header = (
        f"{'clip':<46} {'frames':>6} {'steps':>5} {'stance s':>8} {'v contact':>9} {'double %':>8} "
        f"{'flight %':>8} {'alt.brk':>7} | {'base steps':>10} {'base brk':>8} | {'floor':>5} {'tilt':>5} "
        f"{'off mm':>6} {'hold mm':>7} | {'ms':>6} {'x real time':>11}"
    )
    print(header)
    print("-" * len(header))
    rows = []
    for path in clips:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhyseditWarning)
            motion = read_bvh(path)
        contacts = detect_contacts(motion)
        gait = summarize(contacts)
        ours = [(s.foot, s.first) for s in contacts.steps]
        base = baseline_steps(motion)
        seconds = median_seconds(functools.partial(detect_contacts, motion))
        on_floor, tilt, off = floor_figures(contacts.ground)
        row = {
            "steps": gait.steps,
            "stance": gait.mean_stance_s,
            "speed": gait.mean_contact_speed_mps,
            "double": 100 * gait.double_support_share,
            "flight": 100 * gait.flight_share,
            "breaks": alternation_breaks(ours),
            "base_steps": len(base),
            "base_breaks": alternation_breaks(base),
            "tilt": tilt,
            "off": off,
            "hold": hold_drift_mm(motion, contacts),
            "ms": 1000 * seconds,
            "realtime": motion.duration / seconds,
        }
        rows.append(row)
        print(
            f"{path.name:<46} {motion.num_frames:>6} {row['steps']:>5} {row['stance']:>8.2f} {row['speed']:>9.3f} "
            f"{row['double']:>8.1f} {row['flight']:>8.1f} {row['breaks']:>7} | {row['base_steps']:>10} "
            f"{row['base_breaks']:>8} | {on_floor:>5} {tilt:>5.2f} {off:>6.1f} {row['hold']:>7.1f} | "
            f"{row['ms']:>6.1f} {row['realtime']:>11.0f}"
        )
    print("-" * len(header))
    medians = {key: float(np.nanmedian([r[key] for r in rows])) for key in rows[0]}
    print(
        f"{'median':<46} {'':>6} {medians['steps']:>5.0f} {medians['stance']:>8.2f} {medians['speed']:>9.3f} "
        f"{medians['double']:>8.1f} {medians['flight']:>8.1f} {medians['breaks']:>7.0f} | "
        f"{medians['base_steps']:>10.0f} {medians['base_breaks']:>8.0f} | {'':>5} {medians['tilt']:>5.2f} "
        f"{medians['off']:>6.1f} {medians['hold']:>7.1f} | {medians['ms']:>6.1f} {medians['realtime']:>11.0f}"
    )
    total_breaks = sum(r["breaks"] for r in rows)
    total_base_breaks = sum(r["base_breaks"] for r in rows)
    print(
        f"alternation breaks over all clips: ours {total_breaks}, baseline {total_base_breaks}; "
        f"steps: ours {sum(r['steps'] for r in rows)}, baseline {sum(r['base_steps'] for r in rows)} "
        f"(baseline / ours = {sum(r['base_steps'] for r in rows) / max(1, sum(r['steps'] for r in rows)):.2f})"
    )
    print(
        "stance: mean duration of steps not cut by the clip's ends; v contact: mean smoothed speed of heel and"
    )
    print(
        "ball over their contact frames; double: share of a gait cycle with both feet down (mean over cycles);"
    )
    print(
        "alt.brk: consecutive steps of the same foot; floor: steps on the estimated floor plane / steps (-: no"
    )
    print(
        "common floor); tilt: its angle [deg]; off mm: largest distance of an on-floor step's level from it; hold"
    )
    print(
        "mm: largest distance of a constrained point from its target in the clip; ms: median of 3 detect_contacts"
    )
    print("runs; x real time: clip duration / detection time.")


if __name__ == "__main__":
    main()
