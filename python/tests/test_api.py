"""The Kernel object, input conversion, the GIL, the docstrings and the type stubs."""

import doctest
import pathlib
import threading
import time

import numpy as np
import pytest

import sph_integrals as si

TRIS = np.array([[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [[0.1, 0.1], [0.6, 0.2], [0.3, 0.7]]])
X = np.array([[0.2, 0.3], [0.3, 0.3]])


def test_names_and_repr():
    assert si.Kernel.names() == ["wendland2", "wendland4", "wendland6", "cubic", "quintic", "poly6"]
    for name in si.Kernel.names():
        k = si.Kernel(name)
        assert k.name == name
        assert repr(k) == f"Kernel('{name}')"
        assert eval(repr(k), {"Kernel": si.Kernel}) == k
    g = si.Kernel.gaussian(2.5)
    assert g.name == "gaussian:2.5" and repr(g) == "Kernel.gaussian(2.5)"
    assert si.Kernel("gaussian:2.5") == g and hash(si.Kernel("gaussian:2.5")) == hash(g)
    assert si.Kernel("wendland4") != si.Kernel("wendland2") and si.Kernel("cubic") != "cubic"
    assert isinstance(si.__version__, str)


def test_no_run_time_polynomial_kernels_yet():
    assert not hasattr(si.Kernel, "from_polynomial")


def test_safe_dtypes_are_converted():
    k = si.Kernel("wendland4")
    want = k.integrate(TRIS, X, 0.5)
    # float32 and integer inputs convert exactly to float64 (here: values exact in both).
    t8 = np.array([[[0.0, 0.0], [8.0, 0.0], [0.0, 8.0]], [[1.0, 1.0], [5.0, 2.0], [2.5, 6.0]]])
    x8 = np.array([[2.0, 3.0], [3.0, 3.25]])
    t32, x32 = t8.astype(np.float32), x8.astype(np.float32)
    got = k.integrate(t32, x32, np.float32(4.0))
    want8 = k.integrate(t8, x8, 4.0)
    for a, b in zip(got, want8):
        assert a.dtype == np.float64 and np.array_equal(a, b)
    ti = np.array([[[0, 0], [4, 0], [0, 4]]], dtype=np.int32)
    assert np.array_equal(k.value(ti, [[1, 1]], 3), k.value(ti.astype(float), np.array([[1.0, 1.0]]), 3.0))
    # nested lists and big-endian float64
    assert np.array_equal(k.value(TRIS.tolist(), X.tolist(), [0.5, 0.5]), want[2])
    assert np.array_equal(k.value(TRIS.astype(">f8"), X.astype(">f8"), 0.5), want[2])


def test_results_are_new_writable_arrays():
    k = si.Kernel("wendland4")
    m0 = k.value(TRIS, X, 0.5)
    m0[0] = 7.0  # ours to change
    assert k.value(TRIS, X, 0.5)[0] != 7.0
    ro = TRIS.copy()
    ro.flags.writeable = False
    assert np.array_equal(k.value(ro, X, 0.5), k.value(TRIS, X, 0.5))


def test_the_gil_is_released_while_computing():
    k = si.Kernel("wendland4")
    rng = np.random.default_rng(0)
    n = 400_000
    x = rng.uniform(-1, 1, (n, 2))
    tris = x[:, None, :] + rng.uniform(-0.5, 0.5, (n, 3, 2))
    count = [0]
    running = threading.Event()
    stop = threading.Event()

    def spin():
        running.set()
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    running.wait()
    time.sleep(0.01)
    start = time.perf_counter()
    before = count[0]
    k.integrate(tris, x, 0.4)
    during = count[0] - before
    elapsed = time.perf_counter() - start
    stop.set()
    t.join()
    # Holding the GIL, the counting thread would get (almost) nothing done during the call.
    assert elapsed > 0.02
    assert during > 1000, (during, elapsed)


def test_docstrings_run():
    finder = doctest.DocTestFinder()
    tests = finder.find(si.Kernel, "Kernel", globs={})
    assert tests and any(t.examples for t in tests)
    runner = doctest.DocTestRunner()
    for t in tests:
        runner.run(t)
    assert runner.failures == 0 and runner.tries > 0
    # The package docstring's example runs too.
    code = si.__doc__.split("Example::", 1)[1].split("See ", 1)[0]
    exec(compile(code.replace("\n    ", "\n"), "sph_integrals.__doc__", "exec"), {})


def test_every_method_has_a_docstring_and_a_stub():
    pkg = pathlib.Path(si.__file__).parent
    assert (pkg / "py.typed").exists(), pkg
    stub = (pkg / "__init__.pyi").read_text()
    public = [m for m in dir(si.Kernel) if not m.startswith("_")]
    assert set(public) >= {"value", "value_and_gradient", "integrate", "mesh_integrate", "name"}
    for m in public:
        assert getattr(si.Kernel, m).__doc__, m
        assert f"def {m}(" in stub, m


@pytest.mark.parametrize("precision", ["exact", "fast"])
def test_mesh_example(precision):
    # A unit square of two triangles; the particle 0.1 above its top edge.
    v = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    t = np.array([[0, 1, 2], [0, 2, 3]])
    k = si.Kernel("wendland4")
    x = np.array([0.5, 1.1])
    m0, g0 = k.region_value_and_gradient(v, t, x, 0.3, precision=precision)
    each = k.mesh_value(v, t, x, 0.3, precision=precision)
    assert each.shape == (2,) and abs(m0 - each.sum()) < 1e-13
    assert g0[1] < 0  # the wall is below: the density grows downwards


def test_stubs_match_the_module(tmp_path):
    """mypy's stubtest: the .pyi agrees with the extension (skipped without mypy)."""
    pytest.importorskip("mypy")
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "sph_integrals"],
        capture_output=True,
        text=True,
        cwd=tmp_path,  # (not site-packages: mypy would take its modules for the user's)
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_out_arrays_are_written_and_returned():
    k = si.Kernel("wendland4")
    for precision in ["exact", "fast"]:
        want = k.integrate(TRIS, X, 0.5, precision=precision)
        out = (np.full((2, 3), np.nan), np.full((2, 3, 2), np.nan), np.full(2, np.nan), np.full((2, 2), np.nan))
        got = k.integrate(TRIS, X, 0.5, precision=precision, out=out)
        assert all(a is b for a, b in zip(got, out))
        assert all(np.array_equal(a, b) for a, b in zip(got, want))
        m0 = np.empty(2)
        assert k.value(TRIS, X, 0.5, precision=precision, out=m0) is m0
        assert np.array_equal(m0, want[2])
        vg = (np.empty(2), np.empty((2, 2)))
        r = k.value_and_gradient(TRIS, X, 0.5, precision=precision, out=vg)
        assert r[0] is vg[0] and r[1] is vg[1] and np.array_equal(vg[1], want[3])
    g = si.Kernel.gaussian(2.0)
    m0 = np.empty(2)
    assert np.array_equal(g.value(TRIS, X, 0.5, out=m0), g.value(TRIS, X, 0.5))


