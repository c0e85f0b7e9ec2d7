//! Fitted policies: [`AxisPolicy`] (one axis, allocation-free prediction) and
//! [`TaskPolicy`] (every axis, force profiles, checks, model files).

use std::path::Path;

use motion::{Demonstration, DerivativeMode, SavitzkyGolay, Trajectory};
use rayon::prelude::*;
use regress::Predict;
use serde::{Deserialize, Serialize};

use crate::error::{Error, ModelFileError, Result};
use crate::inputs::{InputLayout, MAX_INPUTS};
use crate::methods::{AxisModel, FitAxis, FitOptions, Method};
use crate::nearest::{AveragePath, Cursor};
use crate::training::{DT_TOLERANCE, TrainingSet};

/// The answer to one query of an axis policy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Query {
    /// The predicted force (N), not clamped.
    pub force: f64,
    /// Index of `s_min` in `s_av` (Eq. 9).
    pub nearest: usize,
    /// Distance of the query to `s_min` in z-units of `s_d`.
    pub distance: f64,
}

/// The fitted policy of one axis: maps an Eq. 14 input to a force.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "AxisPolicyData", into = "AxisPolicyData")]
pub struct AxisPolicy {
    model: AxisModel,
    path: AveragePath,
    /// GWDL's `wᵀ[s_av,i, 1]` and DLWR's `π(s_av,i)` for every point i of `s_av`: Eqs. 10
    /// and 13 only ever evaluate these terms at `s_min`, a point of `s_av`, so they are
    /// computed once (derived, never stored in model files).
    at_path: Vec<f64>,
}

/// The serialized form of [`AxisPolicy`]: the derived table is rebuilt on load.
#[derive(Clone, Serialize, Deserialize)]
struct AxisPolicyData {
    model: AxisModel,
    path: AveragePath,
}

impl TryFrom<AxisPolicyData> for AxisPolicy {
    type Error = String;
    fn try_from(d: AxisPolicyData) -> std::result::Result<Self, String> {
        // A crafted file whose parts disagree is an error here, before the model is
        // evaluated along the path.
        Self::new(d.model, d.path).map_err(|e| e.to_string())
    }
}

impl From<AxisPolicy> for AxisPolicyData {
    fn from(p: AxisPolicy) -> Self {
        Self { model: p.model, path: p.path }
    }
}

impl AxisPolicy {
    /// A policy from a fitted model and the average trajectory of its training data; an
    /// error when the model does not take the path's number of inputs.
    pub fn new(model: AxisModel, path: AveragePath) -> Result<Self> {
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
        Ok(Self { model, path, at_path })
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

    #[inline]
    fn force_at(&self, s: &[f64], i: usize) -> f64 {
        match &self.model {
            AxisModel::Lr(m) => m.predict(s),
            AxisModel::Lwr(m) => m.predict(s),
            AxisModel::Lwpr(m) => m.predict(s),
            AxisModel::Gwdl { dw, .. } => {
                // Eq. 10 with both vectors augmented: wᵀ[s_min, 1] + Δwᵀ[s' − s_min, 0].
                let smin = self.path.point(i);
                let mut delta = 0.0;
                for k in 0..smin.len() {
                    delta += dw.slopes[k] * (s[k] - smin[k]);
                }
                self.at_path[i] + delta
            }
            AxisModel::Dlwr { dpi, .. } => {
                // Eq. 13: π(s_min) + Δπ(s' − s_min).
                let smin = self.path.point(i);
                let mut d = [0.0; MAX_INPUTS];
                for k in 0..smin.len() {
                    d[k] = s[k] - smin[k];
                }
                self.at_path[i] + dpi.predict(&d[..smin.len()])
            }
        }
    }

    /// The force at input `s` (`s.len() == n_inputs()`, unchecked: see
    /// [`Self::predict_checked`]). Allocation-free; GWDL and DLWR search `s_min` exactly.
    pub fn predict(&self, s: &[f64]) -> f64 {
        let i = if self.model.method().uses_nearest() { self.path.nearest(s) } else { 0 };
        self.force_at(s, i)
    }

    /// The same value as [`Self::predict`], with the Eq. 9 search started from the
    /// cursor's previous answer (faster along a trajectory). Allocation-free.
    pub fn predict_tracked(&self, s: &[f64], cursor: &mut Cursor) -> f64 {
        let i = if self.model.method().uses_nearest() {
            self.path.nearest_tracked(s, cursor)
        } else {
            0
        };
        self.force_at(s, i)
    }

    /// Force, `s_min` and distance to the data, tracked. Allocation-free.
    pub fn evaluate_tracked(&self, s: &[f64], cursor: &mut Cursor) -> Query {
        let i = self.path.nearest_tracked(s, cursor);
        Query { force: self.force_at(s, i), nearest: i, distance: self.path.z_distance(s, i) }
    }

    /// [`Self::predict`] after checking the length and finiteness of `s`.
    pub fn predict_checked(&self, s: &[f64]) -> Result<f64> {
        if s.len() != self.n_inputs() {
            return Err(Error::DimensionMismatch {
                what: "policy input".into(),
                expected: self.n_inputs(),
                found: s.len(),
            });
        }
        if let Some(k) = s.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFiniteInput {
                axis: String::new(),
                input: format!("#{k}"),
                value: s[k],
            });
        }
        Ok(self.predict(s))
    }
}

