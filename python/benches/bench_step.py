"""Policy.step and Policy.step_into from Python: the README's 2-axis GWDL policy on the
fixtures (``fit_policy(demos, "gwdl", reference=2)``), stepped along the desired motion of
the Rust benchmark ``step/fixtures`` (``cargo bench -p forcegen-generalize --bench
generalize -- step/fixtures``): demonstration 3 aligned onto itself with its normal
positions scaled by 0.8 and the derivatives recomputed. Every repetition runs the whole
motion (one call per sample, 8400 samples on the fixtures) from a reset step state and
times it with ``time.perf_counter_ns``, the variants interleaved; the median and range
over the repetitions are printed per call. The inputs are prepared before timing (one row per sample), as a
control loop would read its state into arrays it owns.

    python python/benches/bench_step.py [--reps 31]

Needs a release build of the package (``pip install ./python``).
"""

import argparse
import pathlib
import statistics
import time

import numpy as np

import forcegen

ROOT = pathlib.Path(__file__).resolve().parents[2]


def motion(policy):
    """The Rust benchmark's desired motion, as per-sample 1-D arrays (x, v, a)."""
    ref = forcegen.read_demonstration(ROOT / "fixtures" / "demo3.csv")
    x = ref.x.copy()
    x[:, 0] *= 0.8
    desired = forcegen.Trajectory(ref.t, x, axes=ref.axes)
    assert desired.axes == policy.axes
    rows = lambda m: [np.ascontiguousarray(r) for r in m]  # noqa: E731
    return rows(desired.x), rows(desired.v), rows(desired.a)


def per_call(reps, n, loop):
    times = []
    for _ in range(reps):
        start = time.perf_counter_ns()
        loop()
        times.append((time.perf_counter_ns() - start) / n / 1e3)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=31)
    args = parser.parse_args()
    demos = [forcegen.read_demonstration(ROOT / "fixtures" / f"demo{k}.csv") for k in (1, 2, 3)]
    policy = forcegen.fit_policy(demos, "gwdl", reference=2)
    xs, vs, as_ = motion(policy)
    n = len(xs)
    force = np.zeros(len(policy.axes))
    status = np.zeros(len(policy.axes), dtype=np.uint8)
    step, step_into = policy.step, policy.step_into

    def loop_step():
        policy.reset()
        for k in range(n):
            step(xs[k], vs[k], as_[k])

    def loop_step_into():
        policy.reset()
        for k in range(n):
            step_into(xs[k], vs[k], as_[k], force, status)

    def loop_step_into_forces():
        policy.reset()
        for k in range(n):
            step_into(xs[k], vs[k], as_[k], force)

    def loop_empty():
        for k in range(n):
            (xs[k], vs[k], as_[k], force, status)

    # The two give the same forces and statuses (checked before timing).
    policy.reset()
    want = [step(xs[k], vs[k], as_[k]) for k in range(n)]
    policy.reset()
    for k in range(n):
        step_into(xs[k], vs[k], as_[k], force, status)
        assert np.array_equal(force, want[k].force) and np.array_equal(status, want[k].status)
    loops = [
        ("`policy.step(x, v, a)`", loop_step),
        ("`policy.step_into(x, v, a, force, status)`", loop_step_into),
        ("`policy.step_into(x, v, a, force)` (no per-axis statuses)", loop_step_into_forces),
        ("the loop alone (indexing, no call)", loop_empty),
    ]
    # The variants run interleaved, one motion each per repetition, so a change in the
    # machine's load hits all of them.
    times: "list[list[float]]" = [[] for _ in loops]
    for _ in range(args.reps):
        for t, (_, loop) in zip(times, loops):
            t.extend(per_call(1, n, loop))
    print(f"{n} steps per repetition, {args.reps} repetitions; µs per call, median (range)")
    print("| call | µs per step |")
    print("|---|---|")
    for t, (name, _) in zip(times, loops):
        print(f"| {name} | {statistics.median(t):.3f} ({min(t):.3f}–{max(t):.3f}) |")

if __name__ == "__main__":
    main()
