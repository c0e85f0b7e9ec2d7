//! Fitted policies: [`AxisPolicy`] (one axis, allocation-free prediction) and
//! [`TaskPolicy`] (every axis, run-time [`Limits`], force profiles, the control-loop
//! [`TaskPolicy::step`]).

use motion::{DerivativeMode, Trajectory};
use regress::Predict;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::inputs::{InputLayout, MAX_INPUTS};
use crate::limits::{Limits, OutsideData, Status};
use crate::method::Method;
use crate::methods::AxisModel;
use crate::nearest::{AveragePath, Cursor};
use crate::params::TrainingParams;
use crate::training::DT_TOLERANCE;

/// The answer of one axis's model to one query, before the policy's limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Query {
    /// The model's force (N), not clamped.
    pub force: f64,
    /// Index of `s_min` in `s_av` (Eq. 9).
    pub nearest: usize,
    /// Distance of the query to `s_min` in z-units of `s_d`.
    pub distance: f64,
    /// Whether the model had an active receptive field at the query (always for LR and
    /// GWDL; LWR and LWPR at the query, DLWR's Δπ at `s' − s_min`).
    pub supported: bool,
}

/// The fitted policy of one axis: maps an Eq. 14 input to a force.
#[derive(Clone, Debug, Serialize)]
#[serde(into = "AxisPolicyData")]
pub struct AxisPolicy {
    axis: String,
    model: AxisModel,
    path: AveragePath,
    /// GWDL's `wᵀ[s_av,i, 1]` and DLWR's `π(s_av,i)` for every point i of `s_av`: Eqs. 10
    /// and 13 only ever evaluate these terms at `s_min`, a point of `s_av`, so they are
    /// computed once (derived, never stored in model files).
    at_path: Vec<f64>,
}

regress::checked_deserialize!(AxisPolicy, AxisPolicyData);

/// The serialized form of [`AxisPolicy`]: the derived table is rebuilt on load.
#[derive(Clone, Serialize, Deserialize)]
struct AxisPolicyData {
    axis: String,
    model: AxisModel,
    path: AveragePath,
}

impl TryFrom<AxisPolicyData> for AxisPolicy {
    type Error = String;
    fn try_from(d: AxisPolicyData) -> std::result::Result<Self, String> {
        // A crafted file whose parts disagree is an error here, before the model is
        // evaluated along the path.
        Self::new(d.axis, d.model, d.path).map_err(|e| e.to_string())
    }
}

impl From<AxisPolicy> for AxisPolicyData {
    fn from(p: AxisPolicy) -> Self {
        Self { axis: p.axis, model: p.model, path: p.path }
    }
}

impl AxisPolicy {
    /// [`TaskPolicy::set_lwpr_cutoff`] on this axis (an LWPR axis has no derived table to
    /// rebuild: only GWDL and DLWR keep one).
    fn set_lwpr_cutoff(&mut self, cutoff: f64) -> Result<()> {
        let AxisModel::Lwpr(model) = &mut self.model else {
            return Err(Error::InvalidParameter {
                name: crate::option_key::OptionKey::Cutoff.name(),
                value: cutoff.to_string(),
                reason: format!("axis `{}` is not an LWPR model", self.axis),
            });
        };
        model.set_cutoff(cutoff).map_err(|source| Error::Regress {
            axis: self.axis.clone(),
            what: "lwpr",
            source,
        })
    }

    /// The policy of axis `axis` from a fitted model and the average trajectory of its
    /// training data; an error when the model does not take the path's number of inputs.
    pub fn new(axis: String, model: AxisModel, path: AveragePath) -> Result<Self> {
        if !model.has_inputs(path.n_inputs()) {
            return Err(Error::DimensionMismatch {
                what: "inputs of the axis model vs its average path".into(),
                expected: path.n_inputs(),
                found: model.n_inputs(),
            });
        }
        let at_path = match &model {
            AxisModel::Gwdl { w, .. } => {
                (0..path.len()).map(|i| w.predict(path.point(i))).collect()
            }
            AxisModel::Dlwr { pi, .. } => {
                (0..path.len()).map(|i| pi.predict(path.point(i))).collect()
            }
            _ => Vec::new(),
        };
        Ok(Self { axis, model, path, at_path })
    }
    /// The axis name.
    pub fn axis(&self) -> &str {
        &self.axis
    }
    /// The fitted model.
    pub fn model(&self) -> &AxisModel {
        &self.model
    }
    /// `s_av` with its search structure and the standardizer of `s_d`.
    pub fn average_path(&self) -> &AveragePath {
        &self.path
    }
    /// Number of inputs p.
    pub fn n_inputs(&self) -> usize {
        self.path.n_inputs()
    }

