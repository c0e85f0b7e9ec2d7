//! Fitting task policies: [`CheckedPolicyParams::fit`] (aligned as the parameters say),
//! [`CheckedPolicyParams::fit_aligned`], and the fits from prepared training sets, one or
//! several at once sharing what they have in common.

use motion::Demonstration;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::limits::Limits;
use crate::methods::{AxisModel, fit_axis, fit_dlwr_given_pi, fit_pi};
use crate::nearest::{AveragePath, NearestMetric};
use crate::params::{CheckedPolicyParams, LwrOptions, MethodParams, TrainingParams};
use crate::policy::{AxisPolicy, Payload, TaskPolicy};
use crate::training::TrainingSet;

/// A fitted policy with the alignment it was fitted from.
#[derive(Clone, Debug)]
pub struct Fitted {
    /// The policy.
    pub policy: TaskPolicy,
    /// The demonstrations on the reference's timeline, with their warping paths (`None`
    /// when they were given aligned, [`AlignmentChoice::Given`](crate::AlignmentChoice)).
    pub aligned: Option<align::Aligned>,
}

impl CheckedPolicyParams {
    /// Fits a task policy from K ≥ 2 demonstrations (the same axes and Δt) aligned as
    /// the parameters say ([`AlignmentChoice::align`](crate::AlignmentChoice::align)): for
    /// DTW, velocities and accelerations per the derivative mode on each demonstration's
    /// own time base, then alignment onto the reference's timeline with the alignment
    /// options; given aligned, as they are. Then [`Self::fit_aligned`].
    ///
    /// ```no_run
    /// use forcegen::generalize::{Method, PolicyParams};
    /// use forcegen::motion::{ReadOptions, read_demonstration};
    /// let demos = ["demo1.csv", "demo2.csv", "demo3.csv"]
    ///     .map(|p| read_demonstration(p.as_ref(), &ReadOptions::default()))
    ///     .into_iter()
    ///     .collect::<Result<Vec<_>, _>>()?;
    /// let fitted = PolicyParams::new(Method::Gwdl).band(Some(500)).check()?.fit(&demos)?;
    /// if let Some(aligned) = &fitted.aligned {
    ///     println!("aligned onto {}", aligned.reference);
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn fit(&self, demos: &[Demonstration]) -> Result<Fitted> {
        let aligned = self.alignment().align(demos, self.training().derivatives)?;
        let policy = match &aligned {
            Some(aligned) => self.fit_aligned(&aligned.demonstrations)?,
            None => self.fit_aligned(demos)?,
        };
        Ok(Fitted { policy, aligned })
    }

    /// Fits a task policy from K ≥ 2 demonstrations already on one timeline (equal
    /// lengths, same axes, same Δt), their velocities and accelerations used as they are;
    /// the derivative mode is recorded for reading desired trajectories.
    pub fn fit_aligned(&self, aligned: &[Demonstration]) -> Result<TaskPolicy> {
        let set = TrainingSet::new(aligned, &self.training().coupling)?;
        self.fit_set(&set)
    }

    /// Fits a task policy from a prepared [`TrainingSet`] (built with this coupling).
    pub fn fit_set(&self, set: &TrainingSet) -> Result<TaskPolicy> {
        let shared = SharedFits::prepare(&[self.training()], set);
        fit_with(self.training(), set, &shared)
    }

