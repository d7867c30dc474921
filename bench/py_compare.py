#!/usr/bin/env python3
"""gyronoise's Python package against allantools, in one Python process.

    python bench/py_compare.py               # both rows, 3 repetitions of gyronoise
    python bench/py_compare.py --n-oadev 1e6 --n-mtot 2e3   # smaller

Row 1: oadev(y, taus="octave") on 1e7 samples (target: gyronoise >= 20x faster).
Row 2: mtotdev(y, taus="octave") on 1e4 samples (target: >= 1000x).

Both libraries get the same array (seeded white noise, used as phase: allantools'
default data_type); times are wall-clock of the call alone (best of the repetitions for
gyronoise, one run of allantools, which takes minutes on row 2; the CPU time of the
process is printed beside, gyronoise's summed over its threads), and the results are
checked to agree to 1e-10. Needs numpy, allantools and gyronoise installed (see
bench/README.md). Prints the machine load before and after: a loaded machine slows
both sides, the ratio less.
"""

import argparse
import os
import time

import numpy as np


def best(f, reps):
    """(wall s, CPU s of this process, result) of the fastest of `reps` calls."""
    t = []
    for _ in range(reps):
        t0, c0 = time.perf_counter(), time.process_time()
        r = f()
        t.append((time.perf_counter() - t0, time.process_time() - c0))
    w, c = min(t)
    return w, c, r


def row(name, fn, n, reps, seed):
    import allantools
    import gyronoise

    y = np.random.default_rng(seed).standard_normal(int(n))
    g_t, g_c, g = best(lambda: getattr(gyronoise, fn)(y, taus="octave"), reps)
    a_t, a_c, a = best(lambda: getattr(allantools, fn)(y, taus="octave"), 1)
    for u, v in zip(g, a):
        np.testing.assert_allclose(u, v, rtol=1e-10)
    print(
        f"{name:<28} {a_t:>12.3f} {g_t:>12.4f} {a_t / g_t:>9.1f}x"
        f"   CPU s {a_c:.3f} vs {g_c:.4f} ({a_c / g_c:.1f}x)   {len(g[0])} taus, agree to 1e-10"
    )
    return a_t / g_t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-oadev", type=float, default=1e7)
    ap.add_argument("--n-mtot", type=float, default=1e4)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--skip-mtot", action="store_true")
    a = ap.parse_args()
    import allantools
    import gyronoise

    print(f"load average before: {os.getloadavg()}  cores: {os.cpu_count()}")
    print(f"gyronoise {gyronoise.__version__}, allantools {allantools.__version__}, numpy {np.__version__}")
    print(f"{'call (wall-clock)':<28} {'allantools s':>12} {'gyronoise s':>12} {'ratio':>10}")
    r1 = row(f"oadev octave N={a.n_oadev:.0e}", "oadev", a.n_oadev, a.reps, 1)
    r2 = None
    if not a.skip_mtot:
        r2 = row(f"mtotdev octave N={a.n_mtot:.0e}", "mtotdev", a.n_mtot, a.reps, 2)
    print(f"load average after: {os.getloadavg()}")
    print(f"targets: oadev >= 20x: {'met' if r1 >= 20 else 'NOT met'}", end="")
    if r2 is not None:
        print(f"; mtotdev >= 1000x: {'met' if r2 >= 1000 else 'NOT met'}")
    else:
        print()


if __name__ == "__main__":
    main()