    /// The model's force at `s` with `s_min` = point `i` of `s_av`, and whether the model
    /// had support there.
    #[inline]
    fn force_at(&self, s: &[f64], i: usize) -> (f64, bool) {
        match &self.model {
            AxisModel::Lr(m) => (m.predict(s), true),
            AxisModel::Lwr(m) => {
                let e = m.evaluate(s);
                (e.value, e.supported)
            }
            AxisModel::Lwpr(m) => {
                let e = m.evaluate(s);
                (e.value, e.supported)
            }
            AxisModel::Gwdl { dw, .. } => {
                // Eq. 10 with both vectors augmented: wᵀ[s_min, 1] + Δwᵀ[s' − s_min, 0].
                let smin = self.path.point(i);
                let mut delta = 0.0;
                for k in 0..smin.len() {
                    delta += dw.slopes()[k] * (s[k] - smin[k]);
                }
                (self.at_path[i] + delta, true)
            }
            AxisModel::Dlwr { dpi, .. } => {
                // Eq. 13: π(s_min) + Δπ(s' − s_min).
                let smin = self.path.point(i);
                let mut d = [0.0; MAX_INPUTS];
                for k in 0..smin.len() {
                    d[k] = s[k] - smin[k];
                }
                let e = dpi.evaluate(&d[..smin.len()]);
                (self.at_path[i] + e.value, e.supported)
            }
        }
    }

    fn check_input(&self, s: &[f64]) -> Result<()> {
        if s.len() != self.n_inputs() {
            return Err(Error::DimensionMismatch {
                what: format!("inputs of axis `{}`'s policy", self.axis),
                expected: self.n_inputs(),
                found: s.len(),
            });
        }
        match s.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(Error::NonFiniteInput { index, value: s[index] }),
            None => Ok(()),
        }
    }

    fn finite(&self, q: Query) -> Result<Query> {
        if q.force.is_finite() {
            Ok(q)
        } else {
            Err(Error::NonFiniteForce { axis: self.axis.clone(), value: q.force })
        }
    }

    /// The model's answer at input `s` (exact Eq. 9 search), after checking that `s` has
    /// [`Self::n_inputs`] finite values; a non-finite answer is an error. Allocation-free.
    pub fn predict(&self, s: &[f64]) -> Result<Query> {
        self.check_input(s)?;
        let i = self.path.nearest(s);
        let (force, supported) = self.force_at(s, i);
        self.finite(Query { force, nearest: i, distance: self.path.z_distance(s, i), supported })
    }

    /// [`Self::predict`] with the Eq. 9 search started from the cursor's previous answer
    /// (the same answer, faster along a trajectory). Allocation-free.
    pub fn predict_tracked(&self, s: &[f64], cursor: &mut Cursor) -> Result<Query> {
        self.check_input(s)?;
        self.finite(self.query_tracked_unchecked(s, cursor))
    }

    /// The force at `s`, unchecked: `s.len()` must be [`Self::n_inputs`] (otherwise this
    /// panics) and finite (otherwise the force is NaN or meaningless). The fast path for
    /// inputs already checked; see [`Self::predict`].
    pub fn predict_unchecked(&self, s: &[f64]) -> f64 {
        let i = if self.model.method().uses_nearest() { self.path.nearest(s) } else { 0 };
        self.force_at(s, i).0
    }

    /// [`Self::predict_unchecked`] with a tracked Eq. 9 search. Allocation-free.
    pub fn predict_tracked_unchecked(&self, s: &[f64], cursor: &mut Cursor) -> f64 {
        let i = if self.model.method().uses_nearest() {
            self.path.nearest_tracked(s, cursor)
        } else {
            0
        };
        self.force_at(s, i).0
    }

    /// Force, `s_min`, distance and support, tracked and unchecked (see
    /// [`Self::predict_unchecked`]). Allocation-free.
    pub fn query_tracked_unchecked(&self, s: &[f64], cursor: &mut Cursor) -> Query {
        let i = self.path.nearest_tracked(s, cursor);
        self.query_at(s, i)
    }

    /// The query at `s` with `s_min` = point `i` of `s_av` (`i` in range).
    fn query_at(&self, s: &[f64], i: usize) -> Query {
        let (force, supported) = self.force_at(s, i);
        Query { force, nearest: i, distance: self.path.z_distance(s, i), supported }
    }
}

