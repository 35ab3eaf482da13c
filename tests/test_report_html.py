"""The HTML report: metric values, images, atomic writing, the ``report`` command."""

import base64
import io
import math
import os
import re
import struct
import warnings
import zlib
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from physedit import PhyseditWarning, read_bvh, write_bvh
from physedit.cli.main import main
from physedit.contacts import find_foot_points
from physedit.physics.catalogue import SPECS
from physedit.reports import html as html_report
from physedit.reports import pictures
from physedit.reports.comparison import compare
from physedit.reports.plots import PLOTS, leg_joints, rotation_angles_deg
from physedit.terrain import bumps, save_terrain

DATA = Path(__file__).parent / "data"
#: Display factor of each catalogue unit in the report (lengths in mm, shares in per cent).
FACTORS = {"m": 1000.0, "m/s": 1000.0, "share": 100.0}
FRAMES, SIZE = 3, (160, 120)
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _walk():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhyseditWarning)
        return read_bvh(DATA / "02_01-walk.bvh")[:150]


def _terrain():
    return bumps(amplitude=0.05, wavelength=1.0, bounds=((-3.0, -2.0), (3.0, 2.0)))


@pytest.fixture(scope="module")
def comparison():
    return compare(_walk(), _terrain())


@pytest.fixture(scope="module")
def report_text(comparison, tmp_path_factory):
    path = tmp_path_factory.mktemp("report") / "report.html"
    html_report.write_report(path, comparison, frames=FRAMES, size=SIZE)
    return path.read_text(encoding="utf-8")


class _Cells(HTMLParser):
    """Collects the metric value and verdict cells and the images of a report."""

    def __init__(self):
        super().__init__()
        self.values, self.images, self._open, self.verdicts = {}, [], None, {}
        self._after = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "td" and "data-motion" in attrs:
            self._open = (
                attrs["data-metric"],
                attrs["data-motion"],
                attrs["data-value"],
                attrs["data-unit"],
            )
        elif tag == "td" and self._after is not None:
            self._open = ("verdict", self._after)
        elif tag == "img":
            self.images.append((attrs["alt"], attrs["src"]))

    def handle_data(self, data):
        if self._open and self._open[0] == "verdict":
            self.verdicts[self._open[1]] = data
            self._open, self._after = None, None
        elif self._open:
            name, motion, value, unit = self._open
            assert (name, motion) not in self.values, f"{name} {motion} shown twice"
            self.values[(name, motion)] = (value, unit, data)
            self._open, self._after = None, (name, motion)


def _parse(text):
    cells = _Cells()
    cells.feed(text)
    return cells


def _png_size(data):
    """Width and height from the IHDR chunk, after checking its CRC (independent of any imaging library)."""
    assert data[:8] == PNG_SIGNATURE
    length, kind = struct.unpack(">I4s", data[8:16])
    assert kind == b"IHDR" and length == 13
    chunk = data[16 : 16 + length]
    assert struct.unpack(">I", data[16 + length : 20 + length])[0] == zlib.crc32(kind + chunk)
    return struct.unpack(">II", chunk[:8])


def _decode(src):
    assert src.startswith("data:image/png;base64,")
    return base64.b64decode(src.split(",", 1)[1], validate=True)


def test_every_metric_value_equals_the_check_report(comparison, report_text):
    cells = _parse(report_text)
    for motion, report in (("naive", comparison.naive_check), ("edited", comparison.edited_check)):
        assert {name for name, m in cells.values if m == motion} == set(SPECS)
        for metric in report.metrics:
            value, unit, text = cells.values[(metric.name, motion)]
            assert unit == metric.unit
            exact = float(value)
            assert exact == metric.value or (math.isnan(exact) and math.isnan(metric.value)), (
                metric.name
            )
            shown = metric.value * FACTORS.get(metric.unit, 1.0)
            if math.isnan(shown):
                assert text == "n/a"
            else:  # four significant digits on screen
                assert float(text) == pytest.approx(shown, rel=6e-4, abs=1e-9), (
                    metric.name,
                    text,
                    shown,
                )
            verdict = cells.verdicts[(metric.name, motion)]
            assert verdict == {True: "pass", False: "FAIL", None: "not gated"}[metric.passed], (
                metric.name
            )


