"""The ground a clip was captured on, rebuilt as a Terrain from the clip's own footprints.

Contact detection estimates the capture ground as levels (``contacts.detection.estimate_ground``):
a floor plane where most footprints agree on one, and each step's own sole level elsewhere. This
module turns that estimate into a mesh that physics can stand on:

1. The floor: the fitted floor plane when it is nearly level (grade at most FLOOR_MAX_GRADE) and
   no footprint stands below it; otherwise a level plane at the lowest footprint's level, or at
   the lowest swinging foot point where a foot swings lower than that (a clip captured on uneven
   ground shows no floor it keeps coming back to).
2. Each footprint covers its foot's sole (as the humanoid's feet are built, ``physics.feet``:
   the heel reaching a third of the heel-to-toe length behind the ankle, breadth 0.38 of the foot's
   length) grown by ``margin_m``. A footprint higher than another (by more than FLOOR_TOLERANCE_M)
   whose sole holds the other's sole centre, or whose centre lies on the other's sole, cannot have
   stood on ground (a foot held still in the air over where it stood, as at a jump's apex or in a
   one-legged balance): it is left out, with a warning.
3. Footprints within FLOOR_TOLERANCE_M of the floor stand on it. Runs of consecutive footprints
   off it (a footprint on the floor ends a run) whose levels agree within FLOOR_TOLERANCE_M (of the
   run's mean) stand on one block: a plateau crossed in several steps is one block.
4. On a grid of ``cell_m`` cells, each cell goes to the block or floor whose soles are nearest,
   when they are within ``reach_m`` or the cell lies in the convex hull of a block's soles (the
   plateau between its consecutive steps). So a block ends ``reach_m`` beyond its soles, or halfway
   to the soles of a footprint of another level where those are closer: the edge lies between
   footprints of different levels. Blocks whose cells touch and whose footprints all lie within
   FLOOR_TOLERANCE_M of their joint mean become one (the same block crossed again later). Block
   cells a swinging foot passed under are given back to the floor. The cell edges become the
   blocks' vertical walls.

The terrain is the floor plane over the clip's extent (``padding_m`` around every joint) with the
blocks on it; flat tops, vertical walls, no sampling. ``Terrain.parameters`` records the floor and
the blocks (level, height above the floor, area, bounds, the steps standing on it) and the
footprints left out.
"""

from __future__ import annotations

import warnings

import numpy as np
import trimesh
from scipy.ndimage import minimum_filter
from scipy.spatial import ConvexHull, QhullError

from physedit.contacts import detect_contacts, point_positions, step_footprints
from physedit.contacts.footprints import Footprint, sole_half_breadth, sole_line
from physedit.contacts.ground import FLOOR_MAX_GRADE, FLOOR_TOLERANCE_M, FootprintGround
from physedit.contacts.phases import ContactPhases
from physedit.errors import ParameterError, PhyseditWarning
from physedit.motion import forward_kinematics
from physedit.motion.motion import Motion
from physedit.terrain.geometry import grid_mesh, rectilinear_mesh
from physedit.terrain.terrain import Terrain

#: How far the ground reaches beyond the humanoid's sole outline under every footprint [m]: a
#: simulated foot lands a few cm off the reference's, and the height field turns each wall into a
#: ramp one sample (5 cm) wide.
SOLE_MARGIN_M = 0.03
#: How far a block reaches beyond its soles (margin included) where no footprint of another level
#: is closer [m]: about half a foot, so a foot landing short still stands on it, while a foot
#: stepping past its edge in the reference does not hit its side.
BLOCK_REACH_M = 0.1
#: How far from a swinging foot's point a block cannot reach above it [m]: half a sole's breadth
#: (the points run along the foot's middle).
CARVE_RADIUS_M = 0.05
#: Cell size of the block layout [m] (block edges fall on this grid).
CELL_M = 0.02
#: Ground beyond the farthest joint of the clip [m], so a stumbling body still stands on it.
PADDING_M = 2.0


