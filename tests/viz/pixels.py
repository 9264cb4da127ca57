"""Pixel statistics of written PNGs, shared by the viz tests."""
from __future__ import annotations

import os

import numpy as np
from matplotlib.image import imread


def rgb(path):
    """The image as uint8 RGB."""
    img = imread(os.fspath(path))
    if img.dtype != np.uint8:
        img = np.round(img * 255).astype(np.uint8)
    return img[..., :3]


def stats(img):
    """(fraction of background pixels, number of distinct colours, foreground mask, background)."""
    flat = img.reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    bg = colours[np.argmax(counts)]
    fg = np.any(img != bg, axis=-1)
    return 1.0 - fg.mean(), len(colours), fg, bg
