"""A NumPy quadrature cross-check: expected values from the kernel formulas written here.

Each kernel's shape w(q) is written out independently of the package (the Wendland functions,
poly6 and the Gaussian, with their normalisations), W(r) = w(|r|/h)/h², and
∇ₓW(x − x') = w'(q)/h³ · (x − x')/|x − x'|. The integrals over a triangle are taken by a
collapsed (Duffy) tensor Gauss–Legendre rule of n × n points, vectorised over many triangles:
x' = A + u(B − A) + uv(C − B), dx' = u |det(B − A, C − B)| du dv, λ = (1 − u, u(1 − v), uv).

Tolerances (absolute, on V, M0 and h·G, h·G0, all of size ≤ 1):
- triangles inside the support, kept 0.26 h away from the particle (the integrand is
  analytic there): 1e-14 with n = 32 for precision="exact" (measured: 3e-16); 2e-11 for
  precision="fast", whose documented error is a few times 1.5e-15 (poly6) to 2.6e-12
  (wendland6) (measured: 5e-12 for wendland4);
- the Gaussian on triangles within 1.5 h, containing the particle or not (analytic): 5e-14
  with n = 64 (measured: 1.7e-14 for c = 2.5);
- triangles across the support circle: the integrand is only C^(k-1) there for a kernel
  (1 − q)^k, so the rule converges more slowly: 1e-12 for wendland4 (k = 6, n = 160;
  measured: 8e-15);
- triangles outside the support (at least h away): exactly 0.
"""

import numpy as np
import pytest

import sph_integrals as si

PI = np.pi


def w_wendland4(q):
    return 9 / PI * (1 - q) ** 6 * (1 + 6 * q + 35 / 3 * q**2)


def dw_wendland4(q):
    return 9 / PI * (-6 * (1 - q) ** 5 * (1 + 6 * q + 35 / 3 * q**2) + (1 - q) ** 6 * (6 + 70 / 3 * q))


def w_wendland2(q):
    return 7 / PI * (1 - q) ** 4 * (1 + 4 * q)


def dw_wendland2(q):
    return 7 / PI * (-4 * (1 - q) ** 3 * (1 + 4 * q) + 4 * (1 - q) ** 4)


def w_poly6(q):
    return 4 / PI * (1 - q**2) ** 3


def dw_poly6(q):
    return 4 / PI * 3 * (1 - q**2) ** 2 * (-2 * q)


def gaussian(c):
    w = lambda q: c**2 / PI * np.exp(-(c**2) * q**2)  # noqa: E731
    dw = lambda q: -2 * c**2 * q * w(q)  # noqa: E731
    return w, dw


def compact(w, dw):
    """Zero beyond the support q = 1."""
    return (lambda q: np.where(q < 1, w(np.minimum(q, 1)), 0.0)), (
        lambda q: np.where(q < 1, dw(np.minimum(q, 1)), 0.0)
    )


KERNELS = {
    "wendland4": compact(w_wendland4, dw_wendland4),
    "wendland2": compact(w_wendland2, dw_wendland2),
    "poly6": compact(w_poly6, dw_poly6),
}


def quadrature(w, dw, tris, x, h, n):
    """(V (N, 3), G (N, 3, 2), M0 (N,), G0 (N, 2)) by the collapsed n x n Gauss rule."""
    t, wt = np.polynomial.legendre.leggauss(n)
    t, wt = 0.5 * (t + 1), 0.5 * wt
    u, v = np.meshgrid(t, t, indexing="ij")
    wu = np.outer(wt, wt).reshape(-1)
    u, v = u.reshape(-1), v.reshape(-1)
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]  # (N, 2)
    e1, e2 = b - a, c - b
    det = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])  # (N,)
    p = a[:, None, :] + u[None, :, None] * (e1[:, None, :] + v[None, :, None] * e2[:, None, :])
    lam = np.stack([1 - u, u * (1 - v), u * v], axis=0)  # (3, P)
    weight = det[:, None] * (u * wu)[None, :]  # (N, P)
    h = np.broadcast_to(h, (len(tris),))[:, None]
    r = x[:, None, :] - p  # x - x'
    rho = np.hypot(r[..., 0], r[..., 1])
    q = rho / h
    W = w(q) / h**2
    with np.errstate(invalid="ignore", divide="ignore"):
        dWr = np.where(rho > 0, dw(q) / h**3 / rho, 0.0)
    gradW = dWr[..., None] * r  # (N, P, 2)
    V = np.einsum("kp,np->nk", lam, W * weight)
    G = np.einsum("kp,npd->nkd", lam, gradW * weight[..., None])
    return V, G, V.sum(axis=1), G.sum(axis=1)


