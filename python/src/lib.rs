//! `sph_integrals._sph_integrals`: the Python extension over the `integrals` crate.
//!
//! One class, `Kernel` (a built-in compact kernel by name, or the Gaussian), whose methods take
//! NumPy arrays, validate them (shape, dtype, finiteness, `h > 0`, indices), copy them into
//! `integrals::Pair`s and call the crate's batch entry points (`value_many`,
//! `value_and_gradient_many`, `integrate_many`) with the GIL released, a block of pairs at a
//! time. Every failure is a `ValueError`; nothing here panics on user input.

#![deny(unsafe_code)]

use integrals::kernels::{BuiltIn, Gaussian, KernelChoice};
use integrals::math::{Point, Vector};
use integrals::mesh::Mesh;
use integrals::{IntegralError, Pair, Precision, Triangle, TriangleIntegrals, ValueGradient};
use numpy::ndarray::{
    ArrayView, ArrayView1, ArrayView2, ArrayView3, ArrayViewD, Dimension, Ix1, Ix2, Ix3, IxDyn,
};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// Pairs per call of a batch entry point: the inputs and results of one block stay in cache.
const BLOCK: usize = 2048;

fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// `obj` as a float64 array: a float64 ndarray as it is (any strides), anything else through
/// `numpy.asarray` and then only if its dtype casts to float64 safely (bool, integers,
/// float16/32/64); otherwise a `ValueError`.
fn f64_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| value_error(format!("{name}: not an array of numbers ({e})")))?;
    let dtype = arr.getattr("dtype")?;
    let safe: bool = np
        .call_method1("can_cast", (dtype.clone(), "float64"))?
        .extract()?;
    if !safe {
        return Err(value_error(format!(
            "{name}: dtype {} does not convert to float64 safely (pass float64, or a bool, \
             integer or float16/float32 array)",
            dtype.str()?
        )));
    }
    let arr = arr.call_method1("astype", ("float64",))?;
    Ok(arr.cast_into::<PyArrayDyn<f64>>()?)
}

/// `obj` as an int64 array of indices: integer dtypes only (a float array of indices is an
/// error, not rounded).
fn index_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyArrayDyn<i64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<i64>>() {
        return Ok(a.clone());
    }
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| value_error(format!("{name}: not an array of indices ({e})")))?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    let empty = arr.getattr("size")?.extract::<usize>()? == 0;
    if !(kind == "i" || kind == "u" || empty) {
        return Err(value_error(format!(
            "{name}: indices must have an integer dtype, got {}",
            dtype.str()?
        )));
    }
    let arr = arr.call_method1("astype", ("int64",))?;
    Ok(arr.cast_into::<PyArrayDyn<i64>>()?)
}

fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The elements of `a` in logical (C) order, whatever its strides.
fn to_vec<T: Copy>(a: &ArrayViewD<'_, T>) -> Vec<T> {
    match a.as_slice() {
        Some(s) => s.to_vec(),
        None => a.iter().copied().collect(),
    }
}

/// A float64 array of shape `(N, rest...)` (`N` free unless `n` is given).
fn read_rows<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    rest: &[usize],
    n: Option<usize>,
    form: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let ro = f64_array(obj, name)?.readonly();
    let shape = ro.shape();
    if shape.len() != rest.len() + 1 || shape[1..] != *rest {
        return Err(value_error(format!(
            "{name} must have shape {form}, got {} (ndim {})",
            shape_str(shape),
            shape.len()
        )));
    }
    if let Some(n) = n {
        if shape[0] != n {
            return Err(value_error(format!(
                "{name} has {} rows but the triangles have {n}",
                shape[0]
            )));
        }
    }
    Ok(ro)
}

/// `h`: a scalar (any 0-d input) or one per row, shape `(n,)`.
#[derive(Clone, Copy)]
enum Support<'a> {
    One(f64),
    PerRow(ArrayView1<'a, f64>),
}

impl Support<'_> {
    #[inline]
    fn at(&self, i: usize) -> f64 {
        match self {
            Support::One(h) => *h,
            Support::PerRow(h) => h[i],
        }
    }
}

