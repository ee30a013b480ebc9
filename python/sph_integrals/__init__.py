"""Exact boundary integrals of 2D SPH kernels over triangles, over NumPy arrays.

The Rust crate ``integrals`` (this repository) evaluates closed forms of the integrals of an SPH
kernel ``W`` and of its gradient over triangles; this package calls its batch entry points on
arrays, with the GIL released.

Example::

    import numpy as np
    import sph_integrals as si

    k = si.Kernel("wendland4")
    tris = np.array([[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]])   # (N, 3, 2)
    x = np.array([[0.2, 0.3]])                                 # (N, 2)
    V, G, M0, G0 = k.integrate(tris, x, 0.5)                   # h: scalar or (N,)
    assert np.allclose(V.sum(axis=1), M0)
    print(M0, G0)

See :class:`Kernel` for every method, the inputs they accept and their errors.
"""

from ._sph_integrals import Kernel, __version__

__all__ = ["Kernel", "__version__"]