/// A force profile along a desired trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceProfile {
    /// Axis names (the policy's order).
    pub axes: Vec<String>,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// `force[axis][k]` (N), clamped to ±clamp.
    pub force: Vec<Vec<f64>>,
    /// `distance[axis][k]`: distance of the query to `s_min` in z-units of `s_d`.
    pub distance: Vec<Vec<f64>>,
    /// Per axis: queries with a distance above the threshold (extrapolation).
    pub flagged: Vec<usize>,
    /// Per axis: queries whose force was clamped.
    pub clamped: Vec<usize>,
    /// Per axis: queries with some input outside the training range `[min, max]` of `s_d`.
    pub out_of_range: Vec<usize>,
}

impl ForceProfile {
    /// The profile as a table `t, f_<axis>…, dist_<axis>…`.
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
        motion::Table::new(headers, cols).expect("columns of one profile have equal lengths")
    }
}

/// What a policy file holds after its header.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Payload {
    options: FitOptions,
    layout: InputLayout,
    dt: f64,
    /// Per axis, per input: `(min, max)` over `s_d`.
    ranges: Vec<Vec<(f64, f64)>>,
    demonstrations: usize,
    points: usize,
    axes: Vec<AxisPolicy>,
}

/// One fitted policy per axis, with the Eq. 14 layout and what the policy expects of a
/// desired trajectory (axis names, Δt, derivative mode, training ranges).
#[derive(Clone, Debug)]
pub struct TaskPolicy {
    p: Payload,
}

/// The first bytes of a policy file.
pub const MAGIC: [u8; 8] = *b"FGPOLICY";
/// The policy file format version this build writes and reads.
pub const FORMAT_VERSION: u16 = 1;
/// Header: magic (8), version (2, LE), method tag (1), payload length (8, LE),
/// payload checksum (8, LE; FNV-1a 64).
const HEADER: usize = 8 + 2 + 1 + 8 + 8;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Fits a task policy from K ≥ 2 demonstrations already on one timeline (equal lengths,
/// same axes, same Δt). Their velocities and accelerations are used as they are;
/// `opts.derivatives` is recorded for reading desired trajectories.
pub fn fit(aligned: &[Demonstration], opts: &FitOptions) -> Result<TaskPolicy> {
    opts.validate()?;
    let set = TrainingSet::new(aligned, &opts.coupling)?;
    fit_set(&set, opts)
}

/// Fits a task policy from a prepared [`TrainingSet`].
pub fn fit_set(set: &TrainingSet, opts: &FitOptions) -> Result<TaskPolicy> {
    opts.validate()?;
    fit_set_with(set, opts, opts.method.fitter(opts).as_ref())
}

/// [`fit_set`] with the per-axis fitter given (a variant of `opts.method`, whose tag
/// the model file records).
pub(crate) fn fit_set_with(
    set: &TrainingSet,
    opts: &FitOptions,
    fitter: &dyn FitAxis,
) -> Result<TaskPolicy> {
    opts.validate()?;
    let axes: Vec<AxisPolicy> = (0..set.axes.len())
        .into_par_iter()
        .map(|i| {
            let a = &set.axes[i];
            let model = fitter.fit_axis(set, i)?;
            let st = regress::Standardizer::fit(a.s.as_mat()).map_err(|source| Error::Regress {
                axis: set.layout.axes()[i].clone(),
                what: "standardizer",
                source,
            })?;
            let path =
                AveragePath::new(a.s_av.data.clone(), a.s.cols, opts.nearest, st.mean, st.scale)
                    .map_err(|reason| Error::InvalidOption {
                        name: "average trajectory".into(),
                        value: set.layout.axes()[i].clone(),
                        reason,
                    })?;
            AxisPolicy::new(model, path)
        })
        .collect::<Result<_>>()?;
    let ranges = set
        .axes
        .iter()
        .map(|a| {
            (0..a.s.cols)
                .map(|c| {
                    (0..a.s.rows)
                        .map(|r| a.s.row(r)[c])
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                            (lo.min(v), hi.max(v))
                        })
                })
                .collect()
        })
        .collect();
    Ok(TaskPolicy {
        p: Payload {
            options: opts.clone(),
            layout: set.layout.clone(),
            dt: set.dt,
            ranges,
            demonstrations: set.k,
            points: set.n,
            axes,
        },
    })
}

