"""Area, volume and bending energy of an axisymmetric contour by spectral quadrature.

Independent of the series being tested: the contour comes from
``perturbed_contour`` and nothing else of vesfem.theory is used.  C0 = 1 units.
"""
import math

import numpy as np

from vesfem.theory.perturbation import perturbed_contour

PI = math.pi
NQ = 128  # points on (0, π); the curve is extended to a 2π-periodic one


def theta_grid(n=NQ):
    return PI * (np.arange(n) + 0.5) / n  # midpoints: never on the axis


def contour_functionals(r, z, n=NQ):
    """(A, V, E) of the axisymmetric surface with meridian (r, z) sampled on theta_grid.

    The meridian is continued through the poles (r odd, z even about θ = 0, π)
    into a smooth 2π-periodic closed curve; derivatives and the integrals over
    (0, π) are evaluated spectrally from its Fourier series.
    """
    rf = np.concatenate([r, -r[::-1]])
    zf = np.concatenate([z, z[::-1]])
    N = 2 * n
    k = np.fft.fftfreq(N, d=1.0 / N)
    ik = 1j * k
    ik1 = ik.copy()
    ik1[N // 2] = 0.0

    def d(f, m=1):
        return np.real(np.fft.ifft((ik1 if m == 1 else ik**2) * np.fft.fft(f)))

    r1, z1, r2, z2 = d(rf), d(zf), d(rf, 2), d(zf, 2)
    t = np.hypot(r1, z1)
    c_mer = (z1 * r2 - r1 * z2) / t**3
    c_par = -z1 / (rf * t)
    theta0 = PI / (2 * n)
    w = np.zeros(N, dtype=complex)  # ∫_0^π e^{ikθ} dθ
    w[0] = PI
    odd = (np.abs(k.astype(int)) % 2) == 1
    w[odd] = 2j / k[odd]

    def integral(g):
        gh = np.fft.fft(g) * np.exp(-1j * k * theta0) / N
        return float(np.real(np.sum(gh * w)))

    A = integral(2 * PI * rf * t)
    V = integral(-PI * rf**2 * z1)
    E = integral(0.5 * (c_mer + c_par - 1.0) ** 2 * 2 * PI * rf * t)
    return A, V, E


def functionals(R, coeffs):
    """(A, V, E) of R(θ) = R{1 + Σ a_l Y_l0(θ)} (3.35)."""
    r, z = perturbed_contour(R, coeffs, theta=theta_grid())
    return contour_functionals(r, z)
