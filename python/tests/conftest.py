"""Shared fixtures: the fixture cases, and the Rust reference binary.

The reference binary (``python/reference``, its own crate in the python/ cargo workspace) calls
the ``integrals`` crate's entry points directly; the tests compare the package's results with
its output, bit for bit. It is built on demand (``cargo build --release``) unless
``SPH_INTEGRALS_REFERENCE`` names a built one.
"""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

HERE = pathlib.Path(__file__).resolve().parent
PYTHON_DIR = HERE.parent
DATA = HERE / "data"


def load_cases():
    """The fixture cases (a copy of tests/data/cases.jsonl): tris (N, 3, 2), x (N, 2), h (N,)."""
    rows = [json.loads(line) for line in open(DATA / "cases.jsonl")]
    tris = np.array([r["tri"] for r in rows], dtype=np.float64)
    x = np.array([r["x"] for r in rows], dtype=np.float64)
    h = np.array([r["h"] for r in rows], dtype=np.float64)
    cats = [r["category"] for r in rows]
    return tris, x, h, cats


@pytest.fixture(scope="session")
def cases():
    return load_cases()


class Reference:
    """Runs ``sph-integrals-reference``; floats cross as shortest round-trip decimal text."""

    def __init__(self, exe):
        self.exe = exe

    def eval(self, kernel, precision, entry, tris, x, h, mode="batch"):
        """One row per pair: a float64 vector, or the library's error message (str)."""
        n = len(tris)
        h = np.broadcast_to(np.asarray(h, dtype=np.float64), (n,))
        lines = []
        for t, p, hh in zip(tris, x, h):
            nums = [p[0], p[1], hh, *t.reshape(6)]
            lines.append(" ".join(repr(float(v)) for v in nums))
        out = subprocess.run(
            [self.exe, "eval", kernel, precision, entry, mode],
            input="\n".join(lines) + ("\n" if lines else ""),
            capture_output=True,
            text=True,
            check=True,
        ).stdout.splitlines()
        assert len(out) == n
        return [
            line[len("error "):] if line.startswith("error ") else np.array([float(v) for v in line.split()])
            for line in out
        ]

    def region(self, kernel, precision, vertices, triangles, x, h, which):
        lines = [f"{float(x[0])!r} {float(x[1])!r} {float(h)!r}", str(len(vertices))]
        lines += [f"{float(a)!r} {float(b)!r}" for a, b in vertices]
        lines += [str(len(triangles))] + [" ".join(str(int(i)) for i in t) for t in triangles]
        lines += [str(len(which))] + [str(int(i)) for i in which]
        out = subprocess.run(
            [self.exe, "region", kernel, precision],
            input="\n".join(lines) + "\n",
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        if out.startswith("error "):
            return out[len("error "):]
        return np.array([float(v) for v in out.split()])


def reference_exe():
    exe = os.environ.get("SPH_INTEGRALS_REFERENCE")
    if exe:
        return exe
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "-p", "sph-integrals-reference"],
        cwd=PYTHON_DIR,
        check=True,
    )
    return str(PYTHON_DIR / "target" / "release" / "sph-integrals-reference")


@pytest.fixture(scope="session")
def reference():
    return Reference(reference_exe())
