//! What DLWR's second term is asked. Δπ is fitted on the difference set D of Eq. 8 and
//! queried at the offset `s′ − s_min` (Eq. 13). At one aligned index the K demonstrations
//! give at most K − 1 independent differences, so D spans a subspace of at most K − 1 of
//! the p input dimensions there; the part of an offset outside that subspace is a
//! direction in which no pair of demonstrations differed at that point of the motion, and
//! Δπ answers it by extrapolation. These numbers say how much of every query that is.

use generalize::{AxisModel, TaskPolicy, TrainingSet};
use motion::Trajectory;
use serde::Serialize;

use crate::error::Result;

/// A difference vector whose norm is below this fraction of the largest one at its index,
/// after the components along the earlier ones are removed, adds no dimension to the span.
const RANK_TOLERANCE: f64 = 1e-9;

/// How DLWR's Δπ saw the queries of one axis along one desired trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DifferenceSpan {
    /// Queries (samples of the desired trajectory).
    pub queries: usize,
    /// Input dimensions p of the axis.
    pub inputs: usize,
    /// Entry r: the queries whose nearest point `s_min` is at an aligned index where the
    /// difference set has rank r (r = 0 … K − 1).
    pub rank_counts: Vec<usize>,
    /// The median over the queries with a nonzero offset of `‖offset outside the span‖ /
    /// ‖offset‖` in Δπ's z-units: 0 when the offset lies in the span of the differences at
    /// `s_min`'s index, 1 when it is orthogonal to it.
    pub median_share_outside: f64,
    /// Queries whose offset is more outside the span than inside (share above √½).
    pub mostly_outside: usize,
    /// Queries at which every one of Δπ's receptive fields weighs below
    /// `regress::LWR_MIN_WEIGHT` (Δπ then answers with the nearest field's local model).
    pub dpi_no_support: usize,
}

/// The difference-span figures of axis `axis` of a DLWR `policy` along `desired`, or
/// `None` when the axis is not a DLWR model. `set` is the training set the policy was
/// fitted on (the aligned demonstrations and the policy's coupling); `nearest` are Eq. 9's
/// answers along `desired` for the axis, as the policy's force profile gives them
/// ([`generalize::ForceProfile::nearest`]), one per sample.
pub fn difference_span(
    policy: &TaskPolicy,
    set: &TrainingSet,
    axis: usize,
    desired: &Trajectory,
    nearest: &[usize],
) -> Result<Option<DifferenceSpan>> {
    let axis_policy = policy.axis(axis)?;
    let AxisModel::Dlwr { dpi, .. } = axis_policy.model() else { return Ok(None) };
    let inputs = generalize::desired_inputs(policy.layout(), desired)?;
    let (Some(queries), Some(data)) = (inputs.get(axis), set.axes.get(axis)) else {
        return Ok(None);
    };
    let (p, n, k) = (data.s.cols, set.n, set.k);
    if nearest.len() != queries.rows || nearest.iter().any(|&i| i >= n) {
        return Err(crate::error::Error::NearestAnswers {
            axis,
            expected: queries.rows,
            found: nearest.len(),
        });
    }
    let scale = dpi.standardizer().scale();
    let mut rank_counts = vec![0; k.max(1)];
    let mut shares = Vec::with_capacity(queries.rows);
    let (mut mostly_outside, mut dpi_no_support) = (0, 0);
    // One orthonormal basis vector per independent difference, in `basis[..rank * p]`.
    let mut basis = vec![0.0; k * p];
    let mut offset = vec![0.0; p];
    let (mut v, mut z) = (vec![0.0; p], vec![0.0; p]);
    for (q, &i) in nearest.iter().enumerate() {
        let s = queries.row(q);
        for (o, (a, b)) in offset.iter_mut().zip(s.iter().zip(data.s_av.row(i))) {
            *o = a - b;
        }
        if dpi.max_weight(&offset) < regress::LWR_MIN_WEIGHT {
            dpi_no_support += 1;
        }
        // The differences to demonstration 0 at index i span what every pair spans.
        let mut rank = 0;
        let first = data.s.row(i);
        let mut largest = 0.0_f64;
        for demo in 1..k {
            let other = data.s.row(demo * n + i);
            for (j, vj) in v.iter_mut().enumerate() {
                *vj = (other[j] - first[j]) / scale[j];
            }
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            largest = largest.max(norm);
            for b in basis[..rank * p].chunks_exact(p) {
                let along: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
                v.iter_mut().zip(b).for_each(|(x, y)| *x -= along * y);
            }
            let rest = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if rest > RANK_TOLERANCE * largest && rest > 0.0 {
                let b = &mut basis[rank * p..(rank + 1) * p];
                b.iter_mut().zip(&v).for_each(|(b, x)| *b = x / rest);
                rank += 1;
            }
        }
        rank_counts[rank.min(k.saturating_sub(1))] += 1;
        for (zj, (o, s)) in z.iter_mut().zip(offset.iter().zip(scale)) {
            *zj = o / s;
        }
        let total = z.iter().map(|x| x * x).sum::<f64>().sqrt();
        if total > 0.0 && total.is_finite() {
            for b in basis[..rank * p].chunks_exact(p) {
                let along: f64 = z.iter().zip(b).map(|(x, y)| x * y).sum();
                z.iter_mut().zip(b).for_each(|(x, y)| *x -= along * y);
            }
            let share = (z.iter().map(|x| x * x).sum::<f64>().sqrt() / total).min(1.0);
            if share > std::f64::consts::FRAC_1_SQRT_2 {
                mostly_outside += 1;
            }
            shares.push(share);
        }
    }
    shares.sort_by(f64::total_cmp);
    let median_share_outside = match shares.len() {
        0 => 0.0,
        m if m % 2 == 1 => shares[m / 2],
        m => 0.5 * (shares[m / 2 - 1] + shares[m / 2]),
    };
    Ok(Some(DifferenceSpan {
        queries: queries.rows,
        inputs: p,
        rank_counts,
        median_share_outside,
        mostly_outside,
        dpi_no_support,
    }))
}