    /// Fits one task policy for each of `all` from one prepared [`TrainingSet`] (built
    /// with their coupling), fitting once what they share: the π of LWR and DLWR fits
    /// with equal [`LwrOptions`](crate::LwrOptions) (DLWR's π is the LWR baseline's
    /// model), and each axis's standardizer and average path for equal nearest-point
    /// metrics. Each result is the one [`fit_set`](Self::fit_set) gives for its
    /// parameters, bit for bit, and fails exactly where that would.
    ///
    /// ```no_run
    /// use forcegen::generalize::{
    ///     CheckedPolicyParams, Coupling, LwrOptions, MethodParams, PolicyParams, TrainingSet,
    /// };
    /// use forcegen::motion::{ReadOptions, read_demonstration};
    /// // Demonstrations already on one timeline, as `forcegen align` writes them.
    /// let aligned = ["aligned1.csv", "aligned2.csv", "aligned3.csv"]
    ///     .map(|p| read_demonstration(p.as_ref(), &ReadOptions::default()))
    ///     .into_iter()
    ///     .collect::<Result<Vec<_>, _>>()?;
    /// let set = TrainingSet::new(&aligned, &Coupling::Full)?;
    /// let o = LwrOptions::default();
    /// let params = [MethodParams::Lwr(o), MethodParams::Dlwr(o)]
    ///     .map(|m| PolicyParams::new(m).check())
    ///     .into_iter()
    ///     .collect::<Result<Vec<_>, _>>()?;
    /// // One π fit per axis serves both policies.
    /// let policies = CheckedPolicyParams::fit_set_each(&params, &set);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn fit_set_each(all: &[CheckedPolicyParams], set: &TrainingSet) -> Vec<Result<TaskPolicy>> {
        let trainings: Vec<&TrainingParams> = all.iter().map(|p| p.training()).collect();
        let shared = SharedFits::prepare(&trainings, set);
        trainings.par_iter().map(|t| fit_with(t, set, &shared)).collect()
    }
}

/// An axis's average path with its leave-one-demonstration-out distance threshold.
type CalibratedPath = (AveragePath, Option<f64>);
/// A demonstrated range, `(min, max)`.
type Span = (f64, f64);

/// What several fits on one training set have in common, fitted once per axis. An entry
/// that failed is `None`: the fit that needs it redoes it, so that its error is its own.
struct SharedFits {
    pi: Vec<(LwrOptions, Vec<Option<regress::LwrModel>>)>,
    /// Per metric and axis: the average path and its leave-one-demonstration-out
    /// distance threshold, which depend on the training set and the metric only.
    paths: Vec<(NearestMetric, Vec<Option<CalibratedPath>>)>,
    /// Per axis, the inputs' and the force's demonstrated ranges without outliers.
    ranges: Vec<Vec<Span>>,
    force_ranges: Vec<Span>,
}

impl SharedFits {
    fn prepare(trainings: &[&TrainingParams], set: &TrainingSet) -> Self {
        let axes = set.axes.len();
        let mut pi_options: Vec<LwrOptions> = Vec::new();
        let mut metrics: Vec<NearestMetric> = Vec::new();
        for t in trainings {
            if let MethodParams::Lwr(o) | MethodParams::Dlwr(o) = &t.method
                && !pi_options.contains(o)
            {
                pi_options.push(*o);
            }
            if !metrics.contains(&t.nearest) {
                metrics.push(t.nearest);
            }
        }
        // π fits are shared only where two fits need the same one: a lone fit keeps its
        // π inside its own per-axis job.
        let needed = |o: &LwrOptions| {
            trainings
                .iter()
                .filter(
                    |t| matches!(&t.method, MethodParams::Lwr(u) | MethodParams::Dlwr(u) if u == o),
                )
                .count()
                > 1
        };
        pi_options.retain(needed);
        let pi_models: Vec<Option<regress::LwrModel>> = (0..pi_options.len() * axes)
            .into_par_iter()
            .map(|j| fit_pi(&pi_options[j / axes], set, j % axes).ok())
            .collect();
        let path_models: Vec<Option<CalibratedPath>> = (0..metrics.len() * axes)
            .into_par_iter()
            .map(|j| {
                let path = axis_path(metrics[j / axes], set, j % axes).ok()?;
                let threshold = crate::calibrate::leave_one_out_threshold(set, j % axes, &path);
                Some((path, threshold))
            })
            .collect();
        let (ranges, force_ranges) = demonstrated_ranges(set);
        let mut pi_models = pi_models.into_iter();
        let mut path_models = path_models.into_iter();
        Self {
            pi: pi_options
                .into_iter()
                .map(|o| (o, pi_models.by_ref().take(axes).collect()))
                .collect(),
            paths: metrics
                .into_iter()
                .map(|m| (m, path_models.by_ref().take(axes).collect()))
                .collect(),
            ranges,
            force_ranges,
        }
    }

