"""Whether off-screen OpenGL rendering works here, checked before vtk is touched.

With no OpenGL library at all vtk dies with a segmentation fault instead of raising,
so every rendering function of :mod:`vesfem.viz.scene` calls :func:`check_gl` first:
it looks for the libraries and renders a tiny scene in a subprocess (once per process).
Nothing here imports pyvista or vtk.
"""
from __future__ import annotations

import ctypes.util
import os
import subprocess
import sys

__all__ = ["check_gl", "start_gl_probe", "has_display", "GL_PACKAGES"]

GL_PACKAGES = "libgl1 libegl1"
_INSTALL_HINT = (f"install an OpenGL stack, on Debian/Ubuntu: "
                 f"apt-get install -y --no-install-recommends {GL_PACKAGES} "
                 f"(or libosmesa6 with VTK_DEFAULT_OPENGL_WINDOW=vtkOSOpenGLRenderWindow)")

_GL_STATE: dict | None = None
_RUNNING_PROBE: subprocess.Popen | None = None   # started by start_gl_probe, not yet read

_PROBE = r"""
import numpy as np, pyvista as pv
pl = pv.Plotter(off_screen=True, window_size=(1, 1))
pl.add_mesh(pv.Sphere(theta_resolution=8, phi_resolution=8), color="red")
img = pl.screenshot(return_img=True)
pl.close()
print("GLPROBE", img.shape[0], img.shape[1], int(np.asarray(img).max()))
"""


def has_display() -> bool:
    """True where an interactive window can open (non-Linux, or DISPLAY/WAYLAND_DISPLAY set)."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _choose_window(libs: dict) -> None:
    """Without a display, point vtk straight at EGL (or OSMesa) instead of trying X first."""
    if os.environ.get("VTK_DEFAULT_OPENGL_WINDOW") or has_display():
        return
    if libs.get("EGL"):
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"
    elif libs.get("OSMesa"):
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkOSOpenGLRenderWindow"


def _libraries() -> dict:
    return {name: ctypes.util.find_library(name) for name in ("EGL", "GL", "OSMesa")}


def _probe() -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", _PROBE], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def start_gl_probe() -> None:
    """Start :func:`check_gl`'s probe render in the background, so that a command that
    will render overlaps it with its solve; the next :func:`check_gl` reads its result.
    Does nothing once the check has run or without any OpenGL library (check_gl says so)."""
    global _RUNNING_PROBE
    if _GL_STATE is not None or _RUNNING_PROBE is not None:
        return
    libs = _libraries()
    if any(libs.values()):
        _choose_window(libs)
        _RUNNING_PROBE = _probe()


def check_gl(timeout: float = 120.0) -> dict:
    """Make sure off-screen OpenGL rendering works; raise RuntimeError (with a fix) if not.

    Looks for libEGL / libGL / libOSMesa and renders a 1-pixel scene with pyvista in a
    subprocess (the one :func:`start_gl_probe` started, if any), so that a vtk crash
    cannot take this process down.  A success is cached for the process.  Returns
    ``{"libraries": …, "probe": …}`` (the probe's output line).
    """
    global _GL_STATE, _RUNNING_PROBE
    if _GL_STATE is not None:
        return dict(_GL_STATE)
    libs = _libraries()
    if not any(libs.values()):
        raise RuntimeError(
            "no OpenGL library found (looked for libEGL, libGL, libOSMesa); vtk would "
            "crash with a segmentation fault when rendering. To fix: " + _INSTALL_HINT)
    _choose_window(libs)
    proc, _RUNNING_PROBE = _RUNNING_PROBE or _probe(), None
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise RuntimeError(f"the OpenGL probe render did not finish in {timeout:.0f} s; "
                           + _INSTALL_HINT) from None
    line = [ln for ln in stdout.splitlines() if ln.startswith("GLPROBE")]
    if proc.returncode != 0 or not line:
        why = ("crashed with a segmentation fault" if proc.returncode in (-11, 139)
               else f"failed (exit status {proc.returncode})")
        tail = (stderr or "").strip().splitlines()[-5:]
        raise RuntimeError(
            f"off-screen OpenGL rendering {why} (libraries found: "
            f"{ {k: v for k, v in libs.items() if v} }). To fix: {_INSTALL_HINT}"
            + ("\nprobe stderr:\n" + "\n".join(tail) if tail else ""))
    _GL_STATE = {"libraries": libs, "probe": line[0]}
    return dict(_GL_STATE)
