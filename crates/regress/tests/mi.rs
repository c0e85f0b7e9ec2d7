//! The KSG mutual-information estimator against closed forms.

use forcegen_regress::{Error, MiParams, mutual_information};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// n samples of a standard bivariate Gaussian with correlation ρ.
fn gaussian(n: usize, rho: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let (a, b) = (normal(&mut rng), normal(&mut rng));
        x.push(a);
        y.push(rho * a + (1.0 - rho * rho).sqrt() * b);
    }
    (x, y)
}

/// x uniform on [−1, 1], y = x² + σ·N(0, 1).
fn parabola(n: usize, sigma: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let x: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let y = x.iter().map(|v| v * v + sigma * normal(&mut rng)).collect();
    (x, y)
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

/// `I(X; Y)` of x ~ U[−1, 1], y = x² + σ·N(0, 1) by quadrature: `h(Y) − ½ ln(2πeσ²)` with
/// `p(y) = ∫₀¹ φ_σ(y − u²) du` (x and −x give the same y).
fn parabola_mi(sigma: f64) -> f64 {
    let phi =
        |z: f64| (-0.5 * z * z / (sigma * sigma)).exp() / (sigma * std::f64::consts::TAU.sqrt());
    let (nu, ny) = (2000, 4000);
    let (y0, y1) = (-8.0 * sigma, 1.0 + 8.0 * sigma);
    let dy = (y1 - y0) / ny as f64;
    let mut h = 0.0;
    for j in 0..=ny {
        let y = y0 + j as f64 * dy;
        // Midpoint rule in u.
        let p: f64 = (0..nu).map(|i| phi(y - ((i as f64 + 0.5) / nu as f64).powi(2))).sum::<f64>()
            / nu as f64;
        let wt = if j == 0 || j == ny { 0.5 } else { 1.0 };
        if p > 0.0 {
            h -= wt * p * p.ln() * dy;
        }
    }
    h - 0.5 * (std::f64::consts::TAU * std::f64::consts::E * sigma * sigma).ln()
}

/// Tolerance on one estimate at n = 5000, k = 3: 0.06 nats. Over 20 seeds the estimate's
/// standard deviation was 0.010 (ρ = 0) to 0.020 (ρ = 0.99) nats and its mean error at most
/// 0.009 (KSG's bias for Gaussians is small, growing with ρ); 0.06 is about three standard
/// deviations of the worst case plus that bias.
const TOL: f64 = 0.06;

#[test]
fn bivariate_gaussians_match_the_closed_form() {
    for (rho, seed) in [(0.0, 1), (0.3, 2), (0.6, 3), (0.9, 4), (-0.9, 5), (0.99, 6)] {
        let truth = -0.5 * (1.0f64 - rho * rho).ln();
        let (x, y) = gaussian(5000, rho, seed);
        let mi = mutual_information(&x, &y, 3).unwrap();
        assert!((mi - truth).abs() < TOL, "ρ = {rho}: {mi} vs {truth}");
    }
}

/// The mean over eight independent samples has a standard deviation below 0.008 nats, so
/// it must be within 0.025 of the truth: the estimator's systematic error is that small.
#[test]
fn the_mean_over_seeds_has_little_bias() {
    for rho in [0.5, 0.9] {
        let truth = -0.5 * (1.0f64 - rho * rho).ln();
        let mean = (10..18)
            .map(|s| {
                let (x, y) = gaussian(5000, rho, s);
                mutual_information(&x, &y, 3).unwrap()
            })
            .sum::<f64>()
            / 8.0;
        assert!((mean - truth).abs() < 0.025, "ρ = {rho}: mean {mean} vs {truth}");
    }
}

/// y = x² + 0.1·N(0, 1): Pearson ≈ 0, mutual information 1.03 nats by quadrature; the
/// estimate must be within [`TOL`] of it, as for the Gaussians (measured: 1.018), where 0
/// would be far outside.
#[test]
fn a_parabola_pearson_misses() {
    let truth = parabola_mi(0.1);
    let (x, y) = parabola(5000, 0.1, 21);
    let r = pearson(&x, &y);
    let mi = mutual_information(&x, &y, 3).unwrap();
    eprintln!("parabola: truth {truth:.4}, KSG {mi:.4}, Pearson {r:.4}");
    assert!(r.abs() < 0.05, "Pearson {r}");
    assert!(truth > 0.9 && truth < 1.5, "quadrature {truth}");
    assert!((mi - truth).abs() < TOL, "{mi} vs {truth}");
}

#[test]
fn independent_series_give_about_zero_and_units_do_not_matter() {
    let mut rng = ChaCha8Rng::seed_from_u64(40);
    let x: Vec<f64> = (0..5000).map(|_| rng.random_range(0.0..1.0)).collect();
    let y: Vec<f64> = (0..5000).map(|_| normal(&mut rng)).collect();
    let mi = mutual_information(&x, &y, 3).unwrap();
    assert!(mi.abs() < 0.03, "{mi}");
    // Rescaling and shifting either series changes nothing but rounding.
    let (a, b) = gaussian(2000, 0.7, 41);
    let a2: Vec<f64> = a.iter().map(|v| 1e-3 * v + 5.0).collect();
    let b2: Vec<f64> = b.iter().map(|v| 250.0 * v - 3.0).collect();
    let (m1, m2) =
        (mutual_information(&a, &b, 3).unwrap(), mutual_information(&a2, &b2, 3).unwrap());
    assert!((m1 - m2).abs() < 1e-3, "{m1} vs {m2}");
}

#[test]
fn repeated_values_constant_series_and_determinism() {
    // Quantized data: many exact ties; the jitter breaks them and the estimate stays close
    // to that of the unquantized data (the quantum is small against the spread).
    let (x, y) = gaussian(5000, 0.8, 50);
    let q = |v: &[f64]| v.iter().map(|a| (a * 100.0).round() / 100.0).collect::<Vec<_>>();
    let (xq, yq) = (q(&x), q(&y));
    let (m, mq) =
        (mutual_information(&x, &y, 3).unwrap(), mutual_information(&xq, &yq, 3).unwrap());
    assert!((m - mq).abs() < 0.03, "{m} vs quantized {mq}");
    // Without jitter, ties at the k-th distance count strictly: every sample has a twin, so
    // ε = 0 for k = 1 and the counts are 0: ψ(1) + ψ(N) − 2ψ(1) = ψ(N) − ψ(1) ≈ ln N.
    let twins: Vec<f64> = (0..200).map(|i| (i / 2) as f64).collect();
    let no_jitter = MiParams::default().k(1).jitter(0.0);
    let m0 = no_jitter.estimate(&twins, &twins).unwrap();
    let expect = forcegen_regress::digamma(200.0) - forcegen_regress::digamma(1.0);
    assert!((m0 - expect).abs() < 1e-12, "{m0} vs {expect}");
    // A constant series carries no information.
    assert_eq!(mutual_information(&[2.0; 50], &x[..50], 3).unwrap(), 0.0);
    // The same input and seed give the same bits; another seed another jitter, nearly the same value.
    let p = MiParams::default();
    assert_eq!(p.estimate(&xq, &yq).unwrap().to_bits(), p.estimate(&xq, &yq).unwrap().to_bits());
    let other = p.seed(7).estimate(&xq, &yq).unwrap();
    assert!((other - mq).abs() < 0.02, "{other} vs {mq}");
}

#[test]
fn bad_input_is_an_error() {
    let x = [1.0, 2.0, 3.0, 4.0, 5.0];
    assert!(matches!(
        mutual_information(&x, &x[..4], 3),
        Err(Error::DimensionMismatch { expected: 5, found: 4, .. })
    ));
    let mut y = x;
    y[3] = f64::NAN;
    assert!(matches!(
        mutual_information(&x, &y, 3),
        Err(Error::NonFinite { row: 3, column: 1, .. })
    ));
    assert!(matches!(mutual_information(&x, &x, 5), Err(Error::TooFewRows { required: 6, .. })));
    assert!(matches!(
        mutual_information(&x, &x, 0),
        Err(Error::InvalidParameter { name: "k", .. })
    ));
    assert!(matches!(
        mutual_information(&x, &x, 65),
        Err(Error::InvalidParameter { name: "k", .. })
    ));
    assert!(matches!(
        MiParams::default().jitter(-1.0).estimate(&x, &x),
        Err(Error::InvalidParameter { name: "jitter", .. })
    ));
}

/// The figures of docs/methods.md (Mutual information, Accuracy): mean, standard deviation
/// and largest error over seeds 0–19 per ρ. Slow in a debug build, so run on request:
/// `cargo test --release -p forcegen-regress --test mi -- --ignored --nocapture`.
#[test]
#[ignore]
fn spread_over_twenty_seeds() {
    for rho in [0.0f64, 0.3, 0.6, 0.9, 0.99] {
        let truth = -0.5 * (1.0 - rho * rho).ln();
        let errs: Vec<f64> = (0..20)
            .map(|s| {
                let (x, y) = gaussian(5000, rho, s);
                mutual_information(&x, &y, 3).unwrap() - truth
            })
            .collect();
        let m = errs.iter().sum::<f64>() / 20.0;
        let sd = (errs.iter().map(|e| (e - m) * (e - m)).sum::<f64>() / 19.0).sqrt();
        let mx = errs.iter().fold(0.0f64, |a, e| a.max(e.abs()));
        eprintln!("rho {rho}: truth {truth:.4} mean err {m:.4} sd {sd:.3} max {mx:.3}");
        assert!(m.abs() < 0.02 && mx < TOL, "ρ = {rho}: mean {m}, max {mx}");
    }
}
