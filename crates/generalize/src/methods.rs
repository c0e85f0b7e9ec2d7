//! The methods: the direct baselines LR, LWR, LWPR and the paper's GWDL (Section 4.1)
//! and DLWR (Section 4.2), each fitted per axis by [`fit_axis`] from its
//! [`MethodParams`].

use regress::{
    Centres, Dataset, Fit, LinearModel, LrParams, LwprModel, LwrModel, LwrParams, Predict,
};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::params::{LwrOptions, MethodParams};
use crate::training::TrainingSet;

/// A learning method for the task policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// Linear regression on `{s_d, f_d}` (Eqs. 2–4); a reference row.
    Lr,
    /// Locally weighted regression on `{s_d, f_d}` (Eq. 6); the paper's LWR column.
    Lwr,
    /// Locally weighted projection regression on `{s_d, f_d}`; the paper's LWPR column.
    Lwpr,
    /// Generalization by weight differential learning (Section 4.1, Eqs. 7–10).
    Gwdl,
    /// Generalization by LWR of policy differences (Section 4.2, Eqs. 11–13).
    Dlwr,
}

impl Method {
    /// Every method, in the order of the CLI's list.
    pub const ALL: [Method; 5] =
        [Method::Gwdl, Method::Dlwr, Method::Lwr, Method::Lwpr, Method::Lr];

    /// The lower-case name (`gwdl`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::Lr => "lr",
            Self::Lwr => "lwr",
            Self::Lwpr => "lwpr",
            Self::Gwdl => "gwdl",
            Self::Dlwr => "dlwr",
        }
    }

    /// Whether the method needs the nearest point `s_min` of Eq. 9 to predict.
    pub(crate) fn uses_nearest(self) -> bool {
        matches!(self, Self::Gwdl | Self::Dlwr)
    }

    /// The byte that identifies the method in a model file's header.
    pub(crate) fn tag(self) -> u8 {
        match self {
            Self::Lr => 1,
            Self::Lwr => 2,
            Self::Lwpr => 3,
            Self::Gwdl => 4,
            Self::Dlwr => 5,
        }
    }

    pub(crate) fn from_tag(t: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.tag() == t)
    }
}

impl std::str::FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| Error::InvalidParameter {
            name: "method",
            value: s.into(),
            reason: "expected one of gwdl, dlwr, lwr, lwpr, lr".into(),
        })
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The fitted model of one axis.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum AxisModel {
    /// `f = wᵀ[s, 1]`.
    Lr(LinearModel),
    /// LWR on `{s_d, f_d}`.
    Lwr(LwrModel),
    /// LWPR on `{s_d, f_d}`.
    Lwpr(LwprModel),
    /// Eq. 10: `f' = wᵀ[s_min, 1] + Δwᵀ[s' − s_min, 0]`.
    Gwdl {
        /// LR on `{s_d, f_d}`.
        w: LinearModel,
        /// LR on D (its intercept drops out of Eq. 10).
        dw: LinearModel,
    },
    /// Eq. 13: `f' = π(s_min) + Δπ(s' − s_min)`.
    Dlwr {
        /// LWR on `{s_d, f_d}`.
        pi: LwrModel,
        /// Odd LWR on D.
        dpi: LwrModel,
    },
}

impl AxisModel {
    /// The method this model belongs to.
    pub fn method(&self) -> Method {
        match self {
            Self::Lr(_) => Method::Lr,
            Self::Lwr(_) => Method::Lwr,
            Self::Lwpr(_) => Method::Lwpr,
            Self::Gwdl { .. } => Method::Gwdl,
            Self::Dlwr { .. } => Method::Dlwr,
        }
    }

    /// Number of inputs of the (first) fitted model.
    pub fn n_inputs(&self) -> usize {
        match self {
            Self::Lr(m) => m.n_inputs(),
            Self::Lwr(m) => m.n_inputs(),
            Self::Lwpr(m) => m.n_inputs(),
            Self::Gwdl { w, .. } => w.n_inputs(),
            Self::Dlwr { pi, .. } => pi.n_inputs(),
        }
    }

    /// Whether every part of the model takes `p` inputs.
    pub(crate) fn has_inputs(&self, p: usize) -> bool {
        match self {
            Self::Lr(m) => m.n_inputs() == p,
            Self::Lwr(m) => m.n_inputs() == p,
            Self::Lwpr(m) => m.n_inputs() == p,
            Self::Gwdl { w, dw } => w.n_inputs() == p && dw.n_inputs() == p,
            Self::Dlwr { pi, dpi } => pi.n_inputs() == p && dpi.n_inputs() == p,
        }
    }
}

