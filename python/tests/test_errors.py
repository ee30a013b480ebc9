"""Every error path: a ValueError with a clear message, never a crash."""

import numpy as np
import pytest

import sph_integrals as si

K = si.Kernel("wendland4")
TRI = np.array([[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]] * 6)
X = np.full((6, 2), 0.25)
H = np.full(6, 0.5)
METHODS = ["value", "value_and_gradient", "integrate"]


@pytest.fixture(params=["wendland4", "cubic", "gaussian:2.5"])
def kernel(request):
    return si.Kernel(request.param)


def test_unknown_kernel_lists_the_names():
    with pytest.raises(ValueError, match=r"unknown kernel \"nope\".*wendland2, wendland4, wendland6, cubic, quintic, poly6, gaussian:C"):
        si.Kernel("nope")
    # Run-time polynomial kernels are not there (yet): a polynomial is not a name.
    with pytest.raises(ValueError, match="unknown kernel"):
        si.Kernel("poly:(1 - q)^4 (1 + 4q)")


@pytest.mark.parametrize("name", ["gaussian:0", "gaussian:-1", "gaussian:nan", "gaussian:inf", "gaussian:x"])
def test_bad_gaussian_names(name):
    with pytest.raises(ValueError, match="must be a finite number > 0"):
        si.Kernel(name)


@pytest.mark.parametrize("c", [0.0, -2.0, float("nan"), float("inf")])
def test_bad_gaussian_parameter(c):
    with pytest.raises(ValueError, match="must be a finite number > 0"):
        si.Kernel.gaussian(c)


@pytest.mark.parametrize("method", METHODS + ["mesh_value", "mesh_integrate", "region_value_and_gradient"])
def test_bad_precision(method):
    f = getattr(K, method)
    args = (TRI, X, H) if method in METHODS else (TRI[0], np.array([[0, 1, 2]]), X[0], 0.5)
    with pytest.raises(ValueError, match=r'precision must be "exact" or "fast", got "medium"'):
        f(*args, precision="medium")
    with pytest.raises(TypeError):
        f(*args, "exact")  # keyword only


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    "tris, x, h, msg",
    [
        (TRI.reshape(6, 6), X, H, r"tris must have shape \(N, 3, 2\), got \(6, 6\) \(ndim 2\)"),
        (TRI[..., [0, 1, 1]], X, H, r"tris must have shape \(N, 3, 2\), got \(6, 3, 3\)"),
        (TRI[0], X, H, r"tris must have shape \(N, 3, 2\), got \(3, 2\)"),
        (1.0, X, H, r"tris must have shape \(N, 3, 2\), got \(\) \(ndim 0\)"),
        (TRI, X[:, [0, 1, 1]], H, r"x must have shape \(N, 2\), got \(6, 3\)"),
        (TRI, X[0], H, r"x must have shape \(N, 2\), got \(2,\)"),
        (TRI, X[:5], H, r"x has 5 rows but the triangles have 6"),
        (TRI, X, H[:5], r"h has 5 values but the triangles have 6 rows"),
        (TRI, X, H.reshape(2, 3), r"h must be a scalar or have shape \(N,\), got shape \(2, 3\)"),
    ],
)
def test_shapes(kernel, method, tris, x, h, msg):
    with pytest.raises(ValueError, match=msg):
        getattr(kernel, method)(tris, x, h)


@pytest.mark.parametrize(
    "bad, msg",
    [
        (TRI.astype(np.complex128), "tris: dtype complex128 does not convert to float64 safely"),
        (TRI.astype(np.longdouble), "tris: dtype float128 does not convert to float64 safely"),
        (np.array([["a", "b"]]), "tris: dtype <U1 does not convert to float64 safely"),
        (None, "tris: dtype object does not convert to float64 safely"),
        (np.array([[1, None]], dtype=object), "tris: dtype object does not convert"),
        ([[[0, 0], [1, 0]], [[0, 0]]], "tris: not an array of numbers"),  # ragged
    ],
)
def test_dtypes(bad, msg):
    if isinstance(bad, np.ndarray) and bad.dtype == np.longdouble and np.finfo(np.longdouble).bits == 64:
        pytest.skip("longdouble is float64 on this platform")
    with pytest.raises(ValueError, match=msg):
        K.integrate(bad, X, H)
    with pytest.raises(ValueError, match=msg.replace("tris", "x")):
        K.integrate(TRI, bad, H)


