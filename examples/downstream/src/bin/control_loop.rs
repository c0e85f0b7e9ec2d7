//! Loads a saved policy and runs it through 10 000 steps of a 1 kHz control loop along a
//! desired motion, as a controller would: one `step` per period with a step state made
//! once, and per step and axis the status that says whether to trust the force (far from
//! the demonstrated data, clamped, or without support).
//!
//! Usage: `control_loop POLICY.fgp DESIRED.csv`. Prints the median cost of one step
//! (timed in batches of ten steps), which the README quotes for debug and release builds.

use std::time::Instant;

use forcegen::prelude::*;

const STEPS: usize = 10_000;
const BATCH: usize = 10;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, policy_path, desired_path] = args.as_slice() else {
        return Err("usage: control_loop POLICY.fgp DESIRED.csv".into());
    };
    let policy = TaskPolicy::load(policy_path.as_ref())?;
    let desired = read_trajectory(desired_path.as_ref(), &ReadOptions::default())?;
    // Column of each policy axis in the desired trajectory.
    let map = policy.check_desired(&desired)?;
    let axes = policy.axes().len();

    let mut state = policy.step_state();
    let (mut x, mut v, mut a) = (vec![0.0; axes], vec![0.0; axes], vec![0.0; axes]);
    let mut untrusted = vec![0usize; axes];
    let mut peak = vec![0.0f64; axes];
    let mut batch_ns = Vec::with_capacity(STEPS / BATCH);

    let mut k = 0;
    while k < STEPS {
        let start = Instant::now();
        for _ in 0..BATCH {
            // The desired state at this period, replayed from the start when it ends.
            let sample = k % desired.len();
            for (i, &col) in map.iter().enumerate() {
                x[i] = desired.position(col)[sample];
                v[i] = desired.velocity(col)[sample];
                a[i] = desired.acceleration(col)[sample];
            }
            let out = policy.step(&x, &v, &a, &mut state)?;
            for (i, o) in out.iter().enumerate() {
                if !o.force.is_finite() {
                    return Err(format!("step {k}: non-finite force on axis {i}").into());
                }
                // A controller would hold, scale down or hand over here.
                untrusted[i] += usize::from(!o.status.trusted());
                peak[i] = peak[i].max(o.force.abs());
            }
            k += 1;
        }
        batch_ns.push(start.elapsed().as_nanos());
    }

    batch_ns.sort_unstable();
    let median_us = batch_ns[batch_ns.len() / 2] as f64 / BATCH as f64 / 1e3;
    println!("steps: {STEPS}");
    println!("method: {:?}, axes: {}", policy.method(), policy.axes().join(", "));
    for (i, name) in policy.axes().iter().enumerate() {
        println!(
            "axis {name}: not inside the data {} of {STEPS} steps, peak |f| {:.3} N",
            untrusted[i], peak[i]
        );
    }
    println!("median step: {median_us:.3} us");
    Ok(())
}
