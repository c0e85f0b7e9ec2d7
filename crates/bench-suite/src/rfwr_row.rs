//! The RFWR row: receptive field weighted regression (`forcegen_regress::RfwrModel`, its
//! metric adapted) as a direct baseline beside the LWPR column, a sensitivity row that
//! swaps the LWPR learner for its predecessor and keeps everything else of the LWPR column:
//! the same `{s_d, f_d}` of the aligned demonstrations with the same inputs, the baseline's
//! recipe ([`generalize::fit_baseline`]: `norm_in` the inputs' standard deviations,
//! [`generalize::BASELINE_EPOCHS`] shuffled epochs on ChaCha8 stream = axis index,
//! prediction cutoff [`generalize::LWPR_INTERFACE_CUTOFF`], `init_d` =
//! [`generalize::LWPR_INIT_D`]), forces clamped at the actuator limit, and 0 N where no
//! receptive field is active (LWPR's answer there).
//!
//! It is fitted here rather than as a `generalize::Method`: it is a sensitivity check of
//! one column, not a policy the library offers (docs/decisions/0052-rfwr-row-in-bench-suite.md).

use generalize::{Coupling, InputLayout, TrainingSet};
use motion::{Demonstration, Trajectory};
use rayon::prelude::*;
use regress::{Predict, RfwrModel, RfwrParams};

use crate::error::Result;

/// One RFWR model per axis, on the inputs of `layout`.
pub(crate) struct RfwrPolicy {
    layout: InputLayout,
    models: Vec<RfwrModel>,
}

/// The forces of one desired trajectory, per axis, with the samples clamped and those
/// without support.
pub(crate) struct RfwrForces {
    pub(crate) force: [Vec<f64>; 2],
    pub(crate) clamped_mask: [Vec<bool>; 2],
    pub(crate) no_support_mask: [Vec<bool>; 2],
}

impl RfwrPolicy {
    /// Fits every axis of the aligned demonstrations with the inputs of `coupling` (the
    /// LWPR column's).
    pub(crate) fn fit(aligned: &[Demonstration], coupling: &Coupling) -> Result<Self> {
        let set = TrainingSet::new(aligned, coupling)?;
        let models = set
            .axes
            .par_iter()
            .enumerate()
            .map(|(axis, a)| {
                let wrap = |source| generalize::Error::Regress {
                    axis: set.layout.axes()[axis].clone(),
                    what: "rfwr",
                    source,
                };
                generalize::fit_baseline(
                    RfwrParams::default(),
                    a.s.as_mat(),
                    &a.f,
                    generalize::BASELINE_EPOCHS,
                    generalize::LWPR_INTERFACE_CUTOFF,
                    generalize::LWPR_INIT_D,
                    axis as u64,
                )
                .map_err(wrap)
            })
            .collect::<std::result::Result<_, generalize::Error>>()?;
        Ok(Self { layout: set.layout, models })
    }

    /// The force profile of `desired`, clamped at ±`force_limit`.
    pub(crate) fn forces(&self, desired: &Trajectory, force_limit: f64) -> Result<RfwrForces> {
        let inputs = generalize::desired_inputs(&self.layout, desired)?;
        let mut out = RfwrForces {
            force: [Vec::new(), Vec::new()],
            clamped_mask: [Vec::new(), Vec::new()],
            no_support_mask: [Vec::new(), Vec::new()],
        };
        for (axis, (model, m)) in self.models.iter().zip(&inputs).enumerate().take(2) {
            for k in 0..m.rows {
                let p = model.evaluate(m.row(k));
                // A non-finite value never reaches the plant: it counts as no support.
                let (v, supported) =
                    if p.value.is_finite() { (p.value, p.supported) } else { (0.0, false) };
                let f = v.clamp(-force_limit, force_limit);
                out.force[axis].push(f);
                out.clamped_mask[axis].push(f != v);
                out.no_support_mask[axis].push(!supported);
            }
        }
        Ok(out)
    }
}