def test_h_dtype():
    with pytest.raises(ValueError, match="h: dtype complex128 does not convert"):
        K.value(TRI, X, 0.5 + 1j)
    with pytest.raises(ValueError, match="h: dtype <U3 does not convert"):
        K.value(TRI, X, "0.5")


def with_value(a, index, v):
    a = a.copy()
    a[index] = v
    return a


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    "tris, x, h, msg",
    [
        (with_value(TRI, (4, 1, 0), np.nan), X, H, r"row 4: coordinate tri\[1\] is not finite \(NaN\)"),
        (with_value(TRI, (2, 2, 1), -np.inf), X, H, r"row 2: coordinate tri\[2\] is not finite \(-inf\)"),
        (TRI, with_value(X, (3, 1), np.inf), H, r"row 3: coordinate x is not finite \(inf\)"),
        (TRI, X, with_value(H, 5, 0.0), r"row 5: support radius h must be positive and finite, got 0"),
        (TRI, X, with_value(H, 1, -1.0), r"row 1: support radius h must be positive and finite, got -1"),
        (TRI, X, with_value(H, 0, np.nan), r"row 0: support radius h must be positive and finite, got NaN"),
        (TRI, X, with_value(H, 2, np.inf), r"row 2: support radius h must be positive and finite, got inf"),
        (TRI, X, -0.5, r"row 0: support radius h must be positive and finite, got -0.5"),
    ],
)
def test_invalid_values_name_the_row(kernel, method, tris, x, h, msg):
    with pytest.raises(ValueError, match=msg):
        getattr(kernel, method)(tris, x, h)


@pytest.mark.parametrize("method", METHODS)
def test_library_errors_name_the_row(method):
    # (v - x)/h beyond the range: the library's IntegralError::Overflow, on row 3.
    tris = TRI.copy()
    tris[3] = [[0.0, 0.0], [1e-140, 0.0], [0.0, 1e-140]]
    x, h = X.copy(), H.copy()
    x[3], h[3] = [2e-141, 2e-141], 1e-300
    with pytest.raises(ValueError, match=r"row 3: a result is beyond the f64 range"):
        getattr(K, method)(tris, x, h)


VERTS = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
IDX = np.array([[0, 1, 2], [0, 2, 3]])
MESH_METHODS = ["mesh_value", "mesh_value_and_gradient", "mesh_integrate", "region_value_and_gradient"]


@pytest.mark.parametrize("method", MESH_METHODS)
@pytest.mark.parametrize(
    "verts, idx, x, h, msg",
    [
        (VERTS[:, [0, 1, 1]], IDX, [0.5, 0.5], 0.3, r"vertices must have shape \(V, 2\), got \(4, 3\)"),
        (with_value(VERTS, (2, 1), np.nan), IDX, [0.5, 0.5], 0.3, r"vertices\[2\] has a coordinate that is not finite"),
        (VERTS, IDX[:, [0, 1, 2, 2]], [0.5, 0.5], 0.3, r"triangles must have shape \(T, 3\), got \(2, 4\)"),
        (VERTS, IDX[0], [0.5, 0.5], 0.3, r"triangles must have shape \(T, 3\), got \(3,\)"),
        (VERTS, with_value(IDX, (1, 2), 4), [0.5, 0.5], 0.3, r"triangles\[1\] names vertex 4, but there are 4 vertices"),
        (VERTS, with_value(IDX, (0, 0), -1), [0.5, 0.5], 0.3, r"triangles\[0\] names vertex -1"),
        (VERTS, IDX.astype(np.float64), [0.5, 0.5], 0.3, "triangles: indices must have an integer dtype, got float64"),
        (VERTS, IDX, [[0.5, 0.5]], 0.3, r"x must have shape \(2,\) \(one particle\), got \(1, 2\)"),
        (VERTS, IDX, [0.5, 0.5, 0.0], 0.3, r"x must have shape \(2,\) \(one particle\), got \(3,\)"),
        (VERTS, IDX, [0.5, 0.5], [0.3, 0.3], r"h must be a scalar, got shape \(2,\)"),
        (VERTS, IDX, [0.5, np.nan], 0.3, r"coordinate x is not finite \(NaN\)"),
        (VERTS, IDX, [0.5, 0.5], 0.0, r"support radius h must be positive and finite, got 0"),
    ],
)
def test_mesh_inputs(kernel, method, verts, idx, x, h, msg):
    with pytest.raises(ValueError, match=msg):
        getattr(kernel, method)(verts, idx, np.array(x), h)