def sector_triangles(rng, n, rmin, rmax, spread):
    """Triangles whose vertices lie at radius [rmin, rmax] (units of h) within an angular
    sector of width `spread`, around random particles with random h."""
    theta0 = rng.uniform(0, 2 * PI, n)
    r = rng.uniform(rmin, rmax, (n, 3))
    th = theta0[:, None] + rng.uniform(-spread / 2, spread / 2, (n, 3))
    h = rng.uniform(0.2, 3.0, n)
    x = rng.uniform(-5, 5, (n, 2))
    tris = x[:, None, :] + h[:, None, None] * np.stack([r * np.cos(th), r * np.sin(th)], axis=-1)
    return tris, x, h


def max_errors(got, want, h):
    V, G, M0, G0 = got
    Vq, Gq, M0q, G0q = want
    return (
        max(np.max(np.abs(V - Vq)), np.max(np.abs(M0 - M0q))),
        max(np.max(np.abs((G - Gq) * h[:, None, None])), np.max(np.abs((G0 - G0q) * h[:, None]))),
    )


@pytest.mark.parametrize("precision", ["exact", "fast"])
@pytest.mark.parametrize("name", list(KERNELS))
def test_inside_the_support(name, precision):
    rng = np.random.default_rng(1)
    tris, x, h = sector_triangles(rng, 400, 0.3, 0.95, PI / 3)
    got = si.Kernel(name).integrate(tris, x, h, precision=precision)
    want = quadrature(*KERNELS[name], tris, x, h, 32)
    ev, eg = max_errors(got, want, h)
    tol = 1e-14 if precision == "exact" else 2e-11
    assert ev < tol and eg < tol, (ev, eg)
    assert np.all(got[2] > 0)


@pytest.mark.parametrize("c", [1.0, 2.5])
def test_gaussian(c):
    rng = np.random.default_rng(2)
    n = 300
    h = rng.uniform(0.2, 3.0, n)
    x = rng.uniform(-5, 5, (n, 2))
    tris = x[:, None, :] + h[:, None, None] * rng.uniform(-1.5, 1.5, (n, 3, 2))
    got = si.Kernel.gaussian(c).integrate(tris, x, h)
    # (the particle inside some of them: the Gaussian is smooth everywhere)
    want = quadrature(*gaussian(c), tris, x, h, 64)
    ev, eg = max_errors(got, want, h)
    assert ev < 5e-14 and eg < 5e-14, (ev, eg)


def test_across_the_support_circle():
    rng = np.random.default_rng(3)
    tris, x, h = sector_triangles(rng, 100, 0.5, 1.5, PI / 3)
    got = si.Kernel("wendland4").integrate(tris, x, h)
    want = quadrature(*KERNELS["wendland4"], tris, x, h, 160)
    ev, eg = max_errors(got, want, h)
    assert ev < 1e-12 and eg < 1e-12, (ev, eg)


@pytest.mark.parametrize("name", si.Kernel.names())
def test_outside_the_support_is_exactly_zero(name):
    rng = np.random.default_rng(4)
    # Vertices at 1.05 h to 3 h within 30 degrees: the whole triangle at least 1.014 h away.
    tris, x, h = sector_triangles(rng, 300, 1.05, 3.0, PI / 6)
    for precision in ["exact", "fast"]:
        V, G, M0, G0 = si.Kernel(name).integrate(tris, x, h, precision=precision)
        assert not V.any() and not G.any() and not M0.any() and not G0.any()


def test_value_and_gradient_agree_with_integrate():
    rng = np.random.default_rng(5)
    tris, x, h = sector_triangles(rng, 200, 0.0, 1.3, PI)
    k = si.Kernel("wendland4")
    V, G, M0, G0 = k.integrate(tris, x, h)
    m0, g0 = k.value_and_gradient(tris, x, h)
    assert np.allclose(m0, M0, rtol=0, atol=1e-15)
    assert np.allclose(g0 * h[:, None], G0 * h[:, None], rtol=0, atol=1e-15)
    assert np.allclose(k.value(tris, x, h), M0, rtol=0, atol=1e-15)
    assert np.allclose(V.sum(axis=1), M0, rtol=0, atol=1e-15)
