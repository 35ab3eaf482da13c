"""Physics tracking: a simulated humanoid follows a motion with its own actuators, and says whether it could."""

from physedit.physics.tracking.failure import Fall, FallDetector
from physedit.physics.tracking.metrics import TRACK_CATALOGUE, TRACK_SPECS
from physedit.physics.tracking.model import TrackingModel, build_tracking_model
from physedit.physics.tracking.reference import Reference, build_reference
from physedit.physics.tracking.result import TrackResult
from physedit.physics.tracking.sampling import SamplerSettings
from physedit.physics.tracking.servo import InverseDynamicsServo, ServoGains
from physedit.physics.tracking.track import CONTROLLERS, track

__all__ = [
    "CONTROLLERS",
    "TRACK_CATALOGUE",
    "TRACK_SPECS",
    "Fall",
    "FallDetector",
    "InverseDynamicsServo",
    "Reference",
    "SamplerSettings",
    "ServoGains",
    "TrackResult",
    "TrackingModel",
    "build_reference",
    "build_tracking_model",
    "track",
]