def captured_terrain(
    motion: Motion,
    contacts: ContactPhases | None = None,
    *,
    margin_m: float = SOLE_MARGIN_M,
    reach_m: float = BLOCK_REACH_M,
    cell_m: float = CELL_M,
    padding_m: float = PADDING_M,
) -> Terrain:
    """The ground ``motion`` was captured on: its floor plane, flat blocks under raised footprints.

    Args:
        motion: The clip (as loaded: metres, Z up).
        contacts: Its contacts (``detect_contacts(motion)`` when None); the ground in them is the
            estimate the terrain is built from.
        margin_m: Ground beyond each sole outline [m].
        reach_m: How far a block reaches beyond its soles, margin included [m] (module docstring).
        cell_m: Cell size of the block layout [m].
        padding_m: Ground beyond the clip's farthest joint [m].

    Returns:
        A Terrain named "captured" in the clip's own frame; ``parameters`` has "floor" (a, b, c of
        z = a + b x + c y [m, m/m, m/m]), "blocks" (one record per block, lowest first: level_m,
        height_m above the floor, area_m2, bounds [[xmin, ymin], [xmax, ymax]] [m], steps) and
        "left_out" (the footprints held in the air: foot, first and last frame).

    Raises:
        ParameterError: A size is not positive (margin_m may be 0), or the clip has no footprint.
    """
    if not (margin_m >= 0 and reach_m > 0 and cell_m > 0 and padding_m > 0):
        raise ParameterError(
            "captured_terrain needs margin_m >= 0 and reach_m, cell_m, padding_m > 0 [m], "
            f"got {margin_m}, {reach_m}, {cell_m}, {padding_m}"
        )
    contacts = contacts if contacts is not None else detect_contacts(motion)
    footprints = step_footprints(motion, contacts)
    if not footprints:
        raise ParameterError(
            f"{motion.source or 'clip'}: no footprint to rebuild the capture ground from "
            "(no foot ever rests)"
        )
    balls = np.array([_ball(f)[:2] for f in footprints])  # (N, 2)
    levels = _levels(footprints, balls, contacts)
    soles = np.array([sole_outline(f, margin_m) for f in footprints])  # (N, 4, 2)
    bare = np.array([sole_outline(f, 0.0) for f in footprints])  # (N, 4, 2)
    swing = _swing_points(motion, contacts)
    floor = _floor_plane(contacts.ground, balls, levels, swing)
    standing = _standing(footprints, levels, bare)
    group = _groups(levels, floor, soles, standing)
    joints = forward_kinematics(motion)[..., :2].reshape(-1, 2)
    bounds = np.array([joints.min(axis=0) - padding_m, joints.max(axis=0) + padding_m])
    floor_mesh = grid_mesh(bounds[:, 0], bounds[:, 1], _plane(floor, *np.meshgrid(*bounds.T)))
    blocks: list[int] = []
    if np.any(group > 0):
        xs, ys, cells = _layout(group, levels, soles, reach_m, cell_m)
        group, cells = _merged(group, levels, cells)
        tops = _tops(group, levels)
        cells = _carved(xs, ys, cells, tops, swing, bare, group)
        blocks = [int(g) for g in np.unique(cells) if g > 0]
    parameters = {
        "kind": "captured",
        "clip": motion.source,
        "floor": [float(v) for v in floor],
        "margin_m": margin_m,
        "reach_m": reach_m,
        "cell_m": cell_m,
        "blocks": [],
    }
    meshes = [floor_mesh]
    if blocks:
        meshes.append(_block_mesh(xs, ys, tops[cells], floor))
        records = [_record(b, footprints, group, levels, floor, (xs, ys, cells)) for b in blocks]
        parameters["blocks"] = sorted(records, key=lambda record: record["level_m"])
    left_out = [f for f, g in zip(footprints, group) if g < 0]
    parameters["left_out"] = [{"foot": f.foot, "first": f.first, "last": f.last} for f in left_out]
    return Terrain(trimesh.util.concatenate(meshes), name="captured", parameters=parameters)