/// `h` checked: 0-d, or `(n,)` unless `scalar_only`.
fn read_h<'py>(
    obj: &Bound<'py, PyAny>,
    n: usize,
    scalar_only: bool,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let ro = f64_array(obj, "h")?.readonly();
    match ro.shape() {
        [] => Ok(ro),
        [m] if !scalar_only && *m == n => Ok(ro),
        [m] if !scalar_only => Err(value_error(format!(
            "h has {m} values but the triangles have {n} rows (pass a scalar or shape ({n},))"
        ))),
        s => Err(value_error(format!(
            "h must be a scalar{}, got shape {}",
            if scalar_only {
                ""
            } else {
                " or have shape (N,)"
            },
            shape_str(s)
        ))),
    }
}

/// The view of a checked `h`.
fn support<'a>(h: &'a PyReadonlyArrayDyn<'_, f64>) -> Support<'a> {
    let v = h.as_array();
    match v.into_dimensionality::<Ix1>() {
        Ok(v) => Support::PerRow(v),
        Err(_) => Support::One(h.as_array().iter().copied().next().unwrap_or(f64::NAN)),
    }
}

fn view<'a, D: Dimension>(a: &'a PyReadonlyArrayDyn<'_, f64>) -> PyResult<ArrayView<'a, f64, D>> {
    a.as_array()
        .into_dimensionality::<D>()
        .map_err(|e| value_error(format!("internal shape error: {e}")))
}

fn parse_precision(p: &str) -> PyResult<Precision> {
    match p {
        "exact" => Ok(Precision::Exact),
        "fast" => Ok(Precision::Fast),
        _ => Err(value_error(format!(
            "precision must be \"exact\" or \"fast\", got {p:?}"
        ))),
    }
}

const WHAT: [&str; 3] = ["tri[0]", "tri[1]", "tri[2]"];

/// The particle's and `h`'s checks of the entry points, as the library's errors.
fn check_particle(x: [f64; 2], h: f64) -> Result<(), IntegralError> {
    for c in x {
        if !c.is_finite() {
            return Err(IntegralError::NonFiniteCoordinate {
                what: "x",
                value: c,
            });
        }
    }
    if !(h.is_finite() && h > 0.0) {
        return Err(IntegralError::BadSupport { h });
    }
    Ok(())
}

/// The input checks of the per-pair entry points, as the library's errors (the particle
/// first, then the vertices, then `h`, as `integrals::integrate` does).
#[inline]
fn check_pair(p: &Pair) -> Result<(), IntegralError> {
    let [a, b, c] = p.tri.vertices;
    let finite = [p.x.x, p.x.y, a.x, a.y, b.x, b.y, c.x, c.y]
        .iter()
        .all(|v| v.is_finite());
    if finite && p.h.is_finite() && p.h > 0.0 {
        return Ok(());
    }
    check_particle([p.x.x, p.x.y], f64::INFINITY).or_else(|e| match e {
        IntegralError::BadSupport { .. } => Ok(()),
        e => Err(e),
    })?;
    for (v, what) in p.tri.vertices.iter().zip(WHAT) {
        for c in [v.x, v.y] {
            if !c.is_finite() {
                return Err(IntegralError::NonFiniteCoordinate { what, value: c });
            }
        }
    }
    Err(IntegralError::BadSupport { h: p.h })
}

fn row_error(what: &str, i: usize, e: &IntegralError) -> PyErr {
    value_error(format!("{what} {i}: {e}"))
}

/// Which integrals a method asks for.
#[derive(Clone, Copy, PartialEq)]
enum Entry {
    Value,
    ValueGradient,
    Full,
}

/// Where the results go: the output arrays' data (C order), written row by row from `pos`.
struct Results<'a> {
    pos: usize,
    v: &'a mut [f64],
    g: &'a mut [f64],
    m0: &'a mut [f64],
    g0: &'a mut [f64],
}

impl Results<'_> {
    #[inline]
    fn push_value(&mut self, m0: f64) {
        self.m0[self.pos] = m0;
        self.pos += 1;
    }

    #[inline]
    fn push_vg(&mut self, r: &ValueGradient) {
        let i = self.pos;
        self.m0[i] = r.value;
        self.g0[2 * i..2 * i + 2].copy_from_slice(&[r.gradient.x, r.gradient.y]);
        self.pos += 1;
    }

    #[inline]
    fn push_full(&mut self, r: &TriangleIntegrals) {
        let i = self.pos;
        self.v[3 * i..3 * i + 3].copy_from_slice(&r.value_weights());
        let [a, b, c] = r.gradient_weights();
        self.g[6 * i..6 * i + 6].copy_from_slice(&[a.x, a.y, b.x, b.y, c.x, c.y]);
        self.m0[i] = r.value();
        let g0 = r.gradient();
        self.g0[2 * i..2 * i + 2].copy_from_slice(&[g0.x, g0.y]);
        self.pos += 1;
    }
}

