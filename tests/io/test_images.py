"""Microscope images: frames from a TIFF stack, a folder and a glob, and the membrane
outline found with sub-pixel accuracy in synthetic phase-contrast (dark line, bright halo)
and fluorescence images of a solved shape, blurred and noised."""
from __future__ import annotations

import numpy as np
import pytest

from vesfem.core.errors import ParameterError
from vesfem.fitting.geometry import signed_distances
from vesfem.fitting.synthetic import render_image, section_of_shape, synthetic_outline
from vesfem.io.images import find_outline, read_frames

SIZE = (110, 120)


@pytest.fixture(scope="module")
def truth(prolate08):
    return synthetic_outline(section_of_shape(prolate08), centre=(62.0, 53.0), radius=24.0,
                             angle=0.4, n_points=400, rng=0)


@pytest.mark.parametrize("kind, bias", [("phase", 0.45), ("fluorescence", 0.1)])
def test_the_membrane_is_found_within_a_fraction_of_a_pixel(truth, kind, bias):
    """Blur 1.5 px, noise 3 % of the background: rms scatter under 0.2 px, and a mean
    offset under ``bias`` px (the phase-contrast halo pulls the dark line's edges in)."""
    img = render_image(truth, SIZE, kind=kind, blur=1.5, noise=0.015, rng=1)
    found = find_outline(img, pixel_size=1.0)
    d = signed_distances(found, truth)
    assert len(found) > 200
    assert abs(d.mean()) < bias and d.std() < 0.2, (d.mean(), d.std())
    scaled = find_outline(img, pixel_size=0.2)
    assert np.allclose(scaled, 0.2 * found)


def test_an_image_without_a_closed_outline_is_one_error(truth):
    cut = render_image(truth + [60.0, 0.0], SIZE, kind="fluorescence", rng=2)   # off the edge
    with pytest.raises(ParameterError, match="no closed outline") as e:
        find_outline(cut, name="frame7")
    assert str(e.value).startswith("frame7:")
    with pytest.raises(ParameterError, match="no closed outline"):
        find_outline(np.full(SIZE, 0.3))


def test_stack_folder_and_glob(tmp_path, truth):
    import tifffile
    from skimage.io import imsave

    imgs = [render_image(truth + [k, 0.0], SIZE, kind="fluorescence", rng=k) for k in range(3)]
    tifffile.imwrite(tmp_path / "stack.tif", np.array(imgs, np.float32), photometric="minisblack")
    frames = read_frames(tmp_path / "stack.tif")
    assert [k for k, _ in frames] == ["stack:0", "stack:1", "stack:2"]
    assert np.allclose(frames[2][1], imgs[2], atol=1e-6)
    (tmp_path / "pngs").mkdir()
    for k, a in enumerate(imgs):
        imsave(tmp_path / "pngs" / f"f{k}.png", (255 * np.clip(a, 0, 1)).astype(np.uint8),
               check_contrast=False)
    assert [k for k, _ in read_frames(tmp_path / "pngs")] == ["f0", "f1", "f2"]
    assert [k for k, _ in read_frames(str(tmp_path / "pngs" / "f[12].png"))] == ["f1", "f2"]
    (tmp_path / "bad.tif").write_bytes(b"not a tiff")
    with pytest.raises(ParameterError, match="unreadable image"):
        read_frames(tmp_path / "bad.tif")
    with pytest.raises(ParameterError, match="no .tif, .tiff, .png images"):
        read_frames(str(tmp_path / "*.gif"))