def sole_outline(footprint: Footprint, margin_m: float = SOLE_MARGIN_M) -> np.ndarray:
    """The corners (4, 2) [m] of the humanoid's sole under a footprint, grown by ``margin_m``.

    The sole runs along the foot as ``contacts.footprints.sole_line`` puts it (from HEEL_EXTENSION of
    the heel-to-toe length behind the heel point to the toe tip, or the ball without one),
    FOOT_BREADTH_RATIO of that length wide, counter-clockwise from the back left (seen from above,
    facing the toes).
    """
    back, front, along = sole_line(footprint.positions, margin_m)
    across = np.array([-along[1], along[0]])
    half = sole_half_breadth(footprint.positions, margin_m)
    return np.array([back - half * across, front - half * across, front + half * across, back + half * across])


def _ball(footprint: Footprint) -> np.ndarray:
    return footprint.position(f"{footprint.foot}_ball")


def _levels(footprints: tuple[Footprint, ...], balls: np.ndarray, contacts: ContactPhases) -> np.ndarray:
    """Shape (N,): each footprint's sole level [m]: the estimate's own level for its step (the
    floor plane's height under the ball where the estimate put the step on the floor), or the
    contacts' given ground's height under the ball. ``balls``: shape (N, 2), the balls' positions [m].

    The step is looked up by index, not by the nearest footprint: a foot held in the air right
    over where it stood would take the lower footprint's level."""
    ground = contacts.ground
    if not isinstance(ground, FootprintGround) or ground.steps is None:
        return np.asarray(ground.height_at(balls), dtype=float)
    index = {(step.foot, step.first): k for k, step in enumerate(contacts.steps)}
    rows = np.array([np.flatnonzero(ground.steps == index[f.foot, f.first])[0] for f in footprints])
    own = ground.levels[rows]
    if ground.floor is None:
        return own
    return np.where(ground.floor.on_floor[rows], ground.floor.height_at(balls), own)


def _plane(coefficients: tuple[float, float, float], x: np.ndarray, y: np.ndarray) -> np.ndarray:
    a, b, c = coefficients
    return a + b * np.asarray(x) + c * np.asarray(y)


def _floor_plane(
    ground: object, xy: np.ndarray, levels: np.ndarray, swing: np.ndarray
) -> tuple[float, float, float]:
    """(a, b, c) of the floor z = a + b x + c y.

    The estimate's floor if it is nearly level and no footprint stands below it; else the level
    plane through the lowest footprint, or lower where a foot swings lower than that (more than
    FLOOR_TOLERANCE_M): the lowest footprint only bounds such a floor from above.

    Args:
        ground: The estimate (a FootprintGround with its ``floor``, or any ground).
        xy: Shape (N, 2), the footprints' ball positions [m].
        levels: Shape (N,), their levels [m].
        swing: Shape (M, 3), foot points outside the steps [m].
    """
    fit = getattr(ground, "floor", None)
    if fit is not None:
        a, b, c = fit.coefficients
        steep = max(abs(b), abs(c)) > FLOOR_MAX_GRADE
        if not steep and np.all(levels >= fit.height_at(xy) - FLOOR_TOLERANCE_M):
            return (float(a), float(b), float(c))
    lowest = float(levels.min())
    below = swing[:, 2] < lowest - FLOOR_TOLERANCE_M
    return (float(swing[below, 2].min()) if below.any() else lowest, 0.0, 0.0)


def _swing_points(motion: Motion, contacts: ContactPhases) -> np.ndarray:
    """Shape (M, 3) [m]: every foot point at every frame its foot is outside its steps."""
    names = contacts.foot_points.names
    positions = point_positions(motion, names, contacts.foot_points)
    down = {foot: contacts.foot_down(foot) for foot in ("left", "right")}
    up = np.column_stack([~down[name.split("_")[0]] for name in names])  # (T, P)
    return positions[up]


