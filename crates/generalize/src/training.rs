//! The training data of one task: `{s_d, f_d}` per axis, the average trajectory `s_av`
//! (Section 4.1 (i)) and the difference set D of Eq. 8.

use motion::Demonstration;

use crate::error::{Error, Result};
use crate::inputs::{Coupling, InputLayout, InputMatrix};

/// The training data of one axis.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisData {
    /// `s_d`: the Eq. 14 inputs of every demonstration, concatenated (`K·N × p`; row
    /// `k·N + i` is demonstration k at aligned index i).
    pub s: InputMatrix,
    /// `f_d`: the forces, in the same order (`K·N`).
    pub f: Vec<f64>,
    /// `s_av`: the pointwise mean of the K aligned inputs (`N × p`).
    pub s_av: InputMatrix,
    /// The inputs of D (Eq. 8): `s^(k1)_i − s^(k2)_i` for every ordered pair k1 ≠ k2 (in
    /// the order of [`TrainingSet::pairs`]) and every i (`K(K−1)·N × p`).
    pub d_s: InputMatrix,
    /// The outputs of D: `f^(k1)_i − f^(k2)_i`, in the same order.
    pub d_f: Vec<f64>,
}

/// The training data of every axis of a task, from K aligned demonstrations.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainingSet {
    /// The Eq. 14 layout.
    pub layout: InputLayout,
    /// One entry per axis.
    pub axes: Vec<AxisData>,
    /// Number of demonstrations K.
    pub k: usize,
    /// Points per aligned demonstration N.
    pub n: usize,
    /// Sample step (s), the mean of the demonstrations' steps.
    pub dt: f64,
}

/// Relative tolerance when comparing sample steps.
pub const DT_TOLERANCE: f64 = 1e-3;

/// Checks that every demonstration has the axes of the first, in the same order; the
/// error names the first that does not.
pub(crate) fn check_same_axes(demos: &[Demonstration]) -> Result<()> {
    let Some(first) = demos.first() else { return Ok(()) };
    match demos.iter().position(|d| d.axes() != first.axes()) {
        Some(index) => Err(Error::AxesMismatch {
            index,
            expected: first.axes().join(", "),
            found: demos[index].axes().join(", "),
        }),
        None => Ok(()),
    }
}

/// Checks that K ≥ 2 demonstrations share axes, length and step; returns the mean step.
pub fn check_aligned(demos: &[Demonstration]) -> Result<f64> {
    if demos.len() < 2 {
        return Err(Error::TooFewDemonstrations { found: demos.len(), required: 2 });
    }
    check_same_axes(demos)?;
    let first = &demos[0];
    for (index, d) in demos.iter().enumerate().skip(1) {
        if d.len() != first.len() {
            return Err(Error::UnequalLengths { index, expected: first.len(), found: d.len() });
        }
        if (d.dt() / first.dt() - 1.0).abs() > DT_TOLERANCE {
            return Err(Error::DtMismatch {
                index: Some(index),
                expected: first.dt(),
                found: d.dt(),
            });
        }
    }
    Ok(demos.iter().map(Demonstration::dt).sum::<f64>() / demos.len() as f64)
}

impl TrainingSet {
    /// Builds `{s_d, f_d}`, `s_av` and D for every axis from K ≥ 2 demonstrations already
    /// on one timeline (equal lengths, same axes in the same order, same step).
    pub fn new(aligned: &[Demonstration], coupling: &Coupling) -> Result<Self> {
        let dt = check_aligned(aligned)?;
        let layout = InputLayout::new(aligned[0].axes(), coupling)?;
        let k = aligned.len();
        let n = aligned[0].len();
        let pairs = Self::pairs_of(k);
        let mut axes = Vec::with_capacity(layout.axes().len());
        for i in 0..layout.axes().len() {
            let p = layout.n_inputs(i);
            let per_demo: Vec<InputMatrix> =
                aligned.iter().map(|d| layout.inputs(i, d.trajectory())).collect::<Result<_>>()?;
            let mut s = Vec::with_capacity(k * n * p);
            let mut f = Vec::with_capacity(k * n);
            for (m, d) in per_demo.iter().zip(aligned) {
                s.extend_from_slice(&m.data);
                f.extend_from_slice(d.force(i));
            }
            let mut s_av = vec![0.0; n * p];
            for m in &per_demo {
                for (a, v) in s_av.iter_mut().zip(&m.data) {
                    *a += v;
                }
            }
            for a in &mut s_av {
                *a /= k as f64;
            }
            let mut d_s = Vec::with_capacity(pairs.len() * n * p);
            let mut d_f = Vec::with_capacity(pairs.len() * n);
            for &(k1, k2) in &pairs {
                let (a, b) = (&per_demo[k1].data, &per_demo[k2].data);
                d_s.extend(a.iter().zip(b).map(|(a, b)| a - b));
                let (fa, fb) = (aligned[k1].force(i), aligned[k2].force(i));
                d_f.extend(fa.iter().zip(fb).map(|(a, b)| a - b));
            }
            axes.push(AxisData {
                s: InputMatrix { rows: k * n, cols: p, data: s },
                f,
                s_av: InputMatrix { rows: n, cols: p, data: s_av },
                d_s: InputMatrix { rows: pairs.len() * n, cols: p, data: d_s },
                d_f,
            });
        }
        Ok(Self { layout, axes, k, n, dt })
    }

