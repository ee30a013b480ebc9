//! The Rust side of the Python package's tests and benchmark: the `integrals` crate's entry
//! points called directly, on pairs read from text (tests) or raw float64 (benchmark).
//!
//! ```text
//! sph-integrals-reference eval KERNEL PRECISION ENTRY [batch|pair] < pairs.txt
//!     a line "x0 x1 h a0 a1 b0 b1 c0 c1" per pair in; per pair out, floats as Rust's `{:?}`
//!     (shortest round trip): value "M0"; gradient "M0 G0x G0y";
//!     full "V0 V1 V2 G00 G01 G10 G11 G20 G21 M0 G0x G0y"; or "error <message>".
//!     batch (default): value_many / value_and_gradient_many / integrate_many;
//!     pair: value_with / value_and_gradient_with / integrate_with, one call per pair.
//! sph-integrals-reference region KERNEL PRECISION < mesh.txt
//!     "x0 x1 h", "V", V lines "x y", "T", T lines "a b c", then "K" and K triangle indices
//!     (one a line) in; "M0 G0x G0y" or "error <message>" out
//!     (integrals::mesh::region_value_and_gradient_with).
//! sph-integrals-reference bench KERNEL PRECISION ENTRY FILE REPEAT
//!     FILE: raw little-endian float64, 9 per pair as above; times the batch entry point over
//!     all pairs REPEAT times (one output vector reused: warm after the first call) and prints "pairs=<n> ns_per_pair=<median> min=<..> max=<..>
//!     seconds=<median>".
//! ```
//! KERNEL: a name `integrals::kernels::KernelChoice::from_name` takes (the Gaussian has no batch
//! entry point: pair by pair, and one arithmetic); PRECISION: exact or fast; ENTRY: value,
//! gradient or full.

use integrals::kernels::KernelChoice;
use integrals::math::Point;
use integrals::mesh::Mesh;
use integrals::{IntegralError, Pair, Precision, Triangle};
use std::io::{self, BufRead, Read, Write};
use std::process::ExitCode;
use std::time::Instant;

fn pair_from(v: &[f64]) -> Pair {
    Pair::new(
        Triangle::from([[v[3], v[4]], [v[5], v[6]], [v[7], v[8]]]),
        Point::new(v[0], v[1]),
        v[2],
    )
}

fn floats(line: &str) -> Result<Vec<f64>, String> {
    line.split_whitespace()
        .map(|s| {
            s.parse::<f64>()
                .map_err(|e| format!("bad number {s:?}: {e}"))
        })
        .collect()
}

type Row = Result<Vec<f64>, IntegralError>;

/// One output row per pair, through the batch entry points (`batch`) or pair by pair.
fn eval(
    k: &KernelChoice,
    pairs: &[Pair],
    precision: Precision,
    entry: &str,
    batch: bool,
) -> Vec<Row> {
    let full = |r: integrals::TriangleIntegrals| {
        let mut o: Vec<f64> = r.value_weights().to_vec();
        for g in r.gradient_weights() {
            o.extend([g.x, g.y]);
        }
        o.push(r.value());
        o.extend([r.gradient().x, r.gradient().y]);
        o
    };
    let vg = |r: integrals::ValueGradient| vec![r.value, r.gradient.x, r.gradient.y];
    match k {
        KernelChoice::Compact(b) => integrals::with_builtin!(*b, K => {
            match (entry, batch) {
                ("value", true) => {
                    let mut out = Vec::new();
                    integrals::value_many::<K>(pairs, precision, &mut out);
                    out.into_iter().map(|r| r.map(|m| vec![m])).collect()
                }
                ("gradient", true) => {
                    let mut out = Vec::new();
                    integrals::value_and_gradient_many::<K>(pairs, precision, &mut out);
                    out.into_iter().map(|r| r.map(vg)).collect()
                }
                ("full", true) => {
                    let mut out = Vec::new();
                    integrals::integrate_many::<K>(pairs, precision, &mut out);
                    out.into_iter().map(|r| r.map(full)).collect()
                }
                ("value", false) => pairs
                    .iter()
                    .map(|p| integrals::value_with::<K>(&p.tri, p.x, p.h, precision).map(|m| vec![m]))
                    .collect(),
                ("gradient", false) => pairs
                    .iter()
                    .map(|p| integrals::value_and_gradient_with::<K>(&p.tri, p.x, p.h, precision).map(vg))
                    .collect(),
                _ => pairs
                    .iter()
                    .map(|p| integrals::integrate_with::<K>(&p.tri, p.x, p.h, precision).map(full))
                    .collect(),
            }
        }),
        KernelChoice::Gaussian(g) => pairs
            .iter()
            .map(|p| match entry {
                "value" => g.value(&p.tri, p.x, p.h).map(|m| vec![m]),
                "gradient" => g.value_and_gradient(&p.tri, p.x, p.h).map(vg),
                _ => g.integrate(&p.tri, p.x, p.h).map(full),
            })
            .collect(),
    }
}