def test_overall_verdicts_name_the_failed_metrics(comparison, report_text):
    for name, report in (("Naive", comparison.naive_check), ("Edited", comparison.edited_check)):
        line = re.search(rf'<p class="verdict">{name}: (.*?)</p>', report_text).group(1)
        assert ("PASSED" in line) == report.passed
        assert set(re.findall(r"<code>(\w+)</code>", line)) == {
            metric.name for metric in report.failed
        }


def test_report_is_self_contained(report_text):
    assert report_text.startswith("<!DOCTYPE html>") and report_text.rstrip().endswith("</html>")
    assert "<script" not in report_text.lower()
    assert not re.search(r"""(src|href)=["'](https?:)?//""", report_text)
    for _, src in _parse(report_text).images:
        assert src.startswith("data:image/png;base64,")


def test_images_are_valid_pngs_of_the_expected_size_and_not_blank(report_text):
    images = dict(_parse(report_text).images)
    assert set(images) == {spec.title for spec in PLOTS} | {
        "Filmstrip, naive",
        "Filmstrip, edited",
        "Feet where the naive motion is deepest",
        "Feet where the edited motion is deepest",
    }
    width, height = SIZE
    expected = {
        "Filmstrip, naive": (FRAMES * width + (FRAMES - 1) * 4, height),
        "Filmstrip, edited": (FRAMES * width + (FRAMES - 1) * 4, height),
        "Feet where the naive motion is deepest": (2 * width + 4, height),
        "Feet where the edited motion is deepest": (2 * width + 4, height),
    }
    for title, src in images.items():
        data = _decode(src)
        size = _png_size(data)
        pixels = matplotlib.image.imread(
            io.BytesIO(data), format="png"
        )  # Pillow decodes (and checks) it all
        assert pixels.shape[1::-1] == size
        if title in expected:
            assert size == expected[title], title
        else:
            assert size[0] == 1000, title  # 10 in at 100 dpi
        assert pixels[..., :3].std() > 0.05, f"{title} looks blank"


def test_filmstrips_show_the_humanoid_in_every_frame(report_text):
    width = SIZE[0]
    for title in ("Filmstrip, naive", "Filmstrip, edited"):
        pixels = matplotlib.image.imread(
            io.BytesIO(_decode(dict(_parse(report_text).images)[title])), format="png"
        )
        rgb = pixels[..., :3]
        skin = (rgb[..., 0] - rgb[..., 2] > 0.15) & (
            rgb[..., 0] > 0.4
        )  # the humanoid's tan, not the grey ground
        for frame in range(FRAMES):
            start = frame * (width + 4)
            assert skin[:, start : start + width].sum() > 100, (
                f"{title}: no humanoid in frame {frame}"
            )


def test_close_ups_are_at_the_deepest_frames(comparison, report_text):
    for name, report in (("naive", comparison.naive_check), ("edited", comparison.edited_check)):
        frame = int(np.argmax(report.series["penetration_feet_m"]))
        caption = re.search(
            rf"Feet at frame (\d+) \([^)]*\), where the {name} feet are deepest \(([\d.]+) mm",
            report_text,
        )
        assert int(caption.group(1)) == frame
        assert float(caption.group(2)) == pytest.approx(
            1000 * report.series["penetration_feet_m"][frame], abs=0.05
        )