def _rectangle_distance(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Distance [m] of points (M, 2) to a rectangle given by its corners (4, 2) in order (0 inside).
    """
    along, across = corners[1] - corners[0], corners[3] - corners[0]
    length, width = np.linalg.norm(along), np.linalg.norm(across)
    local = points - (corners[0] + corners[2]) / 2
    u = np.abs(local @ (along / length)) - length / 2
    v = np.abs(local @ (across / width)) - width / 2
    return np.hypot(np.maximum(u, 0.0), np.maximum(v, 0.0))


def _standing(
    footprints: tuple[Footprint, ...], levels: np.ndarray, bare: np.ndarray
) -> np.ndarray:
    """Shape (N,) bool: False for a footprint over a lower one (by more than FLOOR_TOLERANCE_M):
    its sole (without margin) holds the lower one's sole centre, or its centre lies on the lower
    one's sole. A corner over a corner is no such case: two feet beside a block's edge, one on it.

    Args:
        footprints: The N footprints.
        levels: Shape (N,), their levels [m].
        bare: Shape (N, 4, 2), their soles without margin [m].
    """
    centres = bare.mean(axis=1)
    standing = np.ones(len(footprints), dtype=bool)
    for k in range(len(footprints)):
        for j in np.flatnonzero(levels < levels[k] - FLOOR_TOLERANCE_M):
            over = _rectangle_distance(centres[j : j + 1], bare[k])[0] == 0
            if over or _rectangle_distance(centres[k : k + 1], bare[j])[0] == 0:
                standing[k] = False
                break
    if not standing.all():
        footprint = footprints[int(np.flatnonzero(~standing)[0])]
        warnings.warn(
            f"{(~standing).sum()} footprint(s) stand over a lower one "
            f"(first: {footprint.foot} foot, "
            f"frames {footprint.first}-{footprint.last}, level {levels[~standing][0]:.3f} m): "
            "a foot held still in the air, left out of the captured ground",
            PhyseditWarning,
            stacklevel=3,
        )
    return standing


def _groups(
    levels: np.ndarray, floor: tuple[float, float, float], soles: np.ndarray, standing: np.ndarray
) -> np.ndarray:
    """Shape (N,) int: 0 for footprints on the floor, k >= 1 for those on block k, -1 left out.

    Blocks are runs of consecutive standing footprints off the floor whose levels agree within
    FLOOR_TOLERANCE_M of the run's mean, numbered in time order (footprints come in time order); a
    footprint on the floor ends a run, one left out does not (it says nothing of the ground)."""
    centres = soles.mean(axis=1)
    on_floor = np.abs(levels - _plane(floor, centres[:, 0], centres[:, 1])) <= FLOOR_TOLERANCE_M
    group = np.where(standing, 0, -1)
    current, members = 0, []
    for k in np.flatnonzero(standing):
        if on_floor[k]:
            members = []
            continue
        if not members or abs(levels[k] - levels[members].mean()) > FLOOR_TOLERANCE_M:
            current, members = current + 1, []
        members.append(k)
        group[k] = current
    return group


def _layout(
    group: np.ndarray, levels: np.ndarray, soles: np.ndarray, reach_m: float, cell_m: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The block layout: cell edges xs (nx + 1,), ys (ny + 1,) [m] and the block of each cell
    (ny, nx), 0 for the floor. Needs at least one block (a group > 0)."""
    blocks = [int(g) for g in np.unique(group) if g > 0]
    used = soles[group >= 0].reshape(-1, 2)
    low = np.floor((used.min(axis=0) - reach_m) / cell_m - 1) * cell_m
    high = np.ceil((used.max(axis=0) + reach_m) / cell_m + 1) * cell_m
    xs = np.arange(low[0], high[0] + cell_m / 2, cell_m)
    ys = np.arange(low[1], high[1] + cell_m / 2, cell_m)
    centres = _cell_centres(xs, ys)
    points = centres.reshape(-1, 2)
    # Candidates lowest first, so that among equally near soles the lower ground wins.
    candidates = [0, *sorted(blocks, key=lambda g: levels[group == g].mean())]
    distance = np.full((len(candidates), len(points)), np.inf)
    in_hull = np.zeros_like(distance, dtype=bool)
    for row, g in enumerate(candidates):
        for k in np.flatnonzero(group == g):
            distance[row] = np.minimum(distance[row], _rectangle_distance(points, soles[k]))
        if g > 0:
            in_hull[row] = _inside_hull(points, soles[group == g].reshape(-1, 2))
    nearest = np.argmin(distance, axis=0)
    columns = np.arange(len(points))
    covered = (distance[nearest, columns] <= reach_m) | in_hull[nearest, columns]
    cells = np.where(covered, np.array(candidates)[nearest], 0).reshape(centres.shape[:2])
    return xs, ys, cells


def _merged(
    group: np.ndarray, levels: np.ndarray, cells: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Footprint groups (N,) and cells (ny, nx) with touching blocks of one level made one.

    Two blocks with side-neighbouring cells become one when all their footprints lie within
    FLOOR_TOLERANCE_M of their joint mean level: a block stepped on again later starts a new run,
    and would otherwise stand beside the first with a wall of up to 2 cm between them. The pair
    closest in level is joined first, then the next, until no pair qualifies."""
    group, cells = group.copy(), cells.copy()
    while True:
        joinable = []
        for a, b in _touching(cells):
            joint = levels[(group == a) | (group == b)]
            if np.all(np.abs(joint - joint.mean()) <= FLOOR_TOLERANCE_M):
                joinable.append((abs(levels[group == a].mean() - levels[group == b].mean()), a, b))
        if not joinable:
            return group, cells
        _, keep, gone = min(joinable)
        group[group == gone] = keep
        cells[cells == gone] = keep


def _touching(cells: np.ndarray) -> set[tuple[int, int]]:
    """The pairs (a, b), a < b, of blocks with side-neighbouring cells in cells (ny, nx)."""
    pairs = set()
    for a, b in ((cells[:, :-1], cells[:, 1:]), (cells[:-1], cells[1:])):
        touch = (a != b) & (a > 0) & (b > 0)
        pairs |= {(min(p), max(p)) for p in zip(a[touch].tolist(), b[touch].tolist())}
    return pairs


def _tops(group: np.ndarray, levels: np.ndarray) -> np.ndarray:
    """Shape (max group + 1,): the top of each block [m], its footprints' mean level (NaN for the
    floor, 0, and numbers no block has)."""
    tops = np.full(group.max(initial=0) + 1, np.nan)
    for g in np.unique(group[group > 0]):
        tops[g] = levels[group == g].mean()
    return tops


def _carved(
    xs: np.ndarray,
    ys: np.ndarray,
    cells: np.ndarray,
    tops: np.ndarray,
    swing: np.ndarray,
    bare: np.ndarray,
    group: np.ndarray,
) -> np.ndarray:
    """The cells (ny, nx) with the block cells a swinging foot passed under (by more than
    FLOOR_TOLERANCE_M, within CARVE_RADIUS_M) given back to the floor, except under the block's
    own soles: ground there would have been kicked.

    Args:
        xs, ys: Cell edges [m] (see ``_layout``).
        cells: Shape (ny, nx), the block of each cell (0 for the floor).
        tops: The top of each block [m] by number (``_tops``; NaN for the floor, 0).
        swing: Shape (M, 3), foot points outside the steps [m].
        bare: Shape (N, 4, 2), the footprints' soles without margin [m].
        group: Shape (N,), the footprints' blocks.
    """
    column = np.searchsorted(xs, swing[:, 0]) - 1
    row = np.searchsorted(ys, swing[:, 1]) - 1
    inside = (column >= 0) & (column < cells.shape[1]) & (row >= 0) & (row < cells.shape[0])
    lowest = np.full(cells.shape, np.inf)
    np.minimum.at(lowest, (row[inside], column[inside]), swing[inside, 2])
    radius = int(np.ceil(CARVE_RADIUS_M / (xs[1] - xs[0])))
    disk = np.hypot(*np.mgrid[-radius : radius + 1, -radius : radius + 1]) <= radius
    lowest = minimum_filter(lowest, footprint=disk, mode="constant", cval=np.inf)
    with np.errstate(invalid="ignore"):
        under = lowest < tops[cells] - FLOOR_TOLERANCE_M
    centres = _cell_centres(xs, ys)
    for k in np.flatnonzero(group > 0):
        own = _rectangle_distance(centres.reshape(-1, 2), bare[k]).reshape(cells.shape) == 0
        under &= ~(own & (cells == group[k]))
    return np.where(under, 0, cells)


def _cell_centres(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Shape (ny, nx, 2): the centres [m] of the cells between edges xs (nx + 1,) and ys (ny + 1,)."""
    return np.stack(np.meshgrid((xs[:-1] + xs[1:]) / 2, (ys[:-1] + ys[1:]) / 2), axis=-1)


def _inside_hull(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Shape (M,) bool: points (M, 2) inside the convex hull of corners (K, 2)."""
    try:
        hull = ConvexHull(corners)
    except QhullError:  # all corners on a line: no area to fill
        return np.zeros(len(points), dtype=bool)
    return np.all(points @ hull.equations[:, :2].T + hull.equations[:, 2] <= 1e-9, axis=1)


def _block_mesh(
    xs: np.ndarray, ys: np.ndarray, heights: np.ndarray, floor: tuple[float, float, float]
) -> trimesh.Trimesh:
    """The blocks' flat tops and vertical walls, each wall reaching down to the floor plane.

    Args:
        xs: Cell edges along x [m]. Shape (nx + 1,).
        ys: Cell edges along y [m]. Shape (ny + 1,).
        heights: Block top of each cell [m], NaN for the floor. Shape (ny, nx).
        floor: (a, b, c) of the floor plane.
    """
    # Floor cells sit far below everything while the walls are built, then their faces are
    # dropped and the walls' feet lifted onto the plane (which is linear, so each foot edge lies
    # on it).
    tilt = abs(floor[1]) * np.ptp(xs) + abs(floor[2]) * np.ptp(ys)
    below = float(np.nanmin(heights)) - 1.0 - tilt
    mesh = rectilinear_mesh(xs, ys, np.where(np.isnan(heights), below, heights))
    vertices = np.array(mesh.vertices)
    foot = vertices[:, 2] == below
    faces = mesh.faces[~np.all(foot[mesh.faces], axis=1)]
    vertices[foot, 2] = _plane(floor, vertices[foot, 0], vertices[foot, 1])
    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)


def _record(
    block: int,
    footprints: tuple[Footprint, ...],
    group: np.ndarray,
    levels: np.ndarray,
    floor: tuple[float, float, float],
    layout: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> dict:
    """What ``Terrain.parameters["blocks"]`` says about one block."""
    xs, ys, cells = layout
    rows, columns = np.nonzero(cells == block)
    centre_x = (xs[columns] + xs[columns + 1]).mean() / 2
    centre_y = (ys[rows] + ys[rows + 1]).mean() / 2
    level = float(levels[group == block].mean())
    area = float(np.sum(np.outer(np.diff(ys), np.diff(xs))[rows, columns]))
    return {
        "level_m": level,
        "height_m": level - float(_plane(floor, centre_x, centre_y)),
        "area_m2": area,
        "bounds": [
            [float(xs[columns.min()]), float(ys[rows.min()])],
            [float(xs[columns.max() + 1]), float(ys[rows.max() + 1])],
        ],
        "steps": [
            {"foot": f.foot, "first": f.first, "last": f.last, "level_m": float(levels[k])}
            for k, f in enumerate(footprints)
            if group[k] == block
        ],
    }