/// What a task policy gives for one axis at one query: the force to command and whether
/// to trust it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisOutput {
    /// The force to command (N): the model's force clamped to the policy's limit. Always
    /// finite.
    pub force: f64,
    /// The model's force before the clamp (N).
    pub model_force: f64,
    /// Distance of the query to the demonstrated data (to `s_min`, z-units of `s_d`).
    pub distance: f64,
    /// Index of `s_min` in `s_av`.
    pub nearest: usize,
    /// Whether the force can be trusted, and if not, why.
    pub status: Status,
}

/// A force profile along a desired trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceProfile {
    /// Axis names (the policy's order).
    pub axes: Vec<String>,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// `force[axis][k]` (N), clamped to the policy's force limit.
    pub force: Vec<Vec<f64>>,
    /// `distance[axis][k]`: distance of the query to `s_min` in z-units of `s_d`.
    pub distance: Vec<Vec<f64>>,
    /// `nearest[axis][k]`: Eq. 9's answer, the index of `s_min` in the axis's `s_av`.
    pub nearest: Vec<Vec<usize>>,
    /// `status[axis][k]`: whether to trust the force.
    pub status: Vec<Vec<Status>>,
}

impl ForceProfile {
    /// Per axis, how many queries have every flag of `flag` raised.
    pub fn count(&self, flag: Status) -> Vec<usize> {
        self.status.iter().map(|s| s.iter().filter(|s| s.contains(flag)).count()).collect()
    }

    /// Per axis, how many queries pass the trust gate ([`Status::trusted`]).
    pub fn trusted(&self) -> Vec<usize> {
        self.status.iter().map(|s| s.iter().filter(|s| s.trusted()).count()).collect()
    }

    /// The profile as a table `t, f_<axis>…, dist_<axis>…, status_<axis>…,
    /// trusted_<axis>…` (the status as its [`Status::bits`], the gate
    /// [`Status::trusted`] as 1 or 0).
    pub fn table(&self) -> motion::Table {
        let mut headers = vec!["t".to_string()];
        let mut cols = vec![self.t.clone()];
        for (a, f) in self.axes.iter().zip(&self.force) {
            headers.push(format!("f_{a}"));
            cols.push(f.clone());
        }
        for (a, d) in self.axes.iter().zip(&self.distance) {
            headers.push(format!("dist_{a}"));
            cols.push(d.clone());
        }
        for (a, s) in self.axes.iter().zip(&self.status) {
            headers.push(format!("status_{a}"));
            cols.push(s.iter().map(|s| f64::from(s.bits())).collect());
        }
        for (a, s) in self.axes.iter().zip(&self.status) {
            headers.push(format!("trusted_{a}"));
            cols.push(s.iter().map(|s| f64::from(u8::from(s.trusted()))).collect());
        }
        motion::Table::new(headers, cols).expect("columns of one profile have equal lengths")
    }
}

/// What a task policy is: what it learned, and the run-time limits kept apart from it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct Payload {
    pub(crate) training: TrainingParams,
    pub(crate) limits: Limits,
    pub(crate) layout: InputLayout,
    pub(crate) dt: f64,
    /// Per axis, per input: `(min, max)` over `s_d` without its outliers.
    pub(crate) ranges: Vec<Vec<(f64, f64)>>,
    /// Per axis: `(min, max)` of the demonstrated forces without their outliers.
    pub(crate) force_ranges: Vec<(f64, f64)>,
    /// Per axis: the distance threshold calibrated on the demonstrations (z-units; see
    /// [`TaskPolicy::calibrated_distance_thresholds`]).
    pub(crate) distance_thresholds: Vec<f64>,
    pub(crate) demonstrations: usize,
    pub(crate) points: usize,
    pub(crate) axes: Vec<AxisPolicy>,
}

