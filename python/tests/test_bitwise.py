"""The package's results equal the Rust entry points' on the fixtures, bit for bit.

Every fixture case (tests/data/cases.jsonl, 1880 cases in 16 categories) is evaluated with every
built-in kernel and two Gaussians, both precisions and the three entry points, through the
package and through the reference binary (python/reference: the integrals crate called
directly). Against the batch entry points (what the package calls) the float64 bit patterns
must be identical; against the per-pair entry points (value_with, value_and_gradient_with,
integrate_with) the values must be == (the library documents them equal to the batch ones up
to the sign of a zero).
"""

import numpy as np
import pytest

import sph_integrals as si

KERNELS = si.Kernel.names() + ["gaussian:1", "gaussian:2.5"]
ENTRIES = ["value", "gradient", "full"]
PRECISIONS = ["exact", "fast"]


def flat(entry, r):
    """The package's result of one entry point as rows of the reference's layout."""
    if entry == "value":
        return r[:, None]
    if entry == "gradient":
        m0, g0 = r
        return np.column_stack([m0, g0])
    v, g, m0, g0 = r
    return np.column_stack([v, g.reshape(-1, 6), m0, g0])


def call(k, entry, *args, precision):
    f = {"value": k.value, "gradient": k.value_and_gradient, "full": k.integrate}[entry]
    return f(*args, precision=precision)


def check_shapes(entry, r, n):
    if entry == "value":
        assert r.shape == (n,) and r.dtype == np.float64
    elif entry == "gradient":
        assert [a.shape for a in r] == [(n,), (n, 2)]
        assert all(a.dtype == np.float64 for a in r)
    else:
        assert [a.shape for a in r] == [(n, 3), (n, 3, 2), (n,), (n, 2)]
        assert all(a.dtype == np.float64 for a in r)


def same_bits(a, b):
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("entry", ENTRIES)
@pytest.mark.parametrize("name", KERNELS)
def test_fixtures_equal_the_rust_entry_points(cases, reference, name, entry, precision):
    tris, x, h, _ = cases
    k = si.Kernel(name)
    batch = reference.eval(name, precision, entry, tris, x, h, "batch")
    pair = reference.eval(name, precision, entry, tris, x, h, "pair")
    bad = [i for i, r in enumerate(batch) if isinstance(r, str)]
    # Rows the library rejects make the whole call a ValueError with the first one's index
    # and message; each is checked alone, the rest together.
    for i in bad[:5]:
        with pytest.raises(ValueError, match=f"row 0: {batch[i]}"):
            call(k, entry, tris[i : i + 1], x[i : i + 1], h[i : i + 1], precision=precision)
    ok = np.array([i for i in range(len(tris)) if i not in set(bad)])
    r = call(k, entry, tris[ok], x[ok], h[ok], precision=precision)
    check_shapes(entry, r, len(ok))
    got = flat(entry, r)
    want_batch = np.array([batch[i] for i in ok])
    want_pair = np.array([pair[i] for i in ok])
    assert got.shape == want_batch.shape
    assert same_bits(got, want_batch)
    assert np.array_equal(got, want_pair)


@pytest.mark.parametrize("name", ["wendland4", "cubic", "gaussian:2.5"])
def test_scalar_h_and_non_contiguous_inputs(cases, reference, name):
    tris, x, h, _ = cases
    k = si.Kernel(name)
    n = 300
    want = np.array(reference.eval(name, "exact", "full", tris[:n], x[:n], 0.75))
    got = flat("full", k.integrate(tris[:n], x[:n], 0.75))
    assert same_bits(got, want)
    # The same inputs as strided views: every other row of a doubled array, Fortran order,
    # and a transposed copy seen back through .T.
    tris2 = np.repeat(tris[:n], 2, axis=0)[::2]
    x_f = np.asfortranarray(x[:n])
    h_view = np.repeat(np.full(n, 0.75), 3)[::3]
    assert not tris2.flags.c_contiguous and not x_f.flags.c_contiguous
    assert not h_view.flags.c_contiguous
    got2 = flat("full", k.integrate(tris2, x_f, h_view))
    assert same_bits(got2, want)
    tris_t = np.ascontiguousarray(tris[:n].transpose(2, 1, 0)).transpose(2, 1, 0)
    assert same_bits(flat("full", k.integrate(tris_t, x[:n], np.float64(0.75))), want)


def test_precision_default_is_exact(cases):
    tris, x, h, _ = cases
    k = si.Kernel("wendland4")
    a = flat("full", k.integrate(tris, x, h))
    b = flat("full", k.integrate(tris, x, h, precision="exact"))
    c = flat("full", k.integrate(tris, x, h, precision="fast"))
    assert same_bits(a, b)
    assert not same_bits(a, c)  # Fast is a different arithmetic (error ~1e-13)
    # (the values; gradients carry units 1/h, and the fixtures' h goes down to 1e-3)
    values = [0, 1, 2, 9]
    assert np.max(np.abs(a[:, values] - c[:, values])) < 1e-10
    assert np.max(np.abs((a[:, 3:9] - c[:, 3:9]) * h[:, None])) < 1e-10