/// Evaluates `pairs` (one block) with `kernel`, appending to `out`; the first error as
/// `(index within the block, error)`.
fn eval_block(
    kernel: &KernelChoice,
    pairs: &[Pair],
    precision: Precision,
    entry: Entry,
    out: &mut Results<'_>,
    scratch: &mut Scratch,
) -> Result<(), (usize, IntegralError)> {
    fn first<T>(
        rs: &[Result<T, IntegralError>],
        mut push: impl FnMut(&T),
    ) -> Result<(), (usize, IntegralError)> {
        for (i, r) in rs.iter().enumerate() {
            match r {
                Ok(r) => push(r),
                Err(e) => return Err((i, e.clone())),
            }
        }
        Ok(())
    }
    match (kernel, entry) {
        (KernelChoice::Compact(k), Entry::Value) => {
            let rs = &mut scratch.value;
            integrals::with_builtin!(*k, K => integrals::value_many::<K>(pairs, precision, rs));
            first(rs, |m0| out.push_value(*m0))
        }
        (KernelChoice::Compact(k), Entry::ValueGradient) => {
            let rs = &mut scratch.vg;
            integrals::with_builtin!(*k, K => integrals::value_and_gradient_many::<K>(pairs, precision, rs));
            first(rs, |r| out.push_vg(r))
        }
        (KernelChoice::Compact(k), Entry::Full) => {
            let rs = &mut scratch.full;
            integrals::with_builtin!(*k, K => integrals::integrate_many::<K>(pairs, precision, rs));
            first(rs, |r| out.push_full(r))
        }
        // The Gaussian has one arithmetic and no batch entry point: pair by pair.
        (KernelChoice::Gaussian(g), entry) => {
            for (i, p) in pairs.iter().enumerate() {
                let r = match entry {
                    Entry::Value => g.value(&p.tri, p.x, p.h).map(|m0| out.push_value(m0)),
                    Entry::ValueGradient => g
                        .value_and_gradient(&p.tri, p.x, p.h)
                        .map(|r| out.push_vg(&r)),
                    Entry::Full => g.integrate(&p.tri, p.x, p.h).map(|r| out.push_full(&r)),
                };
                r.map_err(|e| (i, e))?;
            }
            Ok(())
        }
    }
}

/// The particles: one per row, or one for all rows.
#[derive(Clone, Copy)]
enum Particles<'a> {
    Rows(ArrayView2<'a, f64>),
    One([f64; 2]),
}

/// The pairs' inputs as views of the caller's arrays (any strides): triangles `(n, 3, 2)`.
struct Inputs<'a> {
    n: usize,
    tris: ArrayView3<'a, f64>,
    xs: Particles<'a>,
    h: Support<'a>,
}

impl Inputs<'_> {
    #[inline]
    fn x(&self, i: usize) -> [f64; 2] {
        match self.xs {
            Particles::Rows(x) => [x[[i, 0]], x[[i, 1]]],
            Particles::One(x) => x,
        }
    }

    #[inline]
    fn pair(&self, i: usize) -> Pair {
        let t = &self.tris;
        let [x0, x1] = self.x(i);
        Pair::new(
            Triangle::new(
                Point::new(t[[i, 0, 0]], t[[i, 0, 1]]),
                Point::new(t[[i, 1, 0]], t[[i, 1, 1]]),
                Point::new(t[[i, 2, 0]], t[[i, 2, 1]]),
            ),
            Point::new(x0, x1),
            self.h.at(i),
        )
    }
}

