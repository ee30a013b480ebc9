"""Where the fast path's f64 closed form loses its digits (issue 16), for one chord of wendland4.

The chord sum S = d * sum_k c_k dI_{k-2} (M0's polynomial part, integrals/src/fast/one_zone.rs),
with dI_m = int_a^b rho^m ds by the recurrence dI_m = (b rho_b^m - a rho_a^m + m d^2 dI_{m-2})/(m+1)
(dI_0 = b - a, dI_{-1} = ln((b + rho_b)/(a + rho_a))), is evaluated on random chords of the unit
circle (f64 inputs d, a, b) in several arithmetics and compared with a 200-bit quadrature of
the same f64 inputs. Needs mpmath (pip install mpmath); about a minute.

Result (198 chords; max abs error of S; the log is in the recurrence's arithmetic):
  f64 recurrence, f64 dot (today's Fast)               8.7e-15
  f64 recurrence, exact dot (math.fsum)                9.1e-15  -> the dot is not the problem
  106-bit recurrence, 106-bit dot                      3.6e-16  -> the inputs are not the problem
  106-bit recurrence, f64 rho                          1.6e-15  -> rho wants its low part
  106-bit recurrence, f64 d^2                          5.8e-16  -> d^2 may stay f64
  (the next three with f64 d^2)
  106-bit recurrence rounded to f64 before the dot     6.5e-15  -> the dot needs the low parts
  106-bit recurrence, plain dot of hi + dot of lo      4.1e-15
  106-bit recurrence, Dot2 (compensated) with lo       5.8e-16  -> the design
The default precision's bound is 2e-15 for V over a whole triangle (two or three chords).
"""
import math
import random

import mpmath as mp

mp.mp.prec = 200


def poly_mul(a, b):
    r = [mp.mpf(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            r[i + j] += x * y
    return r


# Wendland C4 in 2D: w(q) = (9/pi) (1 - q)^6 (35/3 q^2 + 6 q + 1); F(rho) = sum_k c_k rho^k.
p = [mp.mpf(1)]
for _ in range(6):
    p = poly_mul(p, [mp.mpf(1), mp.mpf(-1)])
p = poly_mul(p, [mp.mpf(1), mp.mpf(6), mp.mpf(35) / 3])
w = [x * 9 / mp.pi for x in p]
c = [mp.mpf(0)] * (len(w) + 2)
for k, x in enumerate(w):
    c[k + 2] = x / (k + 2)
assert abs(2 * mp.pi * sum(c) - 1) < mp.mpf(10) ** -50
cf = [float(x) for x in c]
K = range(2, len(cf))


def exact(d, a, b):
    d, a, b = mp.mpf(d), mp.mpf(a), mp.mpf(b)
    return float(d * sum(c[k] * mp.quad(lambda s: (d * d + s * s) ** (mp.mpf(k - 2) / 2), [a, b]) for k in K))


def recurrence(d, a, b, rho, d2):
    ra, rb = rho(d, a), rho(d, b)
    dI = {0: b - a, -1: (mp.log if isinstance(ra, mp.mpf) else math.log)((b + rb) / (a + ra))}
    for m in range(1, len(cf) - 1):
        dI[m] = (b * rb**m - a * ra**m + m * d2 * dI[m - 2]) / (m + 1)
    return dI


def f64(d, a, b, dot=sum):
    dI = recurrence(d, a, b, lambda d, s: math.sqrt(d * d + s * s), d * d)
    return d * dot(cf[k] * dI[k - 2] for k in K)


def wide(d, a, b, rho_f64=False, d2_f64=False, dot="wide"):
    with mp.workprec(106):
        D, A, B = mp.mpf(d), mp.mpf(a), mp.mpf(b)
        rho = (lambda d, s: mp.mpf(math.sqrt(float(d) ** 2 + float(s) ** 2))) if rho_f64 else (lambda d, s: mp.sqrt(d * d + s * s))
        dI = recurrence(D, A, B, rho, mp.mpf(d * d) if d2_f64 else D * D)
        if dot == "wide":
            return float(D * sum(mp.mpf(cf[k]) * dI[k - 2] for k in K))
        hi = {m: float(v) for m, v in dI.items()}
        lo = {m: float(dI[m] - mp.mpf(hi[m])) for m in dI}
    if dot == "hi":
        return d * sum(cf[k] * hi[k - 2] for k in K)
    if dot == "plain":
        return d * (sum(cf[k] * hi[k - 2] for k in K) + sum(cf[k] * lo[k - 2] for k in K))
    # Dot2 (Ogita, Rump, Oishi 2005): two_sum of the products, their exact errors, the low parts.
    s, e = 0.0, 0.0
    for k in K:
        prod = cf[k] * hi[k - 2]
        prod_err = float(mp.mpf(cf[k]) * mp.mpf(hi[k - 2]) - mp.mpf(prod))
        t = s + prod
        bb = t - s
        e += (s - (t - bb)) + (prod - bb) + prod_err + cf[k] * lo[k - 2]
        s = t
    return d * (s + e)


variants = {
    "f64 recurrence, f64 dot (today's Fast)": lambda d, a, b: f64(d, a, b),
    "f64 recurrence, exact dot (math.fsum)": lambda d, a, b: f64(d, a, b, dot=math.fsum),
    "106-bit recurrence, 106-bit dot": lambda d, a, b: wide(d, a, b),
    "106-bit recurrence, f64 rho": lambda d, a, b: wide(d, a, b, rho_f64=True),
    "106-bit recurrence, f64 d^2": lambda d, a, b: wide(d, a, b, d2_f64=True),
    "106-bit recurrence rounded to f64 before the dot": lambda d, a, b: wide(d, a, b, d2_f64=True, dot="hi"),
    "106-bit recurrence, plain dot of hi + dot of lo": lambda d, a, b: wide(d, a, b, d2_f64=True, dot="plain"),
    "106-bit recurrence, Dot2 (compensated) with lo": lambda d, a, b: wide(d, a, b, d2_f64=True, dot="dot2"),
}
random.seed(1)
errors = {name: [] for name in variants}
for _ in range(300):
    d = random.uniform(-1, 1)
    t = math.sqrt(1 - d * d)
    s0 = random.uniform(-1.5, 1.5)
    s1 = s0 + random.uniform(0, 2)
    a, b = max(-t, min(t, s0)), max(-t, min(t, s1))
    if b <= a:
        continue
    ref = exact(d, a, b)
    for name, f in variants.items():
        errors[name].append(abs(f(d, a, b) - ref))
for name, e in errors.items():
    e.sort()
    print(f"{name:52s} median {e[len(e) // 2]:.1e}  90% {e[int(0.9 * len(e))]:.1e}  max {e[-1]:.1e}  ({len(e)} chords)")
