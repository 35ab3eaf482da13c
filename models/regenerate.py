"""Regenerate the MuJoCo models in this folder from the bundled CMU clip's skeleton.

    python models/regenerate.py [--out DIR]

writes cmu_humanoid.xml (the humanoid alone: contype 1, conaffinity 0 geoms, so give any ground you add
conaffinity 1) and cmu_scene.xml (the humanoid on a plane at z = 0 with a light and the "side"
camera), built for CMU subject 2 (tests/data/02_01-walk.bvh, cgspeed BVH skeleton, 70 kg).
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from physedit import PhyseditWarning, read_bvh
from physedit.physics import build_humanoid, build_scene
from physedit.reports import write_text_atomic

HERE = Path(__file__).resolve().parent
CLIP = HERE.parent / "tests" / "data" / "02_01-walk.bvh"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--out", type=Path, default=HERE, help="folder to write to (default: this one)"
    )
    args = parser.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter(
            "ignore", PhyseditWarning
        )  # the dropped T-pose frame; only the skeleton is used
        skeleton = read_bvh(CLIP).skeleton
    humanoid = build_humanoid(skeleton)
    write_text_atomic(args.out / "cmu_humanoid.xml", humanoid.xml)
    write_text_atomic(args.out / "cmu_scene.xml", build_scene(humanoid).xml)


if __name__ == "__main__":
    main()