/// One fitted policy per axis, with the Eq. 14 layout, what the policy expects of a
/// desired trajectory (axis names, Δt, derivative mode), the demonstrated ranges, and the
/// run-time [`Limits`].
///
/// Serde serializes the whole policy (to embed one in a configuration) and checks it on
/// deserialization as a model file is checked; the versioned model file is
/// [`TaskPolicy::save`] / [`TaskPolicy::load`].
#[derive(Clone, Debug, Serialize)]
#[serde(into = "Payload")]
pub struct TaskPolicy {
    pub(crate) p: Payload,
}

regress::checked_deserialize!(TaskPolicy, Payload);

impl TryFrom<Payload> for TaskPolicy {
    type Error = String;
    fn try_from(p: Payload) -> std::result::Result<Self, String> {
        let policy = Self { p };
        policy.validate()?;
        Ok(policy)
    }
}

impl From<TaskPolicy> for Payload {
    fn from(t: TaskPolicy) -> Self {
        t.p
    }
}

/// What [`TaskPolicy::step`] keeps between control-loop steps: one Eq. 9 cursor per axis
/// and the outputs of the last step. Make one per loop with [`TaskPolicy::step_state`];
/// [`StepState::reset`] it when the motion jumps.
#[derive(Clone, Debug)]
pub struct StepState {
    cursors: Vec<Cursor>,
    out: Vec<AxisOutput>,
}

impl StepState {
    /// Forgets the cursors (the next step searches from scratch).
    pub fn reset(&mut self) {
        self.cursors.iter_mut().for_each(Cursor::reset);
    }
    /// The outputs of the last step, one per axis.
    pub fn outputs(&self) -> &[AxisOutput] {
        &self.out
    }
}

impl TaskPolicy {
    /// The method.
    pub fn method(&self) -> Method {
        self.p.training.method.method()
    }
    /// What it was trained with.
    pub fn training(&self) -> &TrainingParams {
        &self.p.training
    }
    /// Axis names, in order.
    pub fn axes(&self) -> &[String] {
        self.p.layout.axes()
    }
    /// The Eq. 14 layout.
    pub fn layout(&self) -> &InputLayout {
        &self.p.layout
    }
    /// Sample step of the training data (s); desired trajectories must match it.
    pub fn dt(&self) -> f64 {
        self.p.dt
    }
    /// Where the training inputs' velocities and accelerations came from; read desired
    /// trajectories the same way.
    pub fn derivatives(&self) -> DerivativeMode {
        self.p.training.derivatives
    }
    /// Per axis, per input: `(min, max)` over the training inputs `s_d` without their
    /// outliers (the values inside `motion::outlier_fence`): an input outside is
    /// [`Status::OUT_OF_RANGE`].
    pub fn training_ranges(&self) -> &[Vec<(f64, f64)>] {
        &self.p.ranges
    }
    /// Per axis: `(min, max)` of the demonstrated forces (N) without their outliers (the
    /// forces inside `motion::outlier_fence`), the span [`crate::ForceLimit::Margin`]
    /// widens.
    pub fn force_ranges(&self) -> &[(f64, f64)] {
        &self.p.force_ranges
    }
    /// Per axis: the distance threshold calibrated when the policy was fitted, in z-units
    /// of the training inputs: for each demonstration left out, the distance of its
    /// inputs to the nearest point of the average of the others (Eq. 9), and the largest
    /// of these. The threshold [`Limits::distance_threshold`] `None` uses.
    pub fn calibrated_distance_thresholds(&self) -> &[f64] {
        &self.p.distance_thresholds
    }
    /// The distance threshold of axis `i` under the current limits (z-units).
    pub fn distance_threshold(&self, i: usize) -> Result<f64> {
        self.axis(i)?;
        Ok(self.threshold_of(i))
    }
    #[inline]
    fn threshold_of(&self, i: usize) -> f64 {
        self.p.limits.distance_threshold.unwrap_or(self.p.distance_thresholds[i])
    }
    /// Number of demonstrations K and aligned points N the policy was fitted on.
    pub fn training_size(&self) -> (usize, usize) {
        (self.p.demonstrations, self.p.points)
    }
    /// The policy of axis `i`; an error past the last axis.
    pub fn axis(&self, i: usize) -> Result<&AxisPolicy> {
        self.p.axes.get(i).ok_or(Error::NoSuchAxis { index: i, count: self.p.axes.len() })
    }
    /// The policies of every axis, in order.
    pub fn axis_policies(&self) -> &[AxisPolicy] {
        &self.p.axes
    }
    /// The run-time limits.
    pub fn limits(&self) -> &Limits {
        &self.p.limits
    }
    /// Replaces the prediction cutoff of an LWPR policy ([`crate::LwprOptions::cutoff`], in
    /// [0, 1)) on every axis, recorded with its options. The cutoff acts on predictions
    /// only, so the policy is the one fitting with that cutoff gives, without retraining.
    /// An error for any other method.
    pub fn set_lwpr_cutoff(&mut self, cutoff: f64) -> Result<()> {
        let crate::params::MethodParams::Lwpr(options) = &self.p.training.method else {
            return Err(Error::InvalidParameter {
                name: crate::option_key::OptionKey::Cutoff.name(),
                value: cutoff.to_string(),
                reason: format!("{} has no prediction cutoff: only lwpr does", self.method()),
            });
        };
        let options = options.cutoff(cutoff);
        options.check_cutoff()?;
        let mut axes = self.p.axes.clone();
        for axis in &mut axes {
            axis.set_lwpr_cutoff(cutoff)?;
        }
        self.p.axes = axes;
        self.p.training.method = crate::params::MethodParams::Lwpr(options);
        Ok(())
    }