impl Inputs<'_> {
    /// Rows `start..end` into `pairs` (cleared first), each checked as it is copied: stops
    /// at the first invalid row, returned with its error. C-contiguous inputs (the common
    /// case) are read as slices, others through their strides.
    fn fill(
        &self,
        start: usize,
        end: usize,
        pairs: &mut Vec<Pair>,
    ) -> Option<(usize, IntegralError)> {
        pairs.clear();
        let mut push = |i: usize, p: Pair| match check_pair(&p) {
            Ok(()) => {
                pairs.push(p);
                None
            }
            Err(e) => Some((i, e)),
        };
        let xs = match self.xs {
            Particles::Rows(x) => x.to_slice(),
            Particles::One(_) => None,
        };
        if let (Some(t), Some(x)) = (self.tris.to_slice(), xs) {
            let (t, x) = (&t[6 * start..6 * end], &x[2 * start..2 * end]);
            for (k, (t, x)) in t.chunks_exact(6).zip(x.chunks_exact(2)).enumerate() {
                let i = start + k;
                let tri = Triangle::new(
                    Point::new(t[0], t[1]),
                    Point::new(t[2], t[3]),
                    Point::new(t[4], t[5]),
                );
                let p = Pair::new(tri, Point::new(x[0], x[1]), self.h.at(i));
                if let Some(bad) = push(i, p) {
                    return Some(bad);
                }
            }
            return None;
        }
        (start..end).find_map(|i| push(i, self.pair(i)))
    }
}

/// The batch entry points' output vectors, reused from block to block.
#[derive(Default)]
struct Scratch {
    value: Vec<Result<f64, IntegralError>>,
    vg: Vec<Result<ValueGradient, IntegralError>>,
    full: Vec<Result<TriangleIntegrals, IntegralError>>,
}

/// Block by block: copies the block's pairs out of the arrays and checks them (holding the
/// GIL), evaluates them with the GIL released, writes the results into the output arrays.
/// The output arrays of one call: `out=` checked (float64, C-contiguous, writeable, the
/// shapes of the results), or new ones from NumPy's allocator (which asks for huge pages for
/// large arrays: ~5x cheaper to fill than fresh 4 KiB pages). Unused ones are empty.
fn outputs<'py>(
    py: Python<'py>,
    n: usize,
    entry: Entry,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<[Bound<'py, PyArrayDyn<f64>>; 4]> {
    let shapes: [&[usize]; 4] = [&[n, 3], &[n, 3, 2], &[n], &[n, 2]];
    // Which of (V, G, M0, G0) the entry point returns, in order.
    let used: &[usize] = match entry {
        Entry::Value => &[2],
        Entry::ValueGradient => &[2, 3],
        Entry::Full => &[0, 1, 2, 3],
    };
    let empty = || PyArrayDyn::<f64>::zeros(py, IxDyn(&[0]), false);
    let mut arrays = [empty(), empty(), empty(), empty()];
    let Some(out) = out else {
        for &k in used {
            arrays[k] = PyArrayDyn::<f64>::zeros(py, IxDyn(shapes[k]), false);
        }
        return Ok(arrays);
    };
    let form = |ks: &[usize]| {
        let s: Vec<String> = ks.iter().map(|&k| shape_str(shapes[k])).collect();
        s.join(", ")
    };
    let items: Vec<Bound<'py, PyAny>> = if used.len() == 1 {
        vec![out.clone()]
    } else {
        match out.cast::<PyTuple>() {
            Ok(t) if t.len() == used.len() => t.iter().collect(),
            _ => {
                return Err(value_error(format!(
                    "out must be a tuple of {} float64 arrays of shapes {}",
                    used.len(),
                    form(used)
                )))
            }
        }
    };
    for (j, (&k, item)) in used.iter().zip(items).enumerate() {
        let name = if used.len() == 1 {
            "out".to_string()
        } else {
            format!("out[{j}]")
        };
        let a = item.cast::<PyArrayDyn<f64>>().map_err(|_| {
            value_error(format!(
                "{name} must be a float64 array of shape {}",
                shape_str(shapes[k])
            ))
        })?;
        if a.shape() != shapes[k] {
            return Err(value_error(format!(
                "{name} must have shape {}, got {}",
                shape_str(shapes[k]),
                shape_str(a.shape())
            )));
        }
        if !a.is_c_contiguous() {
            return Err(value_error(format!("{name} must be C-contiguous")));
        }
        arrays[k] = a.clone();
    }
    Ok(arrays)
}

