"""Type stubs of sph_integrals (the Rust extension sph_integrals._sph_integrals)."""

from typing import Literal, Optional, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = ["Kernel", "__version__"]

__version__: str

_Precision = Literal["exact", "fast"]
#: Anything numpy.asarray reads as an array whose dtype casts to float64 safely (bool,
#: integers, float16/32/64); float64 arrays are read as they are, any strides.
_FloatArray = npt.ArrayLike
#: An integer array (any integer dtype) of indices.
_IndexArray = npt.ArrayLike
#: A scalar, or one value per row (shape (N,)).
_Support = Union[float, npt.ArrayLike]
_F64 = npt.NDArray[np.float64]

@final
class Kernel:
    """An SPH kernel: a built-in compact kernel by name, or the Gaussian.

    Every method raises ValueError on invalid input (shapes, dtypes, non-finite coordinates,
    h <= 0, indices out of range, a result beyond the float64 range), naming the row.
    """

    def __new__(cls, name: str) -> "Kernel":
        """A kernel by name: one of Kernel.names(), or "gaussian:C" with C > 0."""
    @staticmethod
    def gaussian(c: float) -> "Kernel":
        """The Gaussian W = c²/(πh²) exp(−c²|x − x'|²/h²), c finite and > 0."""
    @staticmethod
    def names() -> list[str]:
        """The built-in compact kernels' names."""
    @property
    def name(self) -> str:
        """The name Kernel(name) takes back ("wendland4", "gaussian:2.5")."""
    def __eq__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def value(
        self,
        tris: _FloatArray,
        x: _FloatArray,
        h: _Support,
        *,
        precision: _Precision = "exact",
        out: Optional[_F64] = None,
    ) -> _F64:
        """M0 = ∫_T W: tris (N, 3, 2), x (N, 2), h scalar or (N,) -> (N,) (into `out` if given)."""
    def value_and_gradient(
        self,
        tris: _FloatArray,
        x: _FloatArray,
        h: _Support,
        *,
        precision: _Precision = "exact",
        out: Optional[Tuple[_F64, _F64]] = None,
    ) -> Tuple[_F64, _F64]:
        """(M0 (N,), G0 (N, 2)): M0 = ∫_T W, G0 = ∫_T ∇ₓW (units 1/h)."""
    def integrate(
        self,
        tris: _FloatArray,
        x: _FloatArray,
        h: _Support,
        *,
        precision: _Precision = "exact",
        out: Optional[Tuple[_F64, _F64, _F64, _F64]] = None,
    ) -> Tuple[_F64, _F64, _F64, _F64]:
        """(V (N, 3), G (N, 3, 2), M0 (N,), G0 (N, 2)): Vᵢ = ∫_T λᵢ W, Gᵢ = ∫_T λᵢ ∇ₓW."""
    def mesh_value(
        self, vertices: _FloatArray, triangles: _IndexArray, x: _FloatArray, h: float, *, precision: _Precision = "exact"
    ) -> _F64:
        """value() of one particle x (2,) against every triangle of a mesh -> (T,)."""
    def mesh_value_and_gradient(
        self, vertices: _FloatArray, triangles: _IndexArray, x: _FloatArray, h: float, *, precision: _Precision = "exact"
    ) -> Tuple[_F64, _F64]:
        """value_and_gradient() of one particle against every triangle: ((T,), (T, 2))."""
    def mesh_integrate(
        self, vertices: _FloatArray, triangles: _IndexArray, x: _FloatArray, h: float, *, precision: _Precision = "exact"
    ) -> Tuple[_F64, _F64, _F64, _F64]:
        """integrate() of one particle against every triangle: ((T, 3), (T, 3, 2), (T,), (T, 2))."""
    def region_value_and_gradient(
        self,
        vertices: _FloatArray,
        triangles: _IndexArray,
        x: _FloatArray,
        h: float,
        *,
        which: Optional[_IndexArray] = None,
        precision: _Precision = "exact",
    ) -> Tuple[float, _F64]:
        """(Σ_T M0, Σ_T G0 (2,)) over the triangles `which` (default all) as one region."""