    /// Replaces the run-time limits after checking them; the fitted model is untouched.
    pub fn set_limits(&mut self, limits: Limits) -> Result<()> {
        limits.check()?;
        self.p.limits = limits;
        Ok(())
    }
    /// The force interval of axis `i` under the current limits (N).
    pub fn force_bounds(&self, i: usize) -> Result<(f64, f64)> {
        self.axis(i)?;
        Ok(self.p.limits.force.bounds(self.p.force_ranges[i]))
    }

    /// Checks a desired trajectory against what the policy expects: every axis present
    /// (matched by name), Δt equal to 1e-3 relative. Gives, per policy axis, the
    /// trajectory's axis index.
    pub fn check_desired(&self, desired: &Trajectory) -> Result<Vec<usize>> {
        let map = self.p.layout.axis_map(desired.axes())?;
        if (desired.dt() / self.p.dt - 1.0).abs() > DT_TOLERANCE {
            return Err(Error::DtMismatch {
                index: None,
                expected: self.p.dt,
                found: desired.dt(),
            });
        }
        Ok(map)
    }

    /// Applies the limits to one axis's query.
    #[inline]
    fn limit(&self, i: usize, s: &[f64], q: Query) -> Result<AxisOutput> {
        let pol = &self.p.axes[i];
        if !q.force.is_finite() {
            return Err(Error::NonFiniteForce { axis: pol.axis.clone(), value: q.force });
        }
        let limits = &self.p.limits;
        let threshold = self.threshold_of(i);
        let mut status = Status::INSIDE;
        if q.distance.is_nan() || q.distance > threshold {
            status |= Status::FAR;
        }
        if !q.supported {
            status |= Status::NO_SUPPORT;
        }
        if s.iter().zip(&self.p.ranges[i]).any(|(v, (lo, hi))| v < lo || v > hi) {
            status |= Status::OUT_OF_RANGE;
        }
        if limits.outside_data == OutsideData::Error && status.is_outside_data() {
            return Err(Error::OutsideData {
                axis: pol.axis.clone(),
                status,
                distance: q.distance,
                threshold,
            });
        }
        let (lo, hi) = limits.force.bounds(self.p.force_ranges[i]);
        let force = q.force.clamp(lo, hi);
        if force != q.force {
            status |= Status::CLAMPED;
        }
        Ok(AxisOutput {
            force,
            model_force: q.force,
            distance: q.distance,
            nearest: q.nearest,
            status,
        })
    }

