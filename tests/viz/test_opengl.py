"""Tests of vesfem.viz.opengl: GL detection (a crash must become an error) and the display."""
from __future__ import annotations

import sys

import pytest

from vesfem.viz import opengl


def test_check_gl_passes_here():
    info = opengl.check_gl()
    assert any(info["libraries"].values())
    assert info["probe"].startswith("GLPROBE 1 1")
    assert opengl.check_gl() == info   # cached


@pytest.fixture()
def unchecked(monkeypatch):
    """check_gl as in a fresh process: no cached result, no probe running."""
    monkeypatch.setattr(opengl, "_GL_STATE", None)
    monkeypatch.setattr(opengl, "_RUNNING_PROBE", None)


def test_a_probe_started_in_the_background_is_what_check_gl_reads(unchecked, monkeypatch):
    opengl.start_gl_probe()
    started = opengl._RUNNING_PROBE
    assert started is not None
    opengl.start_gl_probe()                      # one probe at a time
    assert opengl._RUNNING_PROBE is started
    assert opengl.check_gl()["probe"].startswith("GLPROBE 1 1")
    assert started.returncode == 0 and opengl._RUNNING_PROBE is None
    opengl.start_gl_probe()                      # checked: nothing more to start
    assert opengl._RUNNING_PROBE is None
    monkeypatch.setattr(opengl, "_GL_STATE", None)
    monkeypatch.setattr(opengl, "_PROBE", "raise SystemExit(4)")
    opengl.start_gl_probe()                      # a failing background probe is an error
    with pytest.raises(RuntimeError, match="exit status 4"):
        opengl.check_gl()


def test_check_gl_without_libraries(unchecked, monkeypatch):
    monkeypatch.setattr(opengl.ctypes.util, "find_library", lambda name: None)
    with pytest.raises(RuntimeError, match="libgl1 libegl1"):
        opengl.check_gl()


def test_check_gl_probe_crash_is_an_error_not_a_segfault(unchecked, monkeypatch):
    """A crashing probe (as vtk does with no GL) must become a RuntimeError here."""
    monkeypatch.setattr(opengl, "_PROBE",
                        "import os, signal; os.kill(os.getpid(), signal.SIGSEGV)")
    with pytest.raises(RuntimeError, match="segmentation fault.*libgl1 libegl1"):
        opengl.check_gl()
    monkeypatch.setattr(opengl, "_PROBE", "raise SystemExit(3)")
    with pytest.raises(RuntimeError, match="exit status 3"):
        opengl.check_gl()


def test_has_display(monkeypatch):
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert not opengl.has_display()
    monkeypatch.setenv("WAYLAND_DISPLAY", "wayland-0")
    assert opengl.has_display()
    monkeypatch.delenv("WAYLAND_DISPLAY")
    monkeypatch.setattr(sys, "platform", "darwin")
    assert opengl.has_display()
