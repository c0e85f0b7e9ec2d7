"""forcegen.LWPR from Python, on the data sets of the Rust benchmark
(`cargo bench -p forcegen-regress --bench lwpr`): 500 noisy samples of the cross function
(σ = 0.1) in 2-D and through 5 redundant inputs, 20 shuffled epochs from an empty model
(10 000 updates), one more pass over the rows with ``partial_fit`` on a trained model,
and ``predict`` on the 41 × 41 grid. The data are drawn with numpy's generator, so they
are not the Rust benchmark's samples, only the same distribution. Medians and ranges of
wall-clock time over the repetitions, as rates.

    python python/benches/bench_lwpr.py [--reps 9]

Needs a release build of the package (``pip install ./python``).
"""

import argparse
import statistics
import time

import numpy as np

import forcegen

N = 500
EPOCHS = 20


def cross(a, b):
    return np.maximum.reduce(
        [np.exp(-10 * a * a), np.exp(-50 * b * b), 1.25 * np.exp(-5 * (a * a + b * b))]
    )


def mix(a, b, dim):
    return np.column_stack([a, b, 0.5 * (a + b), 0.5 * (a - b), 0.8 * a - 0.2 * b])[:, :dim]


def timed(f, reps):
    times = []
    for _ in range(reps):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return times


def rate(times, count):
    m = statistics.median(times)
    return f"{count / m / 1e6:.2f} M/s ({count / max(times) / 1e6:.2f}–{count / min(times) / 1e6:.2f})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=9)
    args = parser.parse_args()
    rng = np.random.default_rng(7)
    print(f"{args.reps} repetitions; rates are medians (range)")
    print("| data set | fit, 20 epochs from empty | partial_fit, trained model | predict, 41 × 41 grid | fields |")
    print("|---|---|---|---|---|")
    for name, dim in [("cross, 2-D", 2), ("cross through 5 redundant inputs", 5)]:
        a, b = rng.uniform(-1, 1, N), rng.uniform(-1, 1, N)
        X = np.ascontiguousarray(mix(a, b, dim))
        y = cross(a, b) + 0.1 * rng.normal(size=N)
        g = np.linspace(-1, 1, 41)
        ga, gb = np.meshgrid(g, g, indexing="ij")
        Q = np.ascontiguousarray(mix(ga.ravel(), gb.ravel(), dim))
        model = forcegen.LWPR(epochs=EPOCHS, seed=1)
        fit = timed(lambda: model.fit(X, y), args.reps)
        trained = forcegen.LWPR(epochs=EPOCHS, seed=1).fit(X, y)
        more = timed(lambda: trained.partial_fit(X, y), args.reps)
        pred = timed(lambda: trained.predict(Q), args.reps)
        print(
            f"| {name} | {rate(fit, N * EPOCHS)} | {rate(more, N)} | {rate(pred, len(Q))} "
            f"| {trained.n_receptive_fields_} |"
        )


if __name__ == "__main__":
    main()