/// Block by block: copies the block's pairs out of the arrays and checks them (holding the
/// GIL), evaluates them with the GIL released, writes the results into the output arrays.
fn run<'py>(
    py: Python<'py>,
    kernel: KernelChoice,
    inputs: &Inputs<'_>,
    precision: Precision,
    entry: Entry,
    row: &str,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = inputs.n;
    let [v, g, m0, g0] = outputs(py, n, entry, out)?;
    {
        // (Fails for an output that is not writeable, named twice, or overlapping an input.)
        let borrow = |a: &Bound<'py, PyArrayDyn<f64>>, k: usize| {
            a.try_readwrite().map_err(|e| {
                value_error(format!(
                    "output {k} cannot be written: not writeable, or it overlaps an input or \
                     another output ({e})"
                ))
            })
        };
        let (mut v, mut g, mut m0, mut g0) = (
            borrow(&v, 0)?,
            borrow(&g, 1)?,
            borrow(&m0, 2)?,
            borrow(&g0, 3)?,
        );
        let mut out = Results {
            pos: 0,
            v: v.as_slice_mut()?,
            g: g.as_slice_mut()?,
            m0: m0.as_slice_mut()?,
            g0: g0.as_slice_mut()?,
        };
        let mut pairs = Vec::with_capacity(BLOCK.min(n));
        let mut scratch = Scratch::default();
        for start in (0..n).step_by(BLOCK) {
            let end = (start + BLOCK).min(n);
            // Checked as copied: an invalid row ends the block, after the rows before it
            // (whose errors, if any, come first).
            let bad = inputs.fill(start, end, &mut pairs);
            py.detach(|| eval_block(&kernel, &pairs, precision, entry, &mut out, &mut scratch))
                .map_err(|(i, e)| row_error(row, start + i, &e))?;
            if let Some((i, e)) = bad {
                return Err(row_error(row, i, &e));
            }
        }
    }
    let (v, g, m0, g0) = (v.into_any(), g.into_any(), m0.into_any(), g0.into_any());
    Ok(match entry {
        Entry::Value => m0,
        Entry::ValueGradient => PyTuple::new(py, [m0, g0])?.into_any(),
        Entry::Full => PyTuple::new(py, [v, g, m0, g0])?.into_any(),
    })
}

/// Checks `(N, 3, 2)` triangles, `(N, 2)` particles and `h`, then runs.
#[allow(clippy::too_many_arguments)]
fn run_batch<'py>(
    py: Python<'py>,
    kernel: KernelChoice,
    tris: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
    h: &Bound<'py, PyAny>,
    precision: &str,
    entry: Entry,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = parse_precision(precision)?;
    let tris = read_rows(tris, "tris", &[3, 2], None, "(N, 3, 2)")?;
    let n = tris.shape()[0];
    let x = read_rows(x, "x", &[2], Some(n), "(N, 2)")?;
    let h = read_h(h, n, false)?;
    let inputs = Inputs {
        n,
        tris: view::<Ix3>(&tris)?,
        xs: Particles::Rows(view::<Ix2>(&x)?),
        h: support(&h),
    };
    run(py, kernel, &inputs, p, entry, "row", out)
}

/// Checks a mesh and one particle, then runs on its triangles.
#[allow(clippy::too_many_arguments)]
fn run_mesh<'py>(
    py: Python<'py>,
    kernel: KernelChoice,
    vertices: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
    h: &Bound<'py, PyAny>,
    precision: &str,
    entry: Entry,
) -> PyResult<Bound<'py, PyAny>> {
    let p = parse_precision(precision)?;
    let m = mesh_inputs(vertices, triangles, x, h)?;
    let mut t = Vec::with_capacity(6 * m.triangles.len());
    for tri in &m.triangles {
        for &i in tri {
            t.extend([m.vertices[2 * i as usize], m.vertices[2 * i as usize + 1]]);
        }
    }
    let n = m.triangles.len();
    let inputs = Inputs {
        n,
        tris: ArrayView3::from_shape((n, 3, 2), &t)
            .map_err(|e| value_error(format!("internal shape error: {e}")))?,
        xs: Particles::One(m.x),
        h: Support::One(m.h),
    };
    run(py, kernel, &inputs, p, entry, "triangle", None)
}

/// A mesh's vertices `(V, 2)` and triangles `(T, 3)` (indices checked), and one particle.
struct MeshInput {
    vertices: Vec<f64>,
    triangles: Vec<[u32; 3]>,
    x: [f64; 2],
    h: f64,
}