@pytest.mark.parametrize(
    "method, out, msg",
    [
        ("value", np.empty(3), r"out must have shape \(2,\), got \(3,\)"),
        ("value", np.empty(2, dtype=np.float32), r"out must be a float64 array of shape \(2,\)"),
        ("value", [0.0, 0.0], r"out must be a float64 array"),
        ("value", np.empty(4)[::2], "out must be C-contiguous"),
        ("value_and_gradient", np.empty(2), r"out must be a tuple of 2 float64 arrays of shapes \(2,\), \(2, 2\)"),
        ("value_and_gradient", (np.empty(2),), "out must be a tuple of 2"),
        ("value_and_gradient", (np.empty(2), np.empty((2, 3))), r"out\[1\] must have shape \(2, 2\), got \(2, 3\)"),
        ("integrate", (np.empty((2, 3)), np.empty((2, 3, 2)), np.empty(2), np.empty((2, 2), order="F")), r"out\[3\] must be C-contiguous"),
    ],
)
def test_bad_out_arrays(method, out, msg):
    with pytest.raises(ValueError, match=msg):
        getattr(si.Kernel("wendland4"), method)(TRIS, X, 0.5, out=out)


def test_out_must_be_writeable_and_apart_from_the_inputs():
    k = si.Kernel("wendland4")
    ro = np.empty(2)
    ro.flags.writeable = False
    with pytest.raises(ValueError, match="cannot be written"):
        k.value(TRIS, X, 0.5, out=ro)
    h = np.full(2, 0.5)
    with pytest.raises(ValueError, match="overlaps an input"):
        k.value(TRIS, X, h, out=h)
    same = np.empty(2)
    with pytest.raises(ValueError, match="another output"):
        k.value_and_gradient(TRIS, X, 0.5, out=(same, np.empty((2, 2))))  # fine
        m = np.empty((2, 2))
        k.value_and_gradient(TRIS, X, 0.5, out=(m[:, 0].copy(), m))  # fine too
        both = np.empty((2, 2))
        k.value_and_gradient(TRIS, X, 0.5, out=(both.reshape(-1)[:2], both))
