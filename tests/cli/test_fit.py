"""``vesfem fit``: outlines and images to a model state, its JSON keys, the picture, and
bad input as one line with exit 2."""
from __future__ import annotations

import json

import numpy as np
import pytest

from tests.cli.helpers import assert_not_blank, assert_one_line_error, run
from vesfem.fitting.synthetic import render_image, section_of_shape, synthetic_outline
from vesfem.io.outlines import read_outlines, write_outlines

KEYS = {"model", "branch", "v", "delta_a", "m", "c0_bar", "c0", "m0", "radius", "area",
        "volume", "axis_angle", "centre", "rms_distance", "uncertainty", "frames", "stable",
        "stability", "phase", "distance_to"}


@pytest.fixture(scope="module")
def section(prolate08):
    return section_of_shape(prolate08)


@pytest.fixture(scope="module")
def csv_path(tmp_path_factory, section):
    frames = [(str(k), synthetic_outline(section, centre=(20.0 + k, 15.0), radius=6.0,
                                         angle=0.3, noise=0.01, rng=k)) for k in range(3)]
    return write_outlines(tmp_path_factory.mktemp("fit") / "outlines.csv", frames)


def test_outlines_to_json(csv_path, prolate08):
    r = run("fit", csv_path, "--model", "ade", "--alpha", "4", "--json")
    assert r.exit_code == 0, r.stderr
    out = json.loads(r.stdout)
    assert KEYS <= set(out)
    assert out["model"] == "ade" and out["branch"] == "prolate"
    u = out["uncertainty"]
    assert abs(out["v"] - prolate08.v) < 3 * u["v"] < 0.01
    assert abs(out["radius"] - 6.0) < 3 * u["radius"]
    assert out["m0"] == pytest.approx(out["m"] + 2 * out["c0_bar"] / 4.0)
    assert out["distance_to"]["L_pear"] < 0 and out["stable"] is True
    assert [f["accepted"] for f in out["frames"]] == [True] * 3


def test_text_output_and_pixel_size(csv_path):
    r = run("fit", csv_path, "--pixel-size", "0.5", "--branch", "prolate")
    assert r.exit_code == 0, r.stderr
    head = r.stdout.splitlines()[0]
    assert head.startswith("DA prolate: v = ") and "R_A = 3.000" in head
    assert abs(float(head.split("v = ")[1].split()[0]) - 0.8) < 0.001
    assert "3 of 3 frames used" in r.stdout


def test_images_write_their_outlines_and_the_picture(tmp_path, section):
    import tifffile

    frames = [render_image(synthetic_outline(section, centre=(55.0 + 2 * k, 50.0), radius=22.0,
                                             angle=1.1, n_points=400, rng=k),
                           (100, 110), kind="phase", blur=1.2, noise=0.01, rng=k)
              for k in range(2)]
    tifffile.imwrite(tmp_path / "s.tif", np.array(frames, np.float32), photometric="minisblack")
    found, png = tmp_path / "found.csv", tmp_path / "fit.png"
    r = run("fit", tmp_path / "s.tif", "--pixel-size", "0.1", "--outlines", found,
            "--picture", png, "--json")
    assert r.exit_code == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["branch"] == "prolate" and abs(out["radius"] - 2.2) < 0.05
    assert [k for k, _ in read_outlines(found)] == ["s:0", "s:1"]
    assert_not_blank(png)


def _write(path, text):
    path.write_text(text)
    return path


def _csv(path, points):
    return write_outlines(path, [("0", points)])


@pytest.mark.parametrize("case, said", [
    ("empty", "the file is empty"),
    ("unreadable", "unreadable outline file"),
    ("open", "the outline is open"),
    ("crossing", "intersects itself"),
    ("few", "at least 20 distinct points"),
    ("no outline", "no closed outline"),
    ("no outline in any frame", "no frame has an outline to fit (2 frames"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, case, said):
    t = np.linspace(0, 2 * np.pi, 80, endpoint=False)
    circle = np.column_stack([np.cos(t), np.sin(t)])
    path = {
        "empty": lambda: _write(tmp_path / "e.csv", ""),
        "unreadable": lambda: _write(tmp_path / "u.json", "{frame: ["),
        "open": lambda: _csv(tmp_path / "o.csv", circle[:45]),
        "crossing": lambda: _csv(tmp_path / "c.csv", np.column_stack([np.sin(2 * t + 0.01),
                                                                      np.sin(t + 0.01)])),
        "few": lambda: _csv(tmp_path / "f.csv", circle[::5]),
        "no outline": lambda: _png(tmp_path / "flat.png"),
        "no outline in any frame": lambda: [_png(tmp_path / f"f{k}.png") for k in range(2)]
        and tmp_path,
    }[case]()
    assert_one_line_error(run("fit", path), 2, said)


def _png(path):
    from skimage.io import imsave

    imsave(path, np.full((40, 40), 128, np.uint8), check_contrast=False)
    return path


@pytest.mark.parametrize("args, said", [
    (["--model", "ade"], "alpha"),
    (["--branch", "torus"], "branch must be auto or one of"),
    (["--pixel-size", "0"], "pixel-size must be a finite number > 0"),
    (["--outlines", "x.csv"], "--outlines writes the outlines found in images"),
    (["--picture", "fit.jpg"], "--picture picture must end in one of .png"),
    (["--budding"], "--budding needs --alpha"),
])
def test_bad_options_are_one_line_and_exit_2(csv_path, args, said):
    assert_one_line_error(run("fit", csv_path, *args), 2, said)
