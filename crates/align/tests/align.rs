//! Aligning demonstrations: shifted copies line up, the reference is kept, errors.

use forcegen_align::{
    AlignOptions, AlignedReference, Normalization, Reference, align_demonstrations,
};
use motion::{Demonstration, SavitzkyGolay, Trajectory};

const DT: f64 = 1e-3;

/// A stroke of two axes that starts after `delay` samples of rest (≥ 6, so the
/// Savitzky–Golay end windows see rest only) and lasts `len`
/// samples, then rests for `tail` samples; derivatives by Savitzky–Golay on its own grid.
fn stroke(delay: usize, len: usize, tail: usize) -> Demonstration {
    let total = delay + len + tail;
    let t: Vec<f64> = (0..total).map(|k| k as f64 * DT).collect();
    let phase = |k: usize| (k.saturating_sub(delay).min(len)) as f64 / len as f64;
    // Smooth to the second derivative at both ends (a dip in depth, a minimum-jerk
    // stroke along the surface), so the accelerations have no steps.
    let bump = |u: f64| (std::f64::consts::PI * u).sin().powi(4);
    let min_jerk = |u: f64| u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
    let xn: Vec<f64> = (0..total).map(|k| -0.002 * bump(phase(k))).collect();
    let xp: Vec<f64> = (0..total).map(|k| 0.05 * min_jerk(phase(k))).collect();
    let sg = SavitzkyGolay { window: 0.011, order: 3 };
    let tr =
        Trajectory::from_positions(vec!["n".into(), "p".into()], t, vec![xn, xp], &sg).unwrap();
    let fn_: Vec<f64> = (0..total).map(|k| -5.0 * bump(phase(k)) - 1.0).collect();
    let fp: Vec<f64> = (0..total).map(|k| 2.0 * bump(phase(k)) + min_jerk(phase(k))).collect();
    Demonstration::new(tr, vec![fn_, fp]).unwrap()
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Aligns three copies of one stroke, delayed by different rests, and returns the largest
/// deviation of an aligned copy from the aligned reference, relative to each channel's
/// peak.
fn shifted_copies_deviation(reference: Reference, opts: &AlignOptions) -> f64 {
    let demos = vec![stroke(15, 200, 45), stroke(45, 200, 15), stroke(30, 200, 30)];
    let mut worst = 0.0f64;
    {
        let al = align_demonstrations(&demos, reference.clone(), opts).unwrap();
        let r = al.reference.index().expect("aligned onto a demonstration");
        assert!(r < 3);
        assert_eq!(al.demonstrations[r], demos[r], "the aligned reference is the reference");
        let n = demos[r].len();
        for d in &al.demonstrations {
            assert_eq!(d.len(), n);
            assert_eq!(d.t(), demos[r].t());
            let (rt, dt) = (al.demonstrations[r].trajectory(), d.trajectory());
            for axis in 0..2 {
                let scale = |x: &[f64]| x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let pairs = [
                    (rt.position(axis), dt.position(axis)),
                    (rt.velocity(axis), dt.velocity(axis)),
                    (rt.acceleration(axis), dt.acceleration(axis)),
                    (al.demonstrations[r].force(axis), d.force(axis)),
                ];
                for (ch, (want, got)) in pairs.iter().enumerate() {
                    let err = max_abs_diff(want, got) / scale(want);
                    assert!(err.is_finite(), "{reference:?}: axis {axis} channel {ch}");
                    worst = worst.max(err);
                }
            }
        }
        for (p, d) in al.paths.iter().zip(&demos) {
            assert_eq!(p.first(), Some(&(0, 0)));
            assert_eq!(p.last(), Some(&(n - 1, d.len() - 1)));
        }
    }
    worst
}

#[test]
fn three_shifted_copies_align_to_nearly_the_same_demonstration() {
    // With statistics shared by the copies, a zero-cost warp exists and is found.
    for normalization in [Normalization::None, Normalization::Pooled] {
        let mut opts = AlignOptions::default();
        opts.dtw.normalization = normalization;
        for reference in [Reference::Index(2), Reference::Medoid] {
            let err = shifted_copies_deviation(reference, &opts);
            assert!(err < 1e-12, "{normalization:?}: {err}");
        }
    }
    // Per-series z-scores differ slightly between copies with different rests (their
    // means and deviations differ), which moves the optimum by a few samples.
    let err = shifted_copies_deviation(Reference::Medoid, &AlignOptions::default());
    assert!(err < 0.05, "{err}");
}

#[test]
fn the_medoid_is_the_middle_demonstration_and_dba_averages() {
    // Amplitudes 1, 2, 3 of one shape: 2 is nearest to the others in raw units.
    let scaled = |s: f64| {
        let d = stroke(10, 100, 10);
        let (tr, f) = d.into_parts();
        let (axes, t, x, v, a) = tr.into_parts();
        let m =
            |c: Vec<Vec<f64>>| c.into_iter().map(|c| c.iter().map(|v| v * s).collect()).collect();
        Demonstration::new(Trajectory::new(axes, t, m(x), m(v), m(a)).unwrap(), m(f)).unwrap()
    };
    let demos = vec![scaled(1.0), scaled(3.0), scaled(2.0)];
    let mut opts = AlignOptions::default();
    opts.dtw.normalization = forcegen_align::Normalization::None;
    let al = align_demonstrations(&demos, Reference::Medoid, &opts).unwrap();
    assert_eq!(al.reference, AlignedReference::Demonstration(2));
    let dba = align_demonstrations(&demos, Reference::Dba { iterations: 3 }, &opts).unwrap();
    assert_eq!(dba.reference, AlignedReference::DbaAverage);
    assert_eq!(dba.reference.index(), None);
    assert_eq!(dba.reference_timeline, demos[2].t());
    // Same timing everywhere, so the barycenter is the pointwise mean: amplitude 2.
    // z-scored, the three are one series; timing is the same, so the barycenter is
    // the pointwise mean of amplitudes 1, 3, 2.
    let dba = align_demonstrations(&demos, Reference::Dba { iterations: 2 }, &Default::default())
        .unwrap();
    let avg = dba.average.as_ref().expect("DBA returns its average");
    for axis in 0..2 {
        let err = max_abs_diff(avg.force(axis), demos[2].force(axis));
        assert!(err < 1e-9, "axis {axis}: {err}");
        let err =
            max_abs_diff(avg.trajectory().position(axis), demos[2].trajectory().position(axis));
        assert!(err < 1e-12, "axis {axis}: {err}");
    }
}

#[test]
fn mismatched_axes_and_bad_reference_are_errors() {
    let a = stroke(5, 50, 5);
    let (tr, f) = a.clone().into_parts();
    let (_, t, x, v, acc) = tr.into_parts();
    let other =
        Demonstration::new(Trajectory::new(vec!["n".into(), "q".into()], t, x, v, acc).unwrap(), f)
            .unwrap();
    let e = align_demonstrations(&[a.clone(), other], Reference::Medoid, &Default::default())
        .unwrap_err();
    assert!(e.to_string().contains("demonstration 2") && e.to_string().contains("q"), "{e}");
    let e =
        align_demonstrations(std::slice::from_ref(&a), Reference::Index(3), &Default::default())
            .unwrap_err();
    assert!(e.to_string().contains("reference") && e.to_string().contains('3'), "{e}");
    assert!(align_demonstrations(&[], Reference::Medoid, &Default::default()).is_err());
}

/// The pruned medoid search gives the exhaustive answer: the least total of the DTW
/// distances to the others, the lowest index on ties, on varied sets (unequal lengths,
/// bands, duplicates that make ties).
#[test]
fn pruned_medoid_equals_the_exhaustive_one() {
    let shapes = [(15, 200, 45), (45, 180, 15), (30, 220, 30), (5, 150, 80), (60, 200, 10)];
    let sets: Vec<Vec<Demonstration>> = vec![
        shapes.iter().map(|&(d, l, t)| stroke(d, l, t)).collect(),
        shapes[..3].iter().map(|&(d, l, t)| stroke(d, l, t)).collect(),
        vec![stroke(15, 200, 45), stroke(15, 200, 45), stroke(30, 200, 30), stroke(30, 200, 30)],
        shapes.iter().rev().map(|&(d, l, t)| stroke(d, l, t)).collect(),
    ];
    for (s, demos) in sets.iter().enumerate() {
        for band in [None, Some(40), Some(5)] {
            let mut opts = AlignOptions::default();
            opts.dtw.band = band;
            let medoid = align_demonstrations(demos, Reference::Medoid, &opts).unwrap().reference;
            let totals: Vec<f64> = (0..demos.len())
                .map(|r| {
                    let al = align_demonstrations(demos, Reference::Index(r), &opts).unwrap();
                    al.distances.iter().sum()
                })
                .collect();
            let want = (0..totals.len())
                .fold(0, |best, i| if totals[i] < totals[best] { i } else { best });
            assert_eq!(
                medoid,
                AlignedReference::Demonstration(want),
                "set {s}, band {band:?}: totals {totals:?}"
            );
        }
    }
}

/// An alignment above a limit is refused before any work, with a message that says what
/// and how much; raising the limit lets it run; progress adds up to the total.
#[test]
fn limits_refuse_large_alignments_and_progress_is_reported() {
    let demos = vec![stroke(15, 200, 45), stroke(45, 200, 15), stroke(30, 200, 30)];
    let cost = forcegen_align::estimate_alignment(&[260, 260, 260], &Reference::Medoid, None);
    assert_eq!(cost.cells, 3 * 260 * 260 + 2 * 260 * 260);
    assert_eq!(cost.path_bytes, 2 * 260 * 260);
    let mut opts = AlignOptions::default();
    opts.dtw.limits.max_cells = cost.cells - 1;
    let e = align_demonstrations(&demos, Reference::Medoid, &opts).unwrap_err();
    assert!(
        matches!(e, forcegen_align::Error::TooLarge { needed, .. } if needed == cost.cells),
        "{e}"
    );
    assert!(e.to_string().contains("DTW cells") && e.to_string().contains("max_cells"), "{e}");
    opts.dtw.limits.max_cells = cost.cells;
    opts.dtw.limits.max_path_bytes = cost.path_bytes - 1;
    let e = align_demonstrations(&demos, Reference::Medoid, &opts).unwrap_err().to_string();
    assert!(e.contains("warping-path memory"), "{e}");
    opts.dtw.limits.max_path_bytes = cost.path_bytes;
    let last = std::sync::Mutex::new(None);
    let al = forcegen_align::align_demonstrations_with_progress(
        &demos,
        Reference::Medoid,
        &opts,
        &|p| {
            assert!(p.cells_done <= p.cells_total);
            *last.lock().unwrap() = Some(p);
        },
    )
    .unwrap();
    assert_eq!(al.reference, AlignedReference::Demonstration(2));
    let p = last.lock().unwrap().unwrap();
    assert_eq!((p.cells_done, p.cells_total), (cost.cells, cost.cells));
    // A band shrinks the estimate to the band cells.
    let banded =
        forcegen_align::estimate_alignment(&[260, 260, 260], &Reference::Index(0), Some(10));
    assert_eq!(banded.cells, 2 * forcegen_align::band_cells(260, 260, Some(10)));
    assert!(forcegen_align::band_cells(260, 260, Some(10)) <= 260 * 21);
}

/// Alignment z-scores and regression standardization share one constant-column rule.
#[test]
fn constant_channel_rule_is_the_standardizers() {
    assert_eq!(forcegen_align::CONSTANT_REL, regress::CONSTANT_REL);
    use regress::faer::Mat;
    // A channel whose spread is just under, and one just over, the threshold.
    for (spread_rel, constant) in [(0.5e-12, true), (4e-12, false)] {
        let x = [1e3 * (1.0 - spread_rel), 1e3 * (1.0 + spread_rel)];
        let s = regress::Standardizer::fit(Mat::from_fn(2, 1, |i, _| x[i]).as_ref()).unwrap();
        assert_eq!(s.scale()[0] == 1.0, constant, "standardizer at {spread_rel}");
        let opts = forcegen_align::DtwOptions {
            normalization: forcegen_align::Normalization::PerSeries,
            ..Default::default()
        };
        // Shifted only, the pair stays at rounding level; z-scored, it becomes ±1.
        let d = forcegen_align::dtw_distance(&x, &[0.0, 0.0], 1, &opts).unwrap().unwrap();
        assert_eq!(d < 1e-6, constant, "alignment at {spread_rel}: distance {d}");
    }
}