fn mesh_inputs(
    vertices: &Bound<'_, PyAny>,
    triangles: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
    h: &Bound<'_, PyAny>,
) -> PyResult<MeshInput> {
    let vs = read_rows(vertices, "vertices", &[2], None, "(V, 2)")?;
    let nv = vs.shape()[0];
    let vs = to_vec(&vs.as_array());
    if let Some(i) = (0..nv).find(|&i| !(vs[2 * i].is_finite() && vs[2 * i + 1].is_finite())) {
        return Err(value_error(format!(
            "vertices[{i}] has a coordinate that is not finite ({}, {})",
            vs[2 * i],
            vs[2 * i + 1]
        )));
    }
    let idx = index_array(triangles, "triangles")?;
    let ro = idx.readonly();
    let view = ro.as_array();
    let shape = view.shape();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(value_error(format!(
            "triangles must have shape (T, 3), got {} (ndim {})",
            shape_str(shape),
            shape.len()
        )));
    }
    let flat = to_vec(&view);
    let mut tris = Vec::with_capacity(shape[0]);
    for (t, row) in flat.chunks_exact(3).enumerate() {
        let mut out = [0u32; 3];
        for (k, &i) in row.iter().enumerate() {
            if i < 0 || i as u64 >= nv as u64 || i > u32::MAX as i64 {
                return Err(value_error(format!(
                    "triangles[{t}] names vertex {i}, but there are {nv} vertices"
                )));
            }
            out[k] = i as u32;
        }
        tris.push(out);
    }
    let arr = f64_array(x, "x")?;
    let ro = arr.readonly();
    let xv = ro.as_array();
    if xv.shape() != [2] {
        return Err(value_error(format!(
            "x must have shape (2,) (one particle), got {}",
            shape_str(xv.shape())
        )));
    }
    let xv = to_vec(&xv);
    let h = read_h(h, 0, true)?;
    let h = h.as_array().iter().copied().next().unwrap_or(f64::NAN);
    Ok(MeshInput {
        vertices: vs,
        triangles: tris,
        x: [xv[0], xv[1]],
        h,
    })
}

/// An SPH kernel: a built-in compact kernel by name, or the Gaussian.
///
/// Kernel(name) takes every built-in name (Kernel.names(): wendland2, wendland4, wendland6,
/// cubic, quintic, poly6) and "gaussian:C"; Kernel.gaussian(c) is the Gaussian
/// W = c²/(πh²) exp(−c²|x − x'|²/h²).
///
/// Batch methods: tris (N, 3, 2), x (N, 2), h a scalar or (N,); one particle against a mesh:
/// vertices (V, 2), triangles (T, 3) of vertex indices, x (2,), h a scalar. Results are new
/// float64 arrays: M0 = ∫_T W, G0 = ∫_T ∇ₓW (the gradient with respect to the particle, units
/// 1/h), and the barycentric weights Vᵢ = ∫_T λᵢ W, Gᵢ = ∫_T λᵢ ∇ₓW (vertex i as given).
///
/// Inputs: float64 arrays are read as they are (any strides, no copy by NumPy); anything else
/// goes through numpy.asarray and is converted to float64 only if its dtype casts safely
/// (bool, integers, float16, float32), otherwise ValueError (complex, float128, strings,
/// objects). Indices must have an integer dtype. Every error is a ValueError naming the row
/// (or triangle): wrong shapes, non-finite coordinates, h <= 0 or not finite, indices out of
/// range, and the library's own errors (a result beyond the float64 range) with its message.
///
/// precision="exact" (the default, the library's Precision::Exact: double-double, rounded
/// once) or "fast" (plain float64, 50-200x faster, absolute error ~1e-15 to 1e-12). The
/// Gaussian has one arithmetic: it takes the keyword and ignores it. The GIL is released
/// while computing.
///
/// Example:
///     >>> import numpy as np, sph_integrals as si
///     >>> k = si.Kernel("wendland4")
///     >>> tris = np.array([[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]])
///     >>> x = np.array([[0.2, 0.3]])
///     >>> V, G, M0, G0 = k.integrate(tris, x, 0.5)
///     >>> V.shape, G.shape, M0.shape, G0.shape
///     ((1, 3), (1, 3, 2), (1,), (1, 2))
///     >>> bool(abs(V.sum() - M0[0]) < 1e-15)
///     True
///     >>> m0, g0 = k.value_and_gradient(tris, x, 0.5, precision="fast")
///     >>> bool(abs(m0[0] - M0[0]) < 1e-12)
///     True
#[pyclass(frozen, module = "sph_integrals", name = "Kernel")]
struct Kernel {
    choice: KernelChoice,
}