def test_the_gaussian_has_one_arithmetic(cases):
    tris, x, h, _ = cases
    k = si.Kernel.gaussian(2.5)
    assert same_bits(
        flat("full", k.integrate(tris, x, h)), flat("full", k.integrate(tris, x, h, precision="fast"))
    )


def wall_mesh():
    """A strip of 2 x 40 triangles (a wall) with shared vertices, some reversed."""
    xs = np.linspace(0.0, 4.0, 21)
    vertices = np.array([[a, 0.0] for a in xs] + [[a, -0.3] for a in xs])
    tris = []
    for i in range(20):
        a, b, c, d = i, i + 1, 21 + i + 1, 21 + i
        tris += [[a, d, b], [b, d, c]] if i % 3 else [[a, b, d], [b, c, d]]
    return vertices, np.array(tris, dtype=np.int64)


@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("name", ["wendland4", "wendland2", "quintic", "gaussian:1"])
def test_mesh_methods_equal_the_pairs(reference, name, precision):
    vertices, tris = wall_mesh()
    k = si.Kernel(name)
    x, h = np.array([1.37, 0.12]), 0.4
    gathered = vertices[tris]  # (T, 3, 2)
    xs = np.broadcast_to(x, (len(tris), 2))
    for entry, mesh_f in [
        ("value", k.mesh_value),
        ("gradient", k.mesh_value_and_gradient),
        ("full", k.mesh_integrate),
    ]:
        got = flat(entry, mesh_f(vertices, tris, x, h, precision=precision))
        want = np.array(reference.eval(name, precision, entry, gathered, xs, h))
        assert same_bits(got, want)
        assert same_bits(got, flat(entry, call(k, entry, gathered, xs, h, precision=precision)))


@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("name", si.Kernel.names())
def test_region_equals_the_rust_mesh_entry_point(reference, name, precision):
    vertices, tris = wall_mesh()
    k = si.Kernel(name)
    for x, h, which in [
        ([1.37, 0.12], 0.4, None),
        ([0.05, -0.1], 0.25, [0, 1, 2, 3, 3]),
        ([2.0, 0.7], 0.3, None),  # outside every support: zeros
    ]:
        x = np.array(x)
        w = np.arange(len(tris)) if which is None else np.array(which)
        m0, g0 = k.region_value_and_gradient(vertices, tris, x, h, which=which, precision=precision)
        want = reference.region(name, precision, vertices, tris, x, h, w)
        assert isinstance(m0, float) and g0.shape == (2,) and g0.dtype == np.float64
        assert same_bits(np.array([m0, *g0]), want)
        # and, as integrals, the sum of the triangles' (to rounding)
        m, g = k.mesh_value_and_gradient(vertices, tris[w], x, h)
        assert abs(m.sum() - m0) < 1e-12 and np.max(np.abs(g.sum(axis=0) - g0)) < 1e-10


def test_fast_region_counts_a_repeated_triangle_twice():
    # (found by this suite: Fast counted it three times next to a neighbour, fixed in b4236f3)
    vertices, tris = wall_mesh()
    k = si.Kernel("wendland2")
    x, which = np.array([0.05, -0.1]), [0, 1, 2, 3, 3]
    m0, _ = k.region_value_and_gradient(vertices, tris, x, 0.25, which=which, precision="fast")
    m = k.mesh_value(vertices, tris[which], x, 0.25, precision="fast")
    assert abs(m.sum() - m0) < 1e-12


def test_gaussian_region_is_the_sum_of_its_triangles():
    vertices, tris = wall_mesh()
    k = si.Kernel.gaussian(2.0)
    x = np.array([1.37, 0.12])
    m0, g0 = k.region_value_and_gradient(vertices, tris, x, 0.4)
    m, g = k.mesh_value_and_gradient(vertices, tris, x, 0.4)
    want_m, want_g = 0.0, np.zeros(2)
    for i in range(len(tris)):
        want_m += m[i]
        want_g = want_g + g[i]
    assert m0 == want_m and np.array_equal(g0, want_g)


def test_empty_batches():
    k = si.Kernel("wendland4")
    v, g, m0, g0 = k.integrate(np.zeros((0, 3, 2)), np.zeros((0, 2)), 1.0)
    assert v.shape == (0, 3) and g.shape == (0, 3, 2) and m0.shape == (0,) and g0.shape == (0, 2)
    assert k.value(np.zeros((0, 3, 2)), np.zeros((0, 2)), np.zeros(0)).shape == (0,)
