"""forcegen.dtw against dtaidistance's C implementation, in-process on the same arrays.

Two seeded random walks of 5000 samples × 6 channels; full DTW and a Sakoe–Chiba band of
half-width 500 (dtaidistance's ``window=501``: it admits |i - j| < window). The two
libraries run interleaved, one call each per repetition, so a change in the machine's
load hits both; the medians and ranges of wall-clock time are printed, with the speed-up
of the medians. Both compute the same distance (checked before timing).

    python python/benches/bench_dtw.py [--reps 7] [--n 5000] [--channels 6]

Needs a release build of the package (``pip install ./python``) and dtaidistance
(``pip install dtaidistance``).
"""

import argparse
import statistics
import time

import numpy as np
from dtaidistance import dtw_ndim

import forcegen


def timed(f):
    start = time.perf_counter()
    value = f()
    return time.perf_counter() - start, value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=7)
    parser.add_argument("--n", type=int, default=5000)
    parser.add_argument("--channels", type=int, default=6)
    parser.add_argument("--band", type=int, default=500)
    args = parser.parse_args()
    rng = np.random.default_rng(2015)
    a = np.cumsum(rng.normal(size=(args.n, args.channels)), axis=0)
    b = np.cumsum(rng.normal(size=(args.n, args.channels)), axis=0)
    cases = [
        ("full", lambda: forcegen.dtw(a, b), lambda: dtw_ndim.distance(a, b, use_c=True)),
        (
            f"band {args.band}",
            lambda: forcegen.dtw(a, b, band=args.band),
            lambda: dtw_ndim.distance(a, b, window=args.band + 1, use_c=True),
        ),
    ]
    print(f"{args.n} x {args.n} x {args.channels}, {args.reps} interleaved repetitions")
    print("| case | forcegen.dtw median (range) | dtaidistance median (range) | speed-up |")
    print("|---|---|---|---|")
    for name, ours, theirs in cases:
        d_ours, d_theirs = ours(), theirs()
        assert abs(d_ours - d_theirs) <= 1e-9 * abs(d_theirs), (name, d_ours, d_theirs)
        t_ours, t_theirs = [], []
        for _ in range(args.reps):
            t_ours.append(timed(ours)[0])
            t_theirs.append(timed(theirs)[0])
        mo, mt = statistics.median(t_ours), statistics.median(t_theirs)
        print(
            f"| {name} | {mo * 1e3:.1f} ms ({min(t_ours) * 1e3:.1f}–{max(t_ours) * 1e3:.1f}) "
            f"| {mt * 1e3:.1f} ms ({min(t_theirs) * 1e3:.1f}–{max(t_theirs) * 1e3:.1f}) "
            f"| {mt / mo:.2f}× |"
        )


if __name__ == "__main__":
    main()