/// Fits axis `axis` of `set` with `method`.
pub(crate) fn fit_axis(method: &MethodParams, set: &TrainingSet, axis: usize) -> Result<AxisModel> {
    let a = &set.axes[axis];
    match method {
        MethodParams::Lr => Ok(AxisModel::Lr(fit_lr(a.s.as_mat(), &a.f, set, axis, "w")?)),
        MethodParams::Lwr(o) => Ok(AxisModel::Lwr(fit_pi(o, set, axis)?)),
        MethodParams::Lwpr(o) => {
            let m = crate::lwpr_baseline::fit_lwpr_baseline(
                a.s.as_mat(),
                &a.f,
                o.epochs,
                o.cutoff,
                o.init_d,
                axis as u64,
            )
            .map_err(regress_err(set, axis, "lwpr"))?;
            Ok(AxisModel::Lwpr(m))
        }
        MethodParams::Gwdl => fit_gwdl(set, axis),
        MethodParams::Dlwr(o) => fit_dlwr(o, set, axis),
    }
}

fn regress_err(
    set: &TrainingSet,
    axis: usize,
    what: &'static str,
) -> impl Fn(regress::Error) -> Error {
    let name = set.layout.axes()[axis].clone();
    move |source| Error::Regress { axis: name.clone(), what, source }
}

fn fit_lr(
    x: faer::MatRef<'_, f64>,
    y: &[f64],
    set: &TrainingSet,
    axis: usize,
    what: &'static str,
) -> Result<LinearModel> {
    Dataset::new(x, y)
        .and_then(|data| LrParams::default().fit(&data))
        .map_err(regress_err(set, axis, what))
}

/// LWR on `{s_d, f_d}` with `fields` centres at equal arc-length spacing along `s_av`
/// in z-units (the LWR baseline, and DLWR's π).
pub(crate) fn fit_pi(o: &LwrOptions, set: &TrainingSet, axis: usize) -> Result<LwrModel> {
    let a = &set.axes[axis];
    let params = LwrParams::default()
        .fields(o.fields)
        .bandwidth(o.bandwidth)
        .ridge(o.ridge)
        .centres(Centres::ArcLength { sequences: vec![set.average_sequence(axis)] });
    Dataset::new(a.s.as_mat(), &a.f)
        .and_then(|data| params.fit(&data))
        .map_err(regress_err(set, axis, "π"))
}

/// GWDL (Section 4.1): `w` = LR on `{s_d, f_d}`, `Δw` = LR on D (Eqs. 7–8).
fn fit_gwdl(set: &TrainingSet, axis: usize) -> Result<AxisModel> {
    let a = &set.axes[axis];
    let w = fit_lr(a.s.as_mat(), &a.f, set, axis, "w")?;
    // An input that is the same in every demonstration has an all-zero column in D:
    // D carries no information on its slope, so it gets the minimum-norm value 0.
    let p = a.d_s.cols;
    let live: Vec<usize> =
        (0..p).filter(|&c| (0..a.d_s.rows).any(|r| a.d_s.row(r)[c] != 0.0)).collect();
    let dw = if live.len() == p {
        fit_lr(a.d_s.as_mat(), &a.d_f, set, axis, "Δw")?
    } else {
        let sub = faer::Mat::from_fn(a.d_s.rows, live.len(), |r, j| a.d_s.row(r)[live[j]]);
        let mut slopes = vec![0.0; p];
        let mut intercept = 0.0;
        if !live.is_empty() {
            let m = fit_lr(sub.as_ref(), &a.d_f, set, axis, "Δw")?;
            for (j, &c) in live.iter().enumerate() {
                slopes[c] = m.slopes()[j];
            }
            intercept = m.intercept();
        }
        LinearModel::new(slopes, intercept).map_err(regress_err(set, axis, "Δw"))?
    };
    Ok(AxisModel::Gwdl { w, dw })
}

/// DLWR (Section 4.2): π = LWR on `{s_d, f_d}`; Δπ = an odd LWR on D with its own
/// standardizer, the same σ and ridge, and M/2 (at least 1) centres at equal arc-length
/// spacing along the difference sequences `D^(k1,k2)`, k1 < k2, mirrored (so Δπ(0) = 0).
fn fit_dlwr(o: &LwrOptions, set: &TrainingSet, axis: usize) -> Result<AxisModel> {
    fit_dlwr_given_pi(fit_pi(o, set, axis)?, o, set, axis)
}

/// DLWR's Δπ fitted beside a π that [`fit_pi`] gave for the same options and axis.
pub(crate) fn fit_dlwr_given_pi(
    pi: LwrModel,
    o: &LwrOptions,
    set: &TrainingSet,
    axis: usize,
) -> Result<AxisModel> {
    let a = &set.axes[axis];
    let params = LwrParams::default()
        .fields((o.fields / 2).max(1))
        .bandwidth(o.bandwidth)
        .ridge(o.ridge)
        .odd(true)
        .centres(Centres::ArcLength { sequences: set.difference_sequences(axis) });
    let dpi = Dataset::new(a.d_s.as_mat(), &a.d_f)
        .and_then(|data| params.fit(&data))
        .map_err(regress_err(set, axis, "Δπ"))?;
    Ok(AxisModel::Dlwr { pi, dpi })
}