/// Fits from raw demonstrations: derivatives per `opts.derivatives` on each
/// demonstration's own time base, then alignment onto `reference`'s timeline
/// ([`align::align_demonstrations`] with its default options), then [`fit`].
pub fn fit_raw(
    demos: &[Demonstration],
    reference: align::Reference,
    opts: &FitOptions,
) -> Result<(TaskPolicy, align::Aligned)> {
    opts.validate()?;
    if demos.len() < 2 {
        return Err(Error::TooFewDemonstrations { found: demos.len(), required: 2 });
    }
    let sg = SavitzkyGolay::default();
    let prepared: Vec<Demonstration> = demos
        .iter()
        .map(|d| d.clone().with_derivatives(opts.derivatives, &sg))
        .collect::<std::result::Result<_, _>>()?;
    let aligned =
        align::align_demonstrations(&prepared, reference, &align::AlignOptions::default())
            .map_err(|e| Error::Align(e.to_string()))?;
    let policy = fit(&aligned.demonstrations, opts)?;
    Ok((policy, aligned))
}

impl TaskPolicy {
    /// The method.
    pub fn method(&self) -> Method {
        self.p.options.method
    }
    /// The options it was fitted with.
    pub fn options(&self) -> &FitOptions {
        &self.p.options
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
        self.p.options.derivatives
    }
    /// Per axis, per input: `(min, max)` over the training inputs `s_d`.
    pub fn training_ranges(&self) -> &[Vec<(f64, f64)>] {
        &self.p.ranges
    }
    /// Number of demonstrations K and aligned points N the policy was fitted on.
    pub fn training_size(&self) -> (usize, usize) {
        (self.p.demonstrations, self.p.points)
    }
    /// The policy of axis `i`.
    pub fn axis(&self, i: usize) -> &AxisPolicy {
        &self.p.axes[i]
    }
    /// Sets the output clamp (N).
    pub fn set_clamp(&mut self, clamp: f64) -> Result<()> {
        let mut o = self.p.options.clone();
        o.clamp = clamp;
        o.validate()?;
        self.p.options = o;
        Ok(())
    }
    /// Sets the distance threshold (z-units) above which queries are flagged.
    pub fn set_distance_threshold(&mut self, threshold: f64) -> Result<()> {
        let mut o = self.p.options.clone();
        o.distance_threshold = threshold;
        o.validate()?;
        self.p.options = o;
        Ok(())
    }

    /// Checks a desired trajectory against what the policy expects: every axis present
    /// (matched by name), Δt equal to 1e-3 relative.
    pub fn check_desired(&self, desired: &Trajectory) -> Result<Vec<usize>> {
        let map = self.p.layout.axis_map(desired.axes())?;
        if (desired.dt() / self.p.dt - 1.0).abs() > DT_TOLERANCE {
            return Err(Error::DtMismatch {
                what: "the desired trajectory".into(),
                expected: self.p.dt,
                found: desired.dt(),
            });
        }
        Ok(map)
    }