fn write_row(out: &mut impl Write, r: &Row) -> io::Result<()> {
    match r {
        Ok(v) => {
            let s: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
            writeln!(out, "{}", s.join(" "))
        }
        Err(e) => writeln!(out, "error {e}"),
    }
}

fn cmd_eval(args: &[String]) -> Result<(), String> {
    let [k, p, entry, rest @ ..] = args else {
        return Err("eval KERNEL PRECISION ENTRY [batch|pair]".into());
    };
    let k = KernelChoice::from_name(k)?;
    let p = precision(p)?;
    entry_ok(entry)?;
    let batch = match rest.first().map(String::as_str) {
        None | Some("batch") => true,
        Some("pair") => false,
        Some(o) => return Err(format!("expected batch or pair, got {o}")),
    };
    let mut pairs = Vec::new();
    for line in io::stdin().lock().lines() {
        let line = line.map_err(|e| e.to_string())?;
        let v = floats(&line)?;
        if v.len() != 9 {
            return Err(format!("expected 9 numbers a line, got {}", v.len()));
        }
        pairs.push(pair_from(&v));
    }
    let rows = eval(&k, &pairs, p, entry, batch);
    let mut out = io::BufWriter::new(io::stdout().lock());
    for r in &rows {
        write_row(&mut out, r).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn cmd_region(args: &[String]) -> Result<(), String> {
    let [k, p] = args else {
        return Err("region KERNEL PRECISION".into());
    };
    let KernelChoice::Compact(b) = KernelChoice::from_name(k)? else {
        return Err("region: compact kernels only".into());
    };
    let p = precision(p)?;
    let mut text = String::new();
    io::stdin()
        .read_to_string(&mut text)
        .map_err(|e| e.to_string())?;
    let mut lines = text.lines();
    let mut next = || floats(lines.next().unwrap_or(""));
    let head = next()?;
    let (x, h) = (Point::new(head[0], head[1]), head[2]);
    let nv = next()?[0] as usize;
    let vertices: Vec<Point> = (0..nv)
        .map(|_| next().map(|v| Point::new(v[0], v[1])))
        .collect::<Result<_, _>>()?;
    let nt = next()?[0] as usize;
    let tris: Vec<[u32; 3]> = (0..nt)
        .map(|_| next().map(|v| [v[0] as u32, v[1] as u32, v[2] as u32]))
        .collect::<Result<_, _>>()?;
    let nw = next()?[0] as usize;
    let which: Vec<u32> = (0..nw)
        .map(|_| next().map(|v| v[0] as u32))
        .collect::<Result<_, _>>()?;
    let mesh = Mesh::new(vertices, tris).map_err(|e| e.to_string())?;
    let r = integrals::with_builtin!(b, K => {
        integrals::mesh::region_value_and_gradient_with::<K>(&mesh, &which, x, h, p)
    });
    let row = r.map(|r| vec![r.value, r.gradient.x, r.gradient.y]);
    write_row(&mut io::stdout().lock(), &row).map_err(|e| e.to_string())
}

fn cmd_bench(args: &[String]) -> Result<(), String> {
    let [k, p, entry, file, repeat] = args else {
        return Err("bench KERNEL PRECISION ENTRY FILE REPEAT".into());
    };
    let k = KernelChoice::from_name(k)?;
    let p = precision(p)?;
    entry_ok(entry)?;
    let repeat: usize = repeat.parse().map_err(|e| format!("REPEAT: {e}"))?;
    let bytes = std::fs::read(file).map_err(|e| format!("{file}: {e}"))?;
    let v: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
        .collect();
    let pairs: Vec<Pair> = v.chunks_exact(9).map(pair_from).collect();
    let (mut times, errors) = time_batch(&k, &pairs, p, entry, repeat.max(1));
    times.sort_by(f64::total_cmp);
    let n = pairs.len().max(1) as f64;
    let med = times[times.len() / 2];
    println!(
        "pairs={} ns_per_pair={:.1} min={:.1} max={:.1} seconds={:.4} errors={errors}",
        pairs.len(),
        med / n * 1e9,
        times[0] / n * 1e9,
        times[times.len() - 1] / n * 1e9,
        med
    );
    Ok(())
}

/// `repeat` calls of the batch entry point over `pairs`, into one output vector reused from
/// call to call (as a simulation's neighbour loop reuses it: after the first call, no page
/// faults): the seconds of each call, and the number of errors.
fn time_batch(
    k: &KernelChoice,
    pairs: &[Pair],
    p: Precision,
    entry: &str,
    repeat: usize,
) -> (Vec<f64>, usize) {
    fn run<T>(
        repeat: usize,
        mut f: impl FnMut(&mut Vec<Result<T, IntegralError>>),
    ) -> (Vec<f64>, usize) {
        let mut out = Vec::new();
        let times = (0..repeat)
            .map(|_| {
                let t = Instant::now();
                f(&mut out);
                let s = t.elapsed().as_secs_f64();
                std::hint::black_box(&out);
                s
            })
            .collect();
        (times, out.iter().filter(|r| r.is_err()).count())
    }
    match k {
        KernelChoice::Compact(b) => integrals::with_builtin!(*b, K => match entry {
            "value" => run(repeat, |o| integrals::value_many::<K>(pairs, p, o)),
            "gradient" => run(repeat, |o| integrals::value_and_gradient_many::<K>(pairs, p, o)),
            _ => run(repeat, |o| integrals::integrate_many::<K>(pairs, p, o)),
        }),
        KernelChoice::Gaussian(_) => {
            let mut errors = 0;
            let times = (0..repeat)
                .map(|_| {
                    let t = Instant::now();
                    let rows = eval(k, pairs, p, entry, true);
                    let s = t.elapsed().as_secs_f64();
                    errors = std::hint::black_box(rows)
                        .iter()
                        .filter(|r| r.is_err())
                        .count();
                    s
                })
                .collect();
            (times, errors)
        }
    }
}

fn precision(p: &str) -> Result<Precision, String> {
    match p {
        "exact" => Ok(Precision::Exact),
        "fast" => Ok(Precision::Fast),
        _ => Err(format!("precision: exact or fast, got {p}")),
    }
}

fn entry_ok(e: &str) -> Result<(), String> {
    match e {
        "value" | "gradient" | "full" => Ok(()),
        _ => Err(format!("entry: value, gradient or full, got {e}")),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let r = match args.first().map(String::as_str) {
        Some("eval") => cmd_eval(&args[1..]),
        Some("region") => cmd_region(&args[1..]),
        Some("bench") => cmd_bench(&args[1..]),
        _ => Err("usage: sph-integrals-reference eval|region|bench ...".into()),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sph-integrals-reference: {e}");
            ExitCode::from(2)
        }
    }
}