    /// The ordered pairs (k1, k2), k1 ≠ k2, in the order D stores them: k1 outer, k2 inner.
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        Self::pairs_of(self.k)
    }

    fn pairs_of(k: usize) -> Vec<(usize, usize)> {
        (0..k).flat_map(|a| (0..k).filter(move |&b| b != a).map(move |b| (a, b))).collect()
    }

    /// The difference sequences `D^(k1,k2)`, k1 < k2, of axis `i` as lists of rows (the
    /// positive half from which DLWR's centres are placed).
    pub(crate) fn difference_sequences(&self, i: usize) -> Vec<Vec<Vec<f64>>> {
        let ax = &self.axes[i];
        let n = self.n;
        self.pairs()
            .iter()
            .enumerate()
            .filter(|(_, (a, b))| a < b)
            .map(|(block, _)| (0..n).map(|r| ax.d_s.row(block * n + r).to_vec()).collect())
            .collect()
    }

    /// The average trajectory of axis `i` as a list of rows.
    pub(crate) fn average_sequence(&self, i: usize) -> Vec<Vec<f64>> {
        let ax = &self.axes[i];
        (0..self.n).map(|r| ax.s_av.row(r).to_vec()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion::Trajectory;

    pub(crate) fn demo(seed: u64, n: usize) -> Demonstration {
        let axes = vec!["n".to_string(), "p".to_string()];
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let g = |c: u64, k: usize| ((seed * 31 + c * 7 + k as u64 * 13) % 17) as f64 * 0.1;
        let ch = |c: u64| {
            vec![(0..n).map(|k| g(c, k)).collect::<Vec<_>>(), (0..n).map(|k| g(c + 1, k)).collect()]
        };
        let traj = Trajectory::new(axes, t, ch(0), ch(2), ch(4)).unwrap();
        Demonstration::new(traj, ch(6)).unwrap()
    }

    #[test]
    fn d_has_k_k_minus_1_n_rows_and_zero_mean_and_s_av_is_the_mean() {
        let demos = vec![demo(1, 9), demo(2, 9), demo(3, 9)];
        let ts = TrainingSet::new(&demos, &Coupling::Full).unwrap();
        for (i, ax) in ts.axes.iter().enumerate() {
            assert_eq!(ax.d_s.rows, 3 * 2 * 9);
            assert_eq!(ax.d_f.len(), 3 * 2 * 9);
            assert_eq!(ax.s.rows, 27);
            for c in 0..ax.d_s.cols {
                let mean: f64 = (0..ax.d_s.rows).map(|r| ax.d_s.row(r)[c]).sum::<f64>();
                assert!(mean.abs() < 1e-12, "column {c} of D sums to {mean}");
            }
            assert!(ax.d_f.iter().sum::<f64>().abs() < 1e-12);
            let m0 = ts.layout.inputs(i, demos[0].trajectory()).unwrap();
            let m1 = ts.layout.inputs(i, demos[1].trajectory()).unwrap();
            let m2 = ts.layout.inputs(i, demos[2].trajectory()).unwrap();
            for r in 0..9 {
                for c in 0..ax.s_av.cols {
                    let want = (m0.row(r)[c] + m1.row(r)[c] + m2.row(r)[c]) / 3.0;
                    assert!((ax.s_av.row(r)[c] - want).abs() < 1e-15);
                }
            }
        }
        assert_eq!(ts.difference_sequences(0).len(), 3);
        assert_eq!(ts.difference_sequences(0)[0].len(), 9);
    }

    #[test]
    fn typed_errors_for_bad_sets() {
        assert!(matches!(
            TrainingSet::new(&[demo(1, 9)], &Coupling::Full),
            Err(Error::TooFewDemonstrations { found: 1, .. })
        ));
        assert!(matches!(
            TrainingSet::new(&[demo(1, 9), demo(2, 8)], &Coupling::Full),
            Err(Error::UnequalLengths { index: 1, .. })
        ));
        let d = demo(2, 9);
        let (traj, f) = d.into_parts();
        let (_, t, x, v, a) = traj.into_parts();
        let other = Demonstration::new(
            Trajectory::new(vec!["n".into(), "q".into()], t, x, v, a).unwrap(),
            f,
        )
        .unwrap();
        assert!(matches!(
            TrainingSet::new(&[demo(1, 9), other], &Coupling::Full),
            Err(Error::AxesMismatch { .. })
        ));
    }
}