    /// The force profile along `desired` (its velocities and accelerations as given; read
    /// it with [`Self::derivatives`]): per axis, clamped forces, the distance of each
    /// query to the demonstrated data, and counts of flagged, clamped and out-of-range
    /// queries.
    pub fn force_profile(&self, desired: &Trajectory) -> Result<ForceProfile> {
        let map = self.check_desired(desired)?;
        let (clamp, thr) = (self.p.options.clamp, self.p.options.distance_threshold);
        let n = desired.len();
        let mut prof = ForceProfile {
            axes: self.axes().to_vec(),
            t: desired.t().to_vec(),
            force: Vec::new(),
            distance: Vec::new(),
            flagged: Vec::new(),
            clamped: Vec::new(),
            out_of_range: Vec::new(),
        };
        let mut rows = Vec::new();
        for (i, pol) in self.p.axes.iter().enumerate() {
            rows.clear();
            self.p.layout.rows_of(i, desired, &map, &mut rows);
            let p = pol.n_inputs();
            let ranges = &self.p.ranges[i];
            let (mut f, mut d) = (Vec::with_capacity(n), Vec::with_capacity(n));
            let (mut flagged, mut clamped, mut oor) = (0, 0, 0);
            let mut cursor = Cursor::default();
            for s in rows.chunks_exact(p) {
                let q = pol.evaluate_tracked(s, &mut cursor);
                if !q.force.is_finite() {
                    return Err(Error::NonFiniteInput {
                        axis: self.axes()[i].clone(),
                        input: "model output".into(),
                        value: q.force,
                    });
                }
                let fc = q.force.clamp(-clamp, clamp);
                clamped += usize::from(fc != q.force);
                flagged += usize::from(q.distance > thr);
                oor += usize::from(s.iter().zip(ranges).any(|(v, (lo, hi))| v < lo || v > hi));
                f.push(fc);
                d.push(q.distance);
            }
            prof.force.push(f);
            prof.distance.push(d);
            prof.flagged.push(flagged);
            prof.clamped.push(clamped);
            prof.out_of_range.push(oor);
        }
        Ok(prof)
    }

