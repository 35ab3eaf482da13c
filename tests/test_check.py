"""physedit.check end to end: a good walk passes; raised, sunk and dragged clips fail by the amounts they were changed."""

from __future__ import annotations

import numpy as np
import pytest
from contacts_samples import bundled
from physics_samples import shifted, standing, walk, walk_humanoid

import physedit
from physedit.errors import ParameterError
from physedit.physics import CATALOGUE, check
from physedit.terrain import flat


@pytest.fixture(scope="module")
def walk_report():
    return check(walk(), humanoid=walk_humanoid())


def test_good_walk_passes_with_every_metric(walk_report):
    assert walk_report.passed, [m.name for m in walk_report.failed]
    assert [m.name for m in walk_report.metrics] == [spec.name for spec in CATALOGUE]
    assert walk_report["residual_force_mean"] < 5.0  # %BW: the feet carry the walk
    assert walk_report.series["penetration_feet_m"].shape == (walk().num_frames,)


def test_step_width_is_reported_not_gated(walk_report):
    widths = walk_report.meta["step_widths_m"]
    assert len(widths) == walk_report.meta["steps"] - 2
    assert walk_report["step_width_min"] == pytest.approx(min(widths))
    assert -0.02 < walk_report["step_width_min"] < 0.12  # m: the walk's first step starts from standing
    assert walk_report.metric("step_width_min").threshold is None
    narrow = check(walk(), humanoid=walk_humanoid(), thresholds={"step_width_min": 0.05})
    assert [m.name for m in narrow.failed] == ["step_width_min"]


def test_run_passes():
    assert check(bundled("09_01-run.bvh")).passed


def test_clip_raised_one_metre_floats_and_fails(walk_report):
    raised = check(shifted(walk(), [0.0, 0.0, 1.0]), humanoid=walk_humanoid())
    assert not raised.passed
    assert raised["floating_mean"] == pytest.approx(walk_report["floating_mean"] + 1.0, abs=0.01)
    assert raised.metric("floating_mean").passed is False
    assert (
        raised["residual_force_mean"] > 90.0
    )  # nothing to push on: gravity is left to the residual


def test_floating_is_the_height_of_the_lowest_sole_point():
    still = standing()  # its lowest sole corner on z = 0; heel, ball and toe a few mm above
    grounded = check(still, humanoid=walk_humanoid())
    assert 0.0 <= grounded["floating_mean"] < 0.01
    lifted = check(shifted(still, [0.0, 0.0, 0.03]), humanoid=walk_humanoid())
    assert lifted["floating_mean"] - grounded["floating_mean"] == pytest.approx(0.03, abs=1e-6)


def test_clip_sunk_five_centimetres_fails_penetration_by_five_centimetres(walk_report):
    sunk = check(shifted(walk(), [0.0, 0.0, -0.05]), humanoid=walk_humanoid())
    assert not sunk.passed
    assert sunk["penetration_feet_max"] - walk_report["penetration_feet_max"] == pytest.approx(
        0.05, abs=0.001
    )
    failed = {m.name for m in sunk.failed}
    assert {"penetration_feet_mean", "penetration_feet_frames"} <= failed


def test_foot_dragged_ten_centimetres_during_a_plant_fails_skating_by_ten_centimetres():
    still = standing()
    quiet = check(still, humanoid=walk_humanoid())
    assert quiet["skate_max"] < 0.005 and quiet.metric("skate_max").passed
    drag = np.zeros((still.num_frames, 3))
    drag[60:180, 0] = np.linspace(0.0, 0.10, 120)  # 10 cm in one second, feet down throughout
    drag[180:, 0] = 0.10
    dragged = check(shifted(still, drag), humanoid=walk_humanoid())
    assert dragged["skate_max"] == pytest.approx(0.10, abs=0.005)
    assert dragged.metric("skate_max").passed is False


def test_flat_terrain_gives_the_plane_numbers(walk_report):
    on_terrain = check(walk(), flat(), humanoid=walk_humanoid())
    for metric in walk_report.metrics:
        other = on_terrain[metric.name]
        assert other == pytest.approx(metric.value, abs=1e-6, nan_ok=True), metric.name


def test_thresholds_can_be_changed_and_switched_off(walk_report):
    strict = check(
        walk(), humanoid=walk_humanoid(), thresholds={"skate_max": 0.001, "floating_mean": None}
    )
    assert strict.metric("skate_max").passed is False
    assert strict.metric("floating_mean").passed is None and not strict.passed
    with pytest.raises(ParameterError, match="no metric named 'skate'"):
        check(walk(), thresholds={"skate": 0.1})


def test_public_api():
    assert physedit.check is check
    report = physedit.check(walk()[:40], humanoid=walk_humanoid())
    assert isinstance(report, physedit.CheckReport)
    with pytest.raises(ParameterError, match="3 frames"):
        check(walk()[:2], humanoid=walk_humanoid())
