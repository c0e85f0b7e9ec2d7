//! How LWPR copes with irrelevant inputs: the cross function of the LWPR papers with three
//! extra uniform inputs that the target ignores. The sweep is a measurement, not a check
//! (`cargo test --release -p forcegen-regress --test lwpr_irrelevant -- --ignored --nocapture`);
//! its numbers are in docs/methods.md, section LWPR.

use faer::Mat;
use forcegen_regress::{Dataset, FitOrder, LwprModel, LwprParams, ParamGuard, Predict};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

mod common;
use common::{cross, gauss};

/// `n` uniform points of [−1, 1]^dim, targets `cross(x₁, x₂) + 0.1·N(0, 1)`.
fn sample(n: usize, dim: usize, seed: u64) -> (Mat<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Mat::zeros(n, dim);
    let mut y = Vec::with_capacity(n);
    for i in 0..n {
        for j in 0..dim {
            x[(i, j)] = rng.random_range(-1.0..1.0);
        }
        y.push(cross(x[(i, 0)], x[(i, 1)]) + 0.1 * gauss(&mut rng));
    }
    (x, y)
}

/// nMSE against the noise-free cross on the 41 × 41 grid of [−1, 1]², the other inputs
/// either all 0 (`draws == 0`) or, per grid point, `draws` uniform draws of [−1, 1]
/// (fixed seed), the squared errors pooled over all draws.
fn nmse(model: &LwprModel, dim: usize, draws: usize) -> f64 {
    let grid: Vec<f64> = (0..41).map(|i| -1.0 + i as f64 * 0.05).collect();
    let mut truth = Vec::new();
    for &a in &grid {
        for &b in &grid {
            truth.push(cross(a, b));
        }
    }
    let n = truth.len() as f64;
    let mean = truth.iter().sum::<f64>() / n;
    let var = truth.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / n;
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut q = vec![0.0; dim];
    let (mut se, mut count) = (0.0, 0.0);
    for &a in &grid {
        for &b in &grid {
            q[0] = a;
            q[1] = b;
            for _ in 0..draws.max(1) {
                for v in q.iter_mut().skip(2) {
                    *v = if draws == 0 { 0.0 } else { rng.random_range(-1.0..1.0) };
                }
                se += (model.predict(&q) - cross(a, b)).powi(2);
                count += 1.0;
            }
        }
    }
    se / count / var
}

/// Median over fields of the mean of `D_jj` over the relevant inputs (1, 2) and over the
/// irrelevant ones (3 onwards).
fn median_metrics(model: &LwprModel) -> (f64, f64) {
    let med = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let diags = model.metric_diagonals();
    let rel = diags.iter().map(|d| (d[0] + d[1]) / 2.0).collect();
    let irr = diags.iter().map(|d| d[2..].iter().sum::<f64>() / (d.len() - 2) as f64).collect();
    (med(rel), med(irr))
}

#[derive(Clone, Copy)]
struct Config {
    init_d: f64,
    meta: bool,
    penalty: f64,
    seed: u64,
}

/// Trains on `n` samples and reports after each checkpoint of total updates.
fn run(cfg: Config, dim: usize, n: usize, checkpoints: &[usize]) -> Vec<String> {
    let (x, y) = sample(n, dim, cfg.seed);
    let params =
        LwprParams::default().init_d(cfg.init_d).meta(cfg.meta).penalty(cfg.penalty).check();
    let mut model = LwprModel::new(&params.unwrap(), dim).unwrap();
    let data = Dataset::new(x.as_ref(), &y).unwrap();
    let mut done = 0;
    let mut epoch = 0u64;
    let mut out = Vec::new();
    for &updates in checkpoints {
        while done < updates {
            // One seed, one stream per epoch: every epoch a fresh permutation.
            model.train(&data, 1, FitOrder::Shuffled { seed: 1, stream: epoch }).unwrap();
            epoch += 1;
            done += n;
        }
        let zero = nmse(&model, dim, 0);
        let rand = if dim > 2 { nmse(&model, dim, 4) } else { zero };
        let (rel, irr) = if dim > 2 { median_metrics(&model) } else { (f64::NAN, f64::NAN) };
        out.push(format!(
            "| {} | {} | {} | {:e} | {n} | {epoch} | {done} | {zero:.3} | {rand:.3} | {} | {rel:.1} | {irr:.2} |",
            dim,
            cfg.init_d,
            cfg.meta,
            cfg.penalty,
            model.n_receptive_fields()
        ));
    }
    out
}

#[test]
#[ignore = "measurement sweep, minutes in release mode"]
fn sweep_irrelevant_inputs() {
    let checkpoints = [10_000, 50_000, 200_000];
    let mut jobs = Vec::new();
    for init_d in [25.0, 10.0, 5.0] {
        for meta in [false, true] {
            for n in [500, 2000, 5000, 10_000] {
                for dim in [2, 5] {
                    jobs.push((Config { init_d, meta, penalty: 1e-6, seed: 7 }, dim, n));
                }
            }
        }
    }
    print_table(&jobs, &checkpoints);
}

fn print_table(jobs: &[(Config, usize, usize)], checkpoints: &[usize]) {
    let rows: Vec<Vec<String>> =
        jobs.par_iter().map(|&(cfg, dim, n)| run(cfg, dim, n, checkpoints)).collect();
    println!(
        "| dim | init_d | meta | penalty | n | epochs | updates | nMSE x3..=0 | nMSE x3.. random | fields | median D rel | median D irr |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows.iter().flatten() {
        println!("{r}");
    }
}

#[test]
#[ignore = "measurement sweep, a minute in release mode"]
fn sweep_penalty() {
    let mut jobs = Vec::new();
    for penalty in [1e-6, 1e-4, 1e-3, 1e-2] {
        for (init_d, meta) in [(25.0, false), (10.0, true)] {
            for dim in [2, 5] {
                jobs.push((Config { init_d, meta, penalty, seed: 7 }, dim, 2000));
            }
        }
    }
    print_table(&jobs, &[10_000, 50_000]);
}

#[test]
#[ignore = "measurement sweep"]
fn sweep_wide_meta() {
    let mut jobs = Vec::new();
    for seed in [7, 8, 9] {
        for n in [1000, 2000, 3000] {
            for init_d in [5.0, 7.0] {
                for dim in [2, 5] {
                    jobs.push((Config { init_d, meta: true, penalty: 1e-6, seed }, dim, n));
                }
            }
        }
    }
    print_table(&jobs, &[50_000, 100_000, 200_000]);
}