    /// One control-loop step: the state of every axis (policy order; `x`, `v`, `a` one
    /// value per axis) → clamped forces into `forces` and distances into `distances`.
    /// `cursors` holds one cursor per axis, kept between steps. Allocation-free; a
    /// non-finite state is an error naming the axis and channel.
    pub fn step(
        &self,
        x: &[f64],
        v: &[f64],
        a: &[f64],
        cursors: &mut [Cursor],
        forces: &mut [f64],
        distances: &mut [f64],
    ) -> Result<()> {
        let na = self.axes().len();
        for (what, len) in [
            ("positions", x.len()),
            ("velocities", v.len()),
            ("accelerations", a.len()),
            ("cursors", cursors.len()),
            ("forces", forces.len()),
            ("distances", distances.len()),
        ] {
            if len != na {
                return Err(Error::DimensionMismatch {
                    what: what.into(),
                    expected: na,
                    found: len,
                });
            }
        }
        for (ch, vals) in [("x", x), ("v", v), ("a", a)] {
            if let Some(k) = vals.iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFiniteInput {
                    axis: self.axes()[k].clone(),
                    input: format!("{ch}_{}", self.axes()[k]),
                    value: vals[k],
                });
            }
        }
        let clamp = self.p.options.clamp;
        for (i, pol) in self.p.axes.iter().enumerate() {
            let mut s = [0.0; MAX_INPUTS];
            let slots = self.p.layout.slots(i);
            for (b, slot) in s.iter_mut().zip(slots) {
                *b = match slot.channel {
                    crate::inputs::Channel::Position => x[slot.axis],
                    crate::inputs::Channel::Velocity => v[slot.axis],
                    crate::inputs::Channel::Acceleration => a[slot.axis],
                };
            }
            let q = pol.evaluate_tracked(&s[..slots.len()], &mut cursors[i]);
            forces[i] = q.force.clamp(-clamp, clamp);
            distances[i] = q.distance;
        }
        Ok(())
    }

    /// The model file bytes: magic, format version, method tag, payload length and
    /// checksum, then the postcard payload.
    pub fn to_bytes(&self) -> Vec<u8> {
        let payload = postcard::to_allocvec(&self.p).expect("a fitted policy always serializes");
        let mut out = Vec::with_capacity(HEADER + payload.len());
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.push(self.method().tag());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
        out
    }

    /// Reads model file bytes; anything but a valid file of this format version is an
    /// error, never a panic.
    pub fn from_bytes(b: &[u8]) -> Result<Self> {
        Self::decode(b).map_err(|reason| Error::ModelFile { path: None, reason })
    }

    fn decode(b: &[u8]) -> std::result::Result<Self, ModelFileError> {
        if b.len() < MAGIC.len() || b[..MAGIC.len()] != MAGIC {
            return Err(if b.len() < MAGIC.len() && MAGIC.starts_with(b) {
                ModelFileError::Truncated { needed: HEADER, found: b.len() }
            } else {
                ModelFileError::BadMagic
            });
        }
        if b.len() < HEADER {
            return Err(ModelFileError::Truncated { needed: HEADER, found: b.len() });
        }
        let version = u16::from_le_bytes([b[8], b[9]]);
        if version != FORMAT_VERSION {
            return Err(ModelFileError::UnsupportedVersion {
                found: version,
                supported: FORMAT_VERSION,
            });
        }
        let tag = b[10];
        let method = Method::from_tag(tag).ok_or(ModelFileError::BadMethod(tag))?;
        let len = u64::from_le_bytes(b[11..19].try_into().expect("8 bytes"));
        let sum = u64::from_le_bytes(b[19..27].try_into().expect("8 bytes"));
        let body = &b[HEADER..];
        if (body.len() as u64) < len {
            return Err(ModelFileError::Truncated {
                needed: HEADER.saturating_add(len.min(usize::MAX as u64) as usize),
                found: b.len(),
            });
        }
        let len = len as usize;
        if body.len() > len {
            return Err(ModelFileError::TrailingBytes(body.len() - len));
        }
        if fnv1a(body) != sum {
            return Err(ModelFileError::Checksum);
        }
        let p: Payload =
            postcard::from_bytes(body).map_err(|e| ModelFileError::Decode(e.to_string()))?;
        if p.options.method != method {
            return Err(ModelFileError::BadMethod(tag));
        }
        let policy = Self { p };
        policy.validate().map_err(ModelFileError::Inconsistent)?;
        Ok(policy)
    }

    fn validate(&self) -> std::result::Result<(), String> {
        let p = &self.p;
        p.options.validate().map_err(|e| e.to_string())?;
        p.layout.validate()?;
        let na = p.layout.axes().len();
        if p.axes.len() != na || p.ranges.len() != na {
            return Err(format!(
                "{na} axes in the layout, {} policies, {} ranges",
                p.axes.len(),
                p.ranges.len()
            ));
        }
        if !(p.dt.is_finite() && p.dt > 0.0) {
            return Err(format!("sample step {} s", p.dt));
        }
        for (i, ax) in p.axes.iter().enumerate() {
            let n_in = p.layout.n_inputs(i);
            if ax.model.method() != p.options.method {
                return Err(format!("axis {i}: model of method {}", ax.model.method()));
            }
            if ax.path.n_inputs() != n_in || !ax.model.has_inputs(n_in) || p.ranges[i].len() != n_in
            {
                return Err(format!("axis {i}: parts disagree on the input count {n_in}"));
            }
        }
        Ok(())
    }

    /// Saves the model file: written to a temporary file beside `path`, then renamed, so a
    /// failed save leaves an existing file untouched.
    pub fn save(&self, path: &Path) -> Result<()> {
        motion::write_atomic(path, &self.to_bytes()).map_err(|e| match e {
            motion::Error::Io { path, source } => Error::Io { path, source },
            other => Error::Motion(other),
        })
    }

    /// Loads a model file.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes =
            std::fs::read(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        Self::decode(&bytes)
            .map_err(|reason| Error::ModelFile { path: Some(path.to_path_buf()), reason })
    }
}