    /// The force profile along `desired` (its velocities and accelerations as given; read
    /// it with [`Self::derivatives`]): per axis and sample, the limited force, the distance
    /// to the demonstrated data and the [`Status`]. A non-finite sample or force is an
    /// error naming the axis.
    pub fn force_profile(&self, desired: &Trajectory) -> Result<ForceProfile> {
        self.profile(desired, None)
    }

    /// The Eq. 9 answers along `desired`, per axis: the index of `s_min` that
    /// [`TaskPolicy::force_profile`]'s tracked search finds at each sample.
    pub(crate) fn nearest_along(&self, desired: &Trajectory) -> Result<Vec<Vec<usize>>> {
        let map = self.check_desired(desired)?;
        let mut rows = Vec::new();
        Ok((0..self.p.axes.len())
            .map(|i| {
                rows.clear();
                self.p.layout.rows_of(i, desired, &map, &mut rows);
                let pol = &self.p.axes[i];
                let mut cursor = Cursor::default();
                rows.chunks_exact(pol.n_inputs())
                    .map(|s| pol.path.nearest_tracked(s, &mut cursor))
                    .collect()
            })
            .collect())
    }

    /// Whether Eq. 9's search along any desired trajectory gives `other`'s answers: the
    /// same input layout and, axis by axis, the same average path (points, metric and
    /// standardizer).
    pub(crate) fn searches_like(&self, other: &TaskPolicy) -> bool {
        std::ptr::eq(self, other)
            || (self.p.layout == other.p.layout
                && self.p.axes.len() == other.p.axes.len()
                && self.p.axes.iter().zip(&other.p.axes).all(|(a, b)| a.path == b.path))
    }

    /// [`TaskPolicy::force_profile`] with Eq. 9's answers given: `nearest` from
    /// [`TaskPolicy::nearest_along`] of a policy fitted on the same training set with the
    /// same nearest-point metric (so with the same average paths), on the same `desired`.
    pub(crate) fn force_profile_given_nearest(
        &self,
        desired: &Trajectory,
        nearest: &[Vec<usize>],
    ) -> Result<ForceProfile> {
        self.profile(desired, Some(nearest))
    }

