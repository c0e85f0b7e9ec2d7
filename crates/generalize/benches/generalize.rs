//! Fit time of every method on three fixture-sized demonstrations, and `predict` /
//! `predict_tracked` per query per axis along an 8400-sample trajectory (the goal for
//! GWDL and DLWR: under 1 µs per query per axis tracked), and `TaskPolicy::step` per
//! step, every axis at once, limits and statuses included (divide by the axis count for
//! the per-axis cost). And `tune` (leave-one-demonstration-out validation) on the
//! fixtures.
//!
//! Uses `fixtures/demo{1,2,3}.csv` aligned onto demonstration 3 when they exist;
//! otherwise three synthetic plunge-and-stroke demonstrations on one 8400-point timeline
//! (the shape alignment onto the 8400-sample reference gives).
#![allow(missing_docs)]

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use forcegen_generalize::{
    Cursor, LWPR_INIT_D_GRID, LWR_BANDWIDTH_GRID, Limits, Method, PolicyParams, TrainingSet,
    TuneGrid, tune,
};
use motion::{Demonstration, Trajectory};

/// The three fixture demonstrations as recorded, when they exist.
fn raw_fixtures() -> Option<Vec<Demonstration>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let files: Vec<_> = (1..=3).map(|k| root.join(format!("demo{k}.csv"))).collect();
    files.iter().all(|f| f.exists()).then(|| {
        files.iter().map(|f| motion::read_demonstration(f, &Default::default()).unwrap()).collect()
    })
}

fn demonstrations() -> (Vec<Demonstration>, &'static str) {
    if let Some(raw) = raw_fixtures() {
        let aligned =
            align::align_demonstrations(&raw, align::Reference::Index(2), &Default::default())
                .unwrap();
        return (aligned.demonstrations, "fixtures");
    }
    let demos = [0usize, 1, 2]
        .iter()
        .map(|&k| {
            let traj =
                common::plunge_and_stroke(8400, 0.010 + 0.001 * k as f64, 0.05 + 0.004 * k as f64);
            let f = common::medium_force(&traj);
            Demonstration::new(traj, f).unwrap()
        })
        .collect();
    (demos, "synthetic")
}

fn desired(reference: &Demonstration) -> Trajectory {
    // Test case 1's shape: the normal motion scaled by 0.8.
    let (axes, t, mut x, _, _) = reference.trajectory().clone().into_parts();
    for v in &mut x[0] {
        *v *= 0.8;
    }
    Trajectory::from_positions(axes, t, x, &Default::default()).unwrap()
}

fn benches(c: &mut Criterion) {
    let (demos, source) = demonstrations();
    let set = TrainingSet::new(&demos, &Default::default()).unwrap();
    let mut g = c.benchmark_group(format!("fit/{source}"));
    g.sample_size(10);
    for method in Method::ALL {
        g.bench_function(method.name(), |b| {
            b.iter(|| PolicyParams::new(method).check().unwrap().fit_set(black_box(&set)).unwrap())
        });
    }
    g.finish();

    let d = desired(&demos[demos.len() - 1]);
    let mut g = c.benchmark_group(format!("predict_per_query/{source}"));
    for method in Method::ALL {
        let policy = PolicyParams::new(method).check().unwrap().fit_set(&set).unwrap();
        for axis in 0..policy.axes().len() {
            let s = policy.layout().inputs(axis, &d).unwrap();
            let ax = policy.axis(axis).unwrap();
            g.throughput(Throughput::Elements(s.rows as u64));
            let name = &policy.axes()[axis];
            g.bench_function(format!("{method}/{name}/predict"), |b| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for r in 0..s.rows {
                        acc += ax.predict_unchecked(black_box(s.row(r)));
                    }
                    acc
                })
            });
            g.bench_function(format!("{method}/{name}/predict_tracked"), |b| {
                b.iter(|| {
                    let mut cursor = Cursor::default();
                    let mut acc = 0.0;
                    for r in 0..s.rows {
                        acc += ax.predict_tracked_unchecked(black_box(s.row(r)), &mut cursor);
                    }
                    acc
                })
            });
        }
    }
    g.finish();

    let mut g = c.benchmark_group(format!("step/{source}"));
    g.throughput(Throughput::Elements(d.len() as u64));
    for method in Method::ALL {
        let policy = PolicyParams::new(method).check().unwrap().fit_set(&set).unwrap();
        let na = policy.axes().len();
        let states: Vec<[Vec<f64>; 3]> = (0..d.len())
            .map(|k| {
                [
                    (0..na).map(|i| d.position(i)[k]).collect(),
                    (0..na).map(|i| d.velocity(i)[k]).collect(),
                    (0..na).map(|i| d.acceleration(i)[k]).collect(),
                ]
            })
            .collect();
        g.bench_function(method.name(), |b| {
            b.iter(|| {
                let mut state = policy.step_state();
                let mut acc = 0.0;
                for [x, v, a] in &states {
                    let out = policy.step(black_box(x), v, a, &mut state).unwrap();
                    acc += out[0].force + f64::from(out[1].status.bits());
                }
                acc
            })
        });
    }
    g.finish();

    // Leave-one-demonstration-out validation on the fixtures as `forcegen tune` runs it:
    // every fold aligns the two demonstrations it keeps, then fits and scores every
    // candidate. LWPR's init_d values at the default epochs and cutoff (4 candidates) and
    // LWR's bandwidths at 30 fields (5 candidates): 12 and 15 fits. (The whole documented
    // LWPR grid, 24 candidates, is 72 LWPR trainings per iteration: minutes, not a
    // benchmark.)
    if let Some(raw) = raw_fixtures() {
        let mut g = c.benchmark_group("tune/fixtures");
        g.sample_size(10);
        let lwr_bandwidths = TuneGrid {
            bandwidth: LWR_BANDWIDTH_GRID.to_vec(),
            ..TuneGrid::default_for(Method::Gwdl)
        };
        let lwpr_init_d =
            TuneGrid { init_d: LWPR_INIT_D_GRID.to_vec(), ..TuneGrid::default_for(Method::Gwdl) };
        for (name, method, grid) in [
            ("lwpr_init_d", Method::Lwpr, lwpr_init_d),
            ("lwr_bandwidths", Method::Lwr, lwr_bandwidths),
        ] {
            let params = PolicyParams::new(method).check().unwrap();
            g.bench_function(name, |b| {
                b.iter(|| tune(&params, &raw, &grid, Limits::default()).unwrap().best)
            });
        }
        g.finish();
    }
}

criterion_group!(generalize_benches, benches);
criterion_main!(generalize_benches);
