"""Python `Kernel.integrate` against the Rust batch entry point on the same pairs.

    python python/bench.py [--pairs 1000000] [--repeat 5] [--kernel wendland4]
                           [--precision exact fast] [--entry full]

Draws the pairs (fixed seed: particles in [-5, 5]², h in [0.5, 2], each vertex within 1.2 h
of its particle in each coordinate: triangles inside, across and outside the support), writes
them as raw float64 for the Rust side, `sph-integrals-reference bench` (python/reference: one
`integrate_many` call over all pairs, the pairs already in memory), and times the package's
`integrate` over the same NumPy arrays (validation, copying into pairs, the batch entry point
block by block, the result arrays: everything a caller waits for), both into new arrays and
with `out=` arrays reused from call to call (as the Rust loop reuses its output vector).
Prints the median over the repeats of each, per pair, and the ratios. The reference binary is built if missing
(`cargo build --release -p sph-integrals-reference` in python/).
"""

import argparse
import os
import pathlib
import subprocess
import tempfile
import time

import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
# The installed package, not the source folder sph_integrals/ beside this script.
sys.path = [p for p in sys.path if pathlib.Path(p or ".").resolve() != HERE]
import sph_integrals as si  # noqa: E402


def pairs(n, seed=7):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-5, 5, (n, 2))
    h = rng.uniform(0.5, 2.0, n)
    tris = x[:, None, :] + h[:, None, None] * rng.uniform(-1.2, 1.2, (n, 3, 2))
    return tris, x, h


def reference_exe():
    exe = os.environ.get("SPH_INTEGRALS_REFERENCE")
    if exe:
        return exe
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "sph-integrals-reference"], cwd=HERE, check=True)
    return str(HERE / "target" / "release" / "sph-integrals-reference")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pairs", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--kernel", default="wendland4")
    ap.add_argument("--precision", nargs="+", default=["exact", "fast"], choices=["exact", "fast"])
    ap.add_argument("--entry", default="full", choices=["value", "gradient", "full"])
    args = ap.parse_args()

    tris, x, h = pairs(args.pairs)
    k = si.Kernel(args.kernel)
    method = {"value": k.value, "gradient": k.value_and_gradient, "full": k.integrate}[args.entry]
    exe = reference_exe()
    raw = np.column_stack([x, h, tris.reshape(-1, 6)]).astype("<f8")
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "pairs.f64")
        raw.tofile(path)
        print(f"{args.pairs} pairs, kernel {args.kernel}, entry {args.entry}, median of {args.repeat}")
        print(
            f"{'precision':<10} {'Rust ns/pair':>13} {'Python ns/pair':>15} {'Python/Rust':>12}"
            f" {'out= ns/pair':>13} {'out=/Rust':>10}"
        )
        for precision in args.precision:
            out = subprocess.run(
                [exe, "bench", args.kernel, precision, args.entry, path, str(args.repeat)],
                capture_output=True, text=True, check=True,
            ).stdout
            fields = dict(f.split("=") for f in out.split())
            rust = float(fields["ns_per_pair"])
            method(tris[:1000], x[:1000], h[:1000], precision=precision)  # warm up

            def timed(**kw):
                times = []
                for _ in range(args.repeat):
                    t = time.perf_counter()
                    method(tris, x, h, precision=precision, **kw)
                    times.append(time.perf_counter() - t)
                return float(np.median(times)) / args.pairs * 1e9

            py = timed()
            out = method(tris, x, h, precision=precision)
            py_out = timed(out=out)
            print(
                f"{precision:<10} {rust:>13.1f} {py:>15.1f} {py / rust:>12.3f}"
                f" {py_out:>13.1f} {py_out / rust:>10.3f}"
            )


if __name__ == "__main__":
    main()
