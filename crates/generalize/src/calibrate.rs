//! What a policy learns about its own data besides the model: the distance threshold
//! beyond which a query is far from the demonstrations, from leave-one-demonstration-out
//! distances, and the demonstrated ranges without their outliers.

use crate::nearest::{AveragePath, Cursor};
use crate::training::TrainingSet;

/// Axis `i`'s calibrated distance threshold: for every demonstration k, the average path
/// of the other K − 1 demonstrations (in `path`'s metric, with `path`'s standardizer),
/// and the distance in z-units of every aligned input of k to its nearest point there
/// (Eq. 9, as a query is answered); the largest of these distances over every k. A query
/// farther from the average of all K demonstrations than this is farther than any
/// demonstration was from the others: an extrapolation the demonstrations cannot vouch
/// for. `None` when a left-out path cannot be built (it can whenever `path` could).
pub(crate) fn leave_one_out_threshold(
    set: &TrainingSet,
    i: usize,
    path: &AveragePath,
) -> Option<f64> {
    let a = &set.axes[i];
    let (k, n, p) = (set.k, set.n, a.s.cols);
    if k < 2 {
        return None;
    }
    let standardizer = path_standardizer(path)?;
    let mut worst: f64 = 0.0;
    for held in 0..k {
        let own = &a.s.data[held * n * p..(held + 1) * n * p];
        // The others' pointwise mean, from the mean of all: (K·s_av − s_held) / (K − 1).
        let others: Vec<f64> =
            a.s_av.data.iter().zip(own).map(|(m, s)| (k as f64 * m - s) / (k - 1) as f64).collect();
        let loo = AveragePath::new(others, p, path.metric(), standardizer.clone()).ok()?;
        let mut cursor = Cursor::default();
        for s in own.chunks_exact(p) {
            let j = loo.nearest_tracked(s, &mut cursor);
            let d = loo.z_distance(s, j);
            if d.is_finite() {
                worst = worst.max(d);
            }
        }
    }
    Some(worst)
}

fn path_standardizer(path: &AveragePath) -> Option<regress::Standardizer> {
    regress::Standardizer::from_parts(path.mean().to_vec(), path.scale().to_vec()).ok()
}

/// `(min, max)` of the values inside their `motion::outlier_fence`: the range of the
/// data without their outliers (the plain range when there is no fence to set).
pub(crate) fn inlier_span(values: &mut dyn Iterator<Item = f64>) -> (f64, f64) {
    let v: Vec<f64> = values.collect();
    let (lo, hi) = motion::outlier_fence(&v).unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    v.iter()
        .filter(|&&x| x >= lo && x <= hi)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
}
