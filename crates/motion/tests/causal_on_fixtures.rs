//! The causal derivative estimate a control loop can compute, against the centred one
//! training uses, on the committed fixtures. `cargo test -p forcegen-motion --test
//! causal_on_fixtures -- --nocapture` prints the figures docs/methods.md quotes.

use std::path::Path;

use forcegen_motion::{CausalDerivatives, ReadOptions, SavitzkyGolay, read_demonstration};

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x * x;
        n += 1;
    }
    (s / n as f64).sqrt()
}

#[test]
fn causal_estimate_follows_the_centred_one_on_the_fixtures() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    // The centred estimate: the default read (51 ms, order 3, positions recomputed).
    let opts = ReadOptions::default();
    for causal_filter in [SavitzkyGolay { window: 0.051, order: 2 }, SavitzkyGolay::default()] {
        for name in ["demo1.csv", "demo2.csv", "demo3.csv"] {
            let demo = read_demonstration(&root.join(name), &opts).unwrap();
            let traj = demo.trajectory();
            let axes = traj.axes().len();
            let mut est = CausalDerivatives::new(axes, traj.dt(), &causal_filter).unwrap();
            let (mut v, mut a) = (vec![0.0; axes], vec![0.0; axes]);
            let mut causal_v = vec![Vec::new(); axes];
            let mut causal_a = vec![Vec::new(); axes];
            for k in 0..traj.len() {
                let x: Vec<f64> = (0..axes).map(|i| traj.position(i)[k]).collect();
                est.update(&x, &mut v, &mut a).unwrap();
                for i in 0..axes {
                    causal_v[i].push(v[i]);
                    causal_a[i].push(a[i]);
                }
            }
            // Compared once the window is full.
            let w = est.window();
            for i in 0..axes {
                let cv = &traj.velocity(i)[w..];
                let ca = &traj.acceleration(i)[w..];
                let dv = rms(causal_v[i][w..].iter().zip(cv).map(|(c, r)| c - r));
                let da = rms(causal_a[i][w..].iter().zip(ca).map(|(c, r)| c - r));
                let (sv, sa) = (rms(cv.iter().copied()), rms(ca.iter().copied()));
                println!(
                    "{name} axis {} causal order {}: velocity RMS difference {dv:.3e} m/s ({:.1} % of RMS {sv:.3e}), acceleration {da:.3e} m/s² ({:.1} % of RMS {sa:.3e})",
                    traj.axes()[i],
                    causal_filter.order,
                    100.0 * dv / sv,
                    100.0 * da / sa
                );
                // The causal velocity is a usable estimate of the centred one; a bound
                // that a wrong window end or sign would break.
                assert!(dv < 0.5 * sv, "{name} axis {i}: velocity {dv} vs RMS {sv}");
                assert!(da.is_finite());
            }
        }
    }
}