def test_failed_write_leaves_the_old_file_and_no_temporary(comparison, tmp_path, monkeypatch):
    path = tmp_path / "report.html"
    path.write_text("old report\n")

    def broken(_):
        raise RuntimeError("disk full")

    # The edit section comes after plots (and would come after pictures): the file is half written then.
    monkeypatch.setattr(html_report, "edit_section", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        html_report.write_report(path, comparison, frames=0)
    assert path.read_text() == "old report\n"
    assert os.listdir(tmp_path) == ["report.html"]


def test_no_pictures_needs_no_rendering(comparison, tmp_path, monkeypatch):
    def no_gl(*_, **__):
        raise AssertionError("rendered although 0 frames were asked for")

    monkeypatch.setattr(pictures, "render_frames", no_gl)
    written = html_report.write_report(tmp_path / "r.html", comparison, frames=0)
    text = written.path.read_text()
    assert set(written.seconds) == {"edit", "check naive", "check edited", "plots"}
    assert "Not rendered" in text and "Filmstrip" not in text


def test_leg_joint_angles_match_scipy(comparison):
    motion = comparison.edited
    joints = leg_joints(motion.skeleton, find_foot_points(motion.skeleton))
    names = {
        foot: [motion.skeleton.joint_names[j] for j in chain] for foot, chain in joints.items()
    }
    assert names == {
        "left": ["LeftUpLeg", "LeftLeg", "LeftFoot"],
        "right": ["RightUpLeg", "RightLeg", "RightFoot"],
    }
    quaternions = motion.rotations_wxyz[:, list(joints["left"])]
    expected = np.degrees(
        Rotation.from_quat(quaternions.reshape(-1, 4), scalar_first=True).magnitude()
    )
    np.testing.assert_allclose(
        rotation_angles_deg(motion, joints["left"]).ravel(), expected, atol=1e-9
    )


def test_cropped_terrain_keeps_heights_exactly():
    terrain = _terrain()
    low, high = np.array([-1.3, -0.7]), np.array([1.9, 0.45])
    cropped = pictures.cropped_terrain(terrain, low, high)
    np.testing.assert_allclose(cropped.bounds, [low, high], atol=1e-12)
    xy = np.random.default_rng(0).uniform(low, high, (500, 2))
    np.testing.assert_allclose(cropped.height_at(xy), terrain.height_at(xy), atol=1e-12)


def test_report_command_writes_the_file_and_refuses_to_overwrite_inputs(tmp_path, capsys):
    clip, terrain_file, out = tmp_path / "walk.bvh", tmp_path / "bumps.ply", tmp_path / "walk.html"
    write_bvh(_walk(), clip)
    save_terrain(_terrain(), terrain_file)
    args = ["--terrain", str(terrain_file), "--frames", "2", "--size", "160", "120"]
    assert main(["report", str(clip), "-o", str(out), *args]) == 0
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and "Filmstrip, edited" in text
    assert str(out) in capsys.readouterr().out
    for victim in (clip, terrain_file):
        before = victim.read_bytes()
        assert main(["report", str(clip), "-o", str(victim), *args]) == 2
        assert "is an input file" in capsys.readouterr().err
        assert victim.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["bumps.ply", "walk.bvh", "walk.html"]


def test_report_command_prints_naive_and_edited_side_by_side_and_writes_the_edit(tmp_path, capsys):
    # The README's main job: on the step-up plateau the clip merely placed sinks its feet into the step,
    # and the edit lifts them out; the table must say so, metric by metric.
    output, edited = tmp_path / "out" / "walk.html", tmp_path / "out" / "walk.bvh"
    clip = DATA / "02_01-walk.bvh"
    code = main(["report", str(clip), "--terrain", "plateau", "-o", str(output), "--bvh", str(edited), "--frames", "0"])
    printed = capsys.readouterr().out
    assert code == 0 and output.is_file()
    rows = {line.split()[0]: line.split() for line in printed.splitlines() if line.startswith("    ")}
    naive_value, naive_verdict, edited_value, edited_verdict = rows["penetration_feet_mean"][-4:]
    assert naive_verdict == "FAIL" and edited_verdict == "ok"
    assert float(edited_value) < float(naive_value)
    assert "naive: FAILED" in printed and "edited: PASSED" in printed
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhyseditWarning)
        assert read_bvh(edited).num_frames == read_bvh(clip).num_frames