def test_region_which_and_mesh_errors(kernel):
    x = np.array([0.5, 0.5])
    f = kernel.region_value_and_gradient
    with pytest.raises(ValueError, match="which names triangle 2, but the mesh has 2 triangles"):
        f(VERTS, IDX, x, 0.3, which=[0, 2])
    with pytest.raises(ValueError, match="which names triangle -1"):
        f(VERTS, IDX, x, 0.3, which=[-1])
    with pytest.raises(ValueError, match=r"which must have shape \(K,\), got \(1, 2\)"):
        f(VERTS, IDX, x, 0.3, which=[[0, 1]])
    with pytest.raises(ValueError, match="which: indices must have an integer dtype, got float64"):
        f(VERTS, IDX, x, 0.3, which=[0.0])
    # The library's Mesh::new error.
    with pytest.raises(ValueError, match="triangle 1 names the same vertex twice"):
        f(VERTS, np.array([[0, 1, 2], [0, 0, 3]]), x, 0.3)
    # (the per-triangle methods take it: a zero-area triangle gives zeros)
    assert kernel.mesh_value(VERTS, np.array([[0, 0, 3]]), x, 0.3)[0] == 0.0


def test_mesh_error_rows_are_triangles():
    verts = np.array([[0.0, 0.0], [1e-140, 0.0], [0.0, 1e-140], [1.0, 1.0], [2.0, 1.0], [1.0, 2.0]])
    with pytest.raises(ValueError, match=r"triangle 1: a result is beyond the f64 range"):
        K.mesh_value(verts, np.array([[3, 4, 5], [0, 1, 2]]), np.array([2e-141, 2e-141]), 1e-300)


def test_wrong_argument_types_are_type_errors():
    with pytest.raises(TypeError):
        si.Kernel(4)
    with pytest.raises(TypeError):
        K.value(TRI, X)


def test_the_first_bad_row_is_reported_whatever_its_kind():
    tris, x, h = TRI.copy(), X.copy(), H.copy()
    # row 1: the library's overflow; row 3: a NaN (found while copying the rows)
    tris[1] = [[0.0, 0.0], [1e-140, 0.0], [0.0, 1e-140]]
    x[1], h[1] = [2e-141, 2e-141], 1e-300
    tris[3, 0, 0] = np.nan
    with pytest.raises(ValueError, match="row 1: a result is beyond the f64 range"):
        K.integrate(tris, x, h)
    tris[0, 2, 1] = np.nan
    with pytest.raises(ValueError, match=r"row 0: coordinate tri\[2\] is not finite"):
        K.integrate(tris, x, h)
    # across blocks of pairs (2048 a block): the row index is the caller's
    big_t, big_x = np.repeat(TRI[:1], 5000, axis=0), np.repeat(X[:1], 5000, axis=0)
    big_h = np.full(5000, 0.5)
    big_h[4321] = -1.0
    with pytest.raises(ValueError, match="row 4321: support radius h must be positive"):
        K.value(big_t, big_x, big_h)