#[pymethods]
impl Kernel {
    #[new]
    fn new(name: &str) -> PyResult<Self> {
        KernelChoice::from_name(name)
            .map(|choice| Kernel { choice })
            .map_err(value_error)
    }

    /// The Gaussian with width parameter c > 0 (finite).
    #[staticmethod]
    fn gaussian(c: f64) -> PyResult<Self> {
        let g = Gaussian::new(c);
        if !g.is_valid() {
            return Err(value_error(format!(
                "the Gaussian's width parameter c must be a finite number > 0, got {c}"
            )));
        }
        Ok(Kernel {
            choice: KernelChoice::Gaussian(g),
        })
    }

    /// The names Kernel(name) accepts for the built-in compact kernels.
    #[staticmethod]
    fn names() -> Vec<&'static str> {
        BuiltIn::ALL.iter().map(|k| k.info().name).collect()
    }

    /// The kernel's name, as Kernel(name) takes it back ("wendland4", "gaussian:2.5").
    #[getter]
    fn name(&self) -> String {
        self.choice.name()
    }

    fn __repr__(&self) -> String {
        match self.choice {
            KernelChoice::Compact(_) => format!("Kernel('{}')", self.choice.name()),
            KernelChoice::Gaussian(g) => format!("Kernel.gaussian({:?})", g.c),
        }
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Kernel>()
            .is_ok_and(|o| o.get().choice == self.choice)
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut s = std::collections::hash_map::DefaultHasher::new();
        self.choice.name().hash(&mut s);
        s.finish()
    }

    /// M0 = ∫_T W for each row: tris (N, 3, 2), x (N, 2), h scalar or (N,) -> (N,).
    ///
    /// out: an optional float64 C-contiguous array of shape (N,) to write into (and return)
    /// instead of a new one; the same for the other batch methods with a tuple of their
    /// results' shapes. Its contents are unspecified after an error.
    #[pyo3(signature = (tris, x, h, *, precision = "exact", out = None))]
    #[allow(clippy::too_many_arguments)]
    fn value<'py>(
        &self,
        py: Python<'py>,
        tris: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        h: &Bound<'py, PyAny>,
        precision: &str,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        run_batch(py, self.choice, tris, x, h, precision, Entry::Value, out)
    }

    /// (M0 (N,), G0 (N, 2)): M0 = ∫_T W and G0 = ∫_T ∇ₓW for each row. out: an optional
    /// tuple (M0, G0) of float64 C-contiguous arrays to write into (see value()).
    #[pyo3(signature = (tris, x, h, *, precision = "exact", out = None))]
    #[allow(clippy::too_many_arguments)]
    fn value_and_gradient<'py>(
        &self,
        py: Python<'py>,
        tris: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        h: &Bound<'py, PyAny>,
        precision: &str,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        run_batch(
            py,
            self.choice,
            tris,
            x,
            h,
            precision,
            Entry::ValueGradient,
            out,
        )
    }

    /// (V (N, 3), G (N, 3, 2), M0 (N,), G0 (N, 2)): the barycentric weights
    /// Vᵢ = ∫_T λᵢ W, Gᵢ = ∫_T λᵢ ∇ₓW, and M0 = Σ Vᵢ, G0 = Σ Gᵢ for each row. out: an optional
    /// tuple (V, G, M0, G0) of float64 C-contiguous arrays to write into (see value()): a
    /// loop over steps then allocates nothing.
    #[pyo3(signature = (tris, x, h, *, precision = "exact", out = None))]
    #[allow(clippy::too_many_arguments)]
    fn integrate<'py>(
        &self,
        py: Python<'py>,
        tris: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        h: &Bound<'py, PyAny>,
        precision: &str,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        run_batch(py, self.choice, tris, x, h, precision, Entry::Full, out)
    }

    /// value() of one particle x (2,) against every triangle of a mesh: vertices (V, 2),
    /// triangles (T, 3) of vertex indices, h scalar -> M0 (T,).
    #[pyo3(signature = (vertices, triangles, x, h, *, precision = "exact"))]
    fn mesh_value<'py>(
        &self,
        py: Python<'py>,
        vertices: &Bound<'py, PyAny>,
        triangles: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        h: &Bound<'py, PyAny>,
        precision: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        run_mesh(
            py,
            self.choice,
            vertices,
            triangles,
            x,
            h,
            precision,
            Entry::Value,
        )
    }

    /// value_and_gradient() of one particle against every triangle of a mesh:
    /// (M0 (T,), G0 (T, 2)).
    #[pyo3(signature = (vertices, triangles, x, h, *, precision = "exact"))]
    fn mesh_value_and_gradient<'py>(
        &self,
        py: Python<'py>,
        vertices: &Bound<'py, PyAny>,
        triangles: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        h: &Bound<'py, PyAny>,
        precision: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        run_mesh(
            py,
            self.choice,
            vertices,
            triangles,
            x,
            h,
            precision,
            Entry::ValueGradient,
        )
    }

    /// integrate() of one particle against every triangle of a mesh:
    /// (V (T, 3), G (T, 3, 2), M0 (T,), G0 (T, 2)).
    #[pyo3(signature = (vertices, triangles, x, h, *, precision = "exact"))]
    fn mesh_integrate<'py>(
        &self,
        py: Python<'py>,
        vertices: &Bound<'py, PyAny>,
        triangles: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        h: &Bound<'py, PyAny>,
        precision: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        run_mesh(
            py,
            self.choice,
            vertices,
            triangles,
            x,
            h,
            precision,
            Entry::Full,
        )
    }

    /// (Σ_T M0, Σ_T G0 (2,)) over the triangles `which` of a mesh (default: all; an index
    /// named twice counts twice), evaluated as one region: integrals::mesh::
    /// region_value_and_gradient_with. The Gaussian sums its per-triangle results in order.
    #[pyo3(signature = (vertices, triangles, x, h, *, which = None, precision = "exact"))]
    #[allow(clippy::too_many_arguments)]
    fn region_value_and_gradient<'py>(
        &self,
        py: Python<'py>,
        vertices: &Bound<'py, PyAny>,
        triangles: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        h: &Bound<'py, PyAny>,
        which: Option<&Bound<'py, PyAny>>,
        precision: &str,
    ) -> PyResult<(f64, Bound<'py, PyAny>)> {
        let p = parse_precision(precision)?;
        let m = mesh_inputs(vertices, triangles, x, h)?;
        let nt = m.triangles.len();
        let which: Vec<u32> = match which {
            None => (0..nt as u32).collect(),
            Some(w) => {
                let idx = index_array(w, "which")?;
                let ro = idx.readonly();
                let view = ro.as_array();
                if view.ndim() != 1 {
                    return Err(value_error(format!(
                        "which must have shape (K,), got {}",
                        shape_str(view.shape())
                    )));
                }
                let mut out = Vec::with_capacity(view.len());
                for &i in view.iter() {
                    if i < 0 || i as u64 >= nt as u64 {
                        return Err(value_error(format!(
                            "which names triangle {i}, but the mesh has {nt} triangles"
                        )));
                    }
                    out.push(i as u32);
                }
                out
            }
        };
        let x = Point::new(m.x[0], m.x[1]);
        let h = m.h;
        check_particle(m.x, h).map_err(|e| value_error(e.to_string()))?;
        let vertices: Vec<Point> = m
            .vertices
            .chunks_exact(2)
            .map(|v| Point::new(v[0], v[1]))
            .collect();
        let mesh = Mesh::new(vertices, m.triangles).map_err(|e| value_error(e.to_string()))?;
        let kernel = self.choice;
        let r = py.detach(move || match kernel {
            KernelChoice::Compact(k) => integrals::with_builtin!(k, K => {
                integrals::mesh::region_value_and_gradient_with::<K>(&mesh, &which, x, h, p)
            }),
            KernelChoice::Gaussian(g) => {
                let mut sum = ValueGradient {
                    value: 0.0,
                    gradient: Vector::zeros(),
                };
                for &t in &which {
                    let r = g.value_and_gradient(&mesh.triangle(t as usize), x, h)?;
                    sum.value += r.value;
                    sum.gradient += r.gradient;
                }
                Ok(sum)
            }
        });
        let r = r.map_err(|e| value_error(e.to_string()))?;
        let g0 = vec![r.gradient.x, r.gradient.y].into_pyarray(py).into_any();
        Ok((r.value, g0))
    }
}

/// Exact boundary integrals of 2D SPH kernels over triangles (the Rust extension).
#[pymodule]
fn _sph_integrals(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Kernel>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
