"""The simulated motion: tracking-model positions back to a Motion on the reference's skeleton."""

from __future__ import annotations

import numpy as np

from physedit.motion import rotations
from physedit.motion.motion import Motion
from physedit.physics.tracking.model import TrackingModel


def simulated_motion(qpos: np.ndarray, tracking: TrackingModel, reference: Motion) -> Motion:
    """The frames ``qpos`` (F, nq) as a Motion with the reference's skeleton, frame rate and source.

    Welded joints get the rotation they were welded in; joints the humanoid holds fixed keep the
    reference's rotation of the same frame.
    """
    humanoid = tracking.humanoid
    frames = qpos.shape[0]
    full = np.tile(humanoid.model.qpos0, (frames, 1))
    full[:, tracking.qpos_from_humanoid] = qpos
    rotations_wxyz = np.array(reference.rotations_wxyz[:frames])
    for joint, address in enumerate(humanoid.quat_address):
        if address >= 0:
            rotations_wxyz[:, joint] = rotations.normalize(full[:, address : address + 4])
    names = humanoid.skeleton.joint_names
    for name, rotation in zip(tracking.welded, tracking.welded_rotations):
        rotations_wxyz[:, names.index(name)] = rotation
    joint_translations = None
    if reference.joint_translations is not None:
        joint_translations = np.array(reference.joint_translations[:frames])
        for joint, address in enumerate(humanoid.slide_address):
            if address >= 0:
                joint_translations[:, joint] = humanoid.skeleton.offsets[joint] + full[:, address : address + 3]
    return reference[:frames].with_arrays(
        root_translation=full[:, 0:3], rotations_wxyz=rotations_wxyz, joint_translations=joint_translations
    )
