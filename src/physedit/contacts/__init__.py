"""Foot contacts: foot points by skeleton convention, detection, constraint sets, transplant onto terrain."""

from physedit.contacts.constraints import Constraint, ConstraintSet
from physedit.contacts.constraints_json import read_constraints, write_constraints
from physedit.contacts.detection import detect_contacts, estimate_ground
from physedit.contacts.footpoints import (
    CONVENTIONS,
    FOOT_POINT_NAMES,
    REQUIRED_POINT_NAMES,
    FootPoint,
    FootPoints,
    find_foot_points,
    heel_backs,
    point_positions,
)
from physedit.contacts.footprints import Footprint, onto_terrain, step_footprints
from physedit.contacts.gait import GaitCycle, GaitSummary, gait_cycles, summarize
from physedit.contacts.ground import FloorFit, FootprintGround, PlaneGround, fit_floor
from physedit.contacts.phases import PHASE_KINDS, ContactPhase, ContactPhases, Step
from physedit.contacts.placement import Placement, place_along_x
from physedit.contacts.signals import ContactThresholds
from physedit.contacts.transplant import (
    TransplantResult,
    constraints_from_contacts,
    root_offset,
    transplant,
)

__all__ = [
    "CONVENTIONS",
    "FOOT_POINT_NAMES",
    "PHASE_KINDS",
    "REQUIRED_POINT_NAMES",
    "Constraint",
    "ConstraintSet",
    "ContactPhase",
    "ContactPhases",
    "ContactThresholds",
    "FloorFit",
    "FootPoint",
    "FootPoints",
    "Footprint",
    "FootprintGround",
    "GaitCycle",
    "GaitSummary",
    "Placement",
    "PlaneGround",
    "Step",
    "TransplantResult",
    "constraints_from_contacts",
    "detect_contacts",
    "estimate_ground",
    "find_foot_points",
    "heel_backs",
    "fit_floor",
    "gait_cycles",
    "onto_terrain",
    "place_along_x",
    "point_positions",
    "read_constraints",
    "root_offset",
    "step_footprints",
    "summarize",
    "transplant",
    "write_constraints",
]