    fn pi(&self, o: &LwrOptions, axis: usize) -> Option<&regress::LwrModel> {
        self.pi.iter().find(|(u, _)| u == o).and_then(|(_, m)| m[axis].as_ref())
    }

    fn path(&self, metric: NearestMetric, axis: usize) -> Option<&CalibratedPath> {
        self.paths.iter().find(|(m, _)| *m == metric).and_then(|(_, p)| p[axis].as_ref())
    }
}

/// Per axis, the ranges of the inputs and of the force, each without its outliers.
fn demonstrated_ranges(set: &TrainingSet) -> (Vec<Vec<Span>>, Vec<Span>) {
    let span = crate::calibrate::inlier_span;
    let ranges = set
        .axes
        .iter()
        .map(|a| (0..a.s.cols).map(|c| span(&mut (0..a.s.rows).map(|r| a.s.row(r)[c]))).collect())
        .collect();
    let force_ranges = set.axes.iter().map(|a| span(&mut a.f.iter().copied())).collect();
    (ranges, force_ranges)
}

/// The standardizer of axis `i`'s inputs and its average path in `metric`'s units.
fn axis_path(metric: NearestMetric, set: &TrainingSet, i: usize) -> Result<AveragePath> {
    let a = &set.axes[i];
    let name = &set.layout.axes()[i];
    let st = regress::Standardizer::fit(a.s.as_mat()).map_err(|source| Error::Regress {
        axis: name.clone(),
        what: "standardizer",
        source,
    })?;
    AveragePath::new(a.s_av.data.clone(), a.s.cols, metric, st)
        .map_err(|reason| Error::AveragePath { axis: name.clone(), reason })
}

/// One fit of `training` on `set`, taking from `shared` what it holds.
fn fit_with(
    training: &TrainingParams,
    set: &TrainingSet,
    shared: &SharedFits,
) -> Result<TaskPolicy> {
    let axes: Vec<(AxisPolicy, f64)> = (0..set.axes.len())
        .into_par_iter()
        .map(|i| {
            let model = match &training.method {
                MethodParams::Lwr(o) => match shared.pi(o, i) {
                    Some(pi) => AxisModel::Lwr(pi.clone()),
                    None => fit_axis(&training.method, set, i)?,
                },
                MethodParams::Dlwr(o) => match shared.pi(o, i) {
                    Some(pi) => fit_dlwr_given_pi(pi.clone(), o, set, i)?,
                    None => fit_axis(&training.method, set, i)?,
                },
                method => fit_axis(method, set, i)?,
            };
            let (path, threshold) = match shared.path(training.nearest, i) {
                Some((path, threshold)) => (path.clone(), *threshold),
                None => {
                    let path = axis_path(training.nearest, set, i)?;
                    let threshold = crate::calibrate::leave_one_out_threshold(set, i, &path);
                    (path, threshold)
                }
            };
            let axis = AxisPolicy::new(set.layout.axes()[i].clone(), model, path)?;
            let threshold = threshold.ok_or_else(|| Error::AveragePath {
                axis: axis.axis().to_string(),
                reason: "the average path of a demonstration left out cannot be built".into(),
            })?;
            Ok((axis, threshold))
        })
        .collect::<Vec<Result<(AxisPolicy, f64)>>>()
        // The first axis that failed, whichever finished first.
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
    let (axes, distance_thresholds): (Vec<AxisPolicy>, Vec<f64>) = axes.into_iter().unzip();
    let (ranges, force_ranges) = (shared.ranges.clone(), shared.force_ranges.clone());
    Ok(TaskPolicy {
        p: Payload {
            training: training.clone(),
            limits: Limits::default(),
            layout: set.layout.clone(),
            dt: set.dt,
            ranges,
            force_ranges,
            distance_thresholds,
            demonstrations: set.k,
            points: set.n,
            axes,
        },
    })
}