    fn profile(
        &self,
        desired: &Trajectory,
        nearest: Option<&[Vec<usize>]>,
    ) -> Result<ForceProfile> {
        let map = self.check_desired(desired)?;
        let n = desired.len();
        if let Some(nearest) = nearest {
            let points = |i: usize| self.p.axes[i].path.len();
            if nearest.len() != self.p.axes.len()
                || nearest
                    .iter()
                    .enumerate()
                    .any(|(i, a)| a.len() != n || a.iter().any(|&k| k >= points(i)))
            {
                return Err(Error::DimensionMismatch {
                    what: "given Eq. 9 answers".into(),
                    expected: n,
                    found: nearest.first().map_or(0, Vec::len),
                });
            }
        }
        let mut prof = ForceProfile {
            axes: self.axes().to_vec(),
            t: desired.t().to_vec(),
            force: Vec::with_capacity(self.p.axes.len()),
            distance: Vec::with_capacity(self.p.axes.len()),
            nearest: Vec::with_capacity(self.p.axes.len()),
            status: Vec::with_capacity(self.p.axes.len()),
        };
        let mut rows = Vec::new();
        for (i, pol) in self.p.axes.iter().enumerate() {
            rows.clear();
            self.p.layout.rows_of(i, desired, &map, &mut rows);
            let p = pol.n_inputs();
            let (mut f, mut d, mut st) =
                (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
            let mut near = Vec::with_capacity(n);
            let mut cursor = Cursor::default();
            for (j, s) in rows.chunks_exact(p).enumerate() {
                let q = match nearest {
                    Some(nearest) => pol.query_at(s, nearest[i][j]),
                    None => pol.query_tracked_unchecked(s, &mut cursor),
                };
                let out = self.limit(i, s, q)?;
                f.push(out.force);
                d.push(out.distance);
                near.push(out.nearest);
                st.push(out.status);
            }
            prof.force.push(f);
            prof.distance.push(d);
            prof.nearest.push(near);
            prof.status.push(st);
        }
        Ok(prof)
    }

    /// A fresh [`StepState`] for this policy's axes.
    pub fn step_state(&self) -> StepState {
        let na = self.p.axes.len();
        StepState { cursors: vec![Cursor::default(); na], out: vec![AxisOutput::default(); na] }
    }

    /// One control-loop step: the state of every axis (policy order; `x`, `v`, `a` one
    /// value per axis) → one [`AxisOutput`] per axis, a force always finite and within the
    /// limits, with the status that says whether to trust it.
    ///
    /// Pass the state the policy should act on: the *desired* state of the motion to
    /// generalize to, as the training inputs were demonstrated states along a motion (see
    /// docs/methods.md, "Inside a control loop"); a measured state works too, with its
    /// derivatives from a causal estimator such as [`motion::CausalDerivatives`].
    /// Allocation-free. A non-finite state, a non-finite model force or (with
    /// [`OutsideData::Error`]) a query outside the data is an error naming the axis.
    pub fn step<'s>(
        &self,
        x: &[f64],
        v: &[f64],
        a: &[f64],
        state: &'s mut StepState,
    ) -> Result<&'s [AxisOutput]> {
        let na = self.p.axes.len();
        for (what, len) in [
            ("positions", x.len()),
            ("velocities", v.len()),
            ("accelerations", a.len()),
            ("cursors of the step state", state.cursors.len()),
        ] {
            if len != na {
                return Err(Error::DimensionMismatch {
                    what: what.into(),
                    expected: na,
                    found: len,
                });
            }
        }
        for (channel, vals) in [("x", x), ("v", v), ("a", a)] {
            if let Some(k) = vals.iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFiniteState {
                    axis: self.axes()[k].clone(),
                    channel,
                    value: vals[k],
                });
            }
        }
        for (i, pol) in self.p.axes.iter().enumerate() {
            let mut buf = [0.0; MAX_INPUTS];
            let s = &mut buf[..pol.n_inputs()];
            self.p.layout.fill_state(i, x, v, a, s);
            let q = pol.query_tracked_unchecked(s, &mut state.cursors[i]);
            state.out[i] = self.limit(i, s, q)?;
        }
        Ok(&state.out)
    }

    pub(crate) fn validate(&self) -> std::result::Result<(), String> {
        let p = &self.p;
        p.training.method.check().map_err(|e| e.to_string())?;
        p.limits.check().map_err(|e| e.to_string())?;
        p.layout.validate()?;
        let na = p.layout.axes().len();
        if p.axes.len() != na
            || p.ranges.len() != na
            || p.force_ranges.len() != na
            || p.distance_thresholds.len() != na
        {
            return Err(format!(
                "{na} axes in the layout, {} policies, {} input ranges, {} force ranges, {} \
                 distance thresholds",
                p.axes.len(),
                p.ranges.len(),
                p.force_ranges.len(),
                p.distance_thresholds.len()
            ));
        }
        if let Some(i) = p.distance_thresholds.iter().position(|z| !(z.is_finite() && *z >= 0.0)) {
            return Err(format!(
                "axis {i}: distance threshold {} is not a finite distance ≥ 0",
                p.distance_thresholds[i]
            ));
        }
        if !(p.dt.is_finite() && p.dt > 0.0) {
            return Err(format!("sample step {} s", p.dt));
        }
        if p.training.coupling != *p.layout.coupling() {
            return Err("the layout's coupling differs from the training parameters'".into());
        }
        for (i, ax) in p.axes.iter().enumerate() {
            let n_in = p.layout.n_inputs(i);
            if ax.axis != p.layout.axes()[i] {
                return Err(format!("axis {i}: policy of axis `{}`", ax.axis));
            }
            if ax.model.method() != self.method() {
                return Err(format!("axis {i}: model of method {}", ax.model.method()));
            }
            if ax.path.n_inputs() != n_in || !ax.model.has_inputs(n_in) || p.ranges[i].len() != n_in
            {
                return Err(format!("axis {i}: parts disagree on the input count {n_in}"));
            }
            let ordered = |&(lo, hi): &(f64, f64)| lo.is_finite() && hi.is_finite() && lo <= hi;
            if !p.ranges[i].iter().all(ordered) || !ordered(&p.force_ranges[i]) {
                return Err(format!("axis {i}: a range is not finite or not ordered"));
            }
        }
        Ok(())
    }
}
