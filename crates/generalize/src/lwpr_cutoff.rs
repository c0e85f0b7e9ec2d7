//! The LWPR baseline with an explicit prediction cutoff.
//!
//! The reference LWPR library leaves a receptive field out of a prediction when its
//! activation is at or below a cutoff. Its C interface defaults to 0.001, its Matlab and
//! Python interfaces to 0; training does not depend on it (updates use their own fixed
//! threshold). The cutoff decides where the model has no support and answers 0 N, so the
//! benchmark states it instead of inheriting it (`docs/decisions/0020-lwpr-cutoff.md`).

use motion::Demonstration;
use regress::{BASELINE_EPOCHS, FitOrder, Lwpr, LwprParams};

use crate::error::{Error, Result};
use crate::methods::{AxisModel, FitAxis, FitOptions, Method};
use crate::policy::{TaskPolicy, fit_set_with};
use crate::training::TrainingSet;

/// The cutoff of the reference library's Matlab and Python interfaces, which the paper's
/// LWPR column most likely used.
pub const LWPR_INTERFACE_CUTOFF: f64 = 0.0;

/// The cutoff of the reference library's C interface (and of [`LwprParams::default`]).
pub const LWPR_C_CUTOFF: f64 = 0.001;

/// The paper's LWPR baseline (the library's defaults, `norm_in` = the inputs' population
/// standard deviations, [`BASELINE_EPOCHS`] shuffled epochs with ChaCha8 seed 0 and
/// stream = axis index) with prediction cutoff `cutoff` (in [0, 1)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LwprCutoffFit {
    /// Fields activated at or below this are left out of a prediction.
    pub cutoff: f64,
}

impl FitAxis for LwprCutoffFit {
    fn method(&self) -> Method {
        Method::Lwpr
    }

    fn fit_axis(&self, set: &TrainingSet, axis: usize) -> Result<AxisModel> {
        let a = &set.axes[axis];
        let name = set.layout.axes()[axis].clone();
        let wrap = |source| Error::Regress { axis: name.clone(), what: "lwpr", source };
        let x = a.s.as_mat();
        let mut params = LwprParams::default().with_norm_in(LwprParams::std_norm_in(x));
        params.cutoff = self.cutoff;
        let mut model = Lwpr::new(params, x.ncols()).map_err(wrap)?;
        model
            .fit(x, &a.f, BASELINE_EPOCHS, FitOrder::Shuffled { seed: 0, stream: axis as u64 })
            .map_err(wrap)?;
        Ok(AxisModel::Lwpr(model))
    }
}

/// Fits the LWPR baseline with prediction cutoff `cutoff` on demonstrations already on
/// one timeline, as [`crate::fit`] does for `opts` (whose method must be LWPR).
pub fn fit_lwpr_with_cutoff(
    aligned: &[Demonstration],
    opts: &FitOptions,
    cutoff: f64,
) -> Result<TaskPolicy> {
    if opts.method != Method::Lwpr {
        return Err(Error::InvalidOption {
            name: "method".into(),
            value: opts.method.name().into(),
            reason: "a prediction cutoff is an LWPR option; the method must be lwpr".into(),
        });
    }
    opts.validate()?;
    let set = TrainingSet::new(aligned, &opts.coupling)?;
    fit_set_with(&set, opts, &LwprCutoffFit { cutoff })
}

#[cfg(test)]
mod tests {
    use super::*;
    use regress::Predict;

    fn demos() -> Vec<Demonstration> {
        let demo = |scale: f64| {
            let n = 300;
            let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
            let x = vec![
                t.iter().map(|t| scale * t).collect::<Vec<_>>(),
                t.iter().map(|t| (scale * t * 9.0).sin()).collect(),
            ];
            let v = vec![
                t.iter().map(|t| (t * 5.0 * scale).cos()).collect::<Vec<_>>(),
                t.iter().map(|t| scale * t * t).collect(),
            ];
            let a =
                vec![t.iter().map(|t| (t * 7.0 * scale).sin()).collect::<Vec<_>>(), vec![scale; n]];
            let f = (0..2)
                .map(|i: usize| (0..n).map(|k| 3.0 * x[i][k] - v[i][k] + x[1 - i][k]).collect())
                .collect();
            let traj = motion::Trajectory::new(vec!["n".into(), "p".into()], t, x, v, a).unwrap();
            Demonstration::new(traj, f).unwrap()
        };
        vec![demo(1.0), demo(1.1), demo(0.9)]
    }

    fn lwpr_of(p: &TaskPolicy, axis: usize) -> &regress::LwprModel {
        match p.axis(axis).model() {
            AxisModel::Lwpr(m) => m,
            _ => panic!("not an LWPR model"),
        }
    }

    #[test]
    fn the_c_cutoff_reproduces_the_regress_baseline() {
        let d = demos();
        let opts = FitOptions::new(Method::Lwpr);
        let ours = fit_lwpr_with_cutoff(&d, &opts, LWPR_C_CUTOFF).unwrap();
        let baseline = crate::fit(&d, &opts).unwrap();
        let far = [5.0, -3.0, 2.0, 0.0, 1.0];
        for s in [[0.1, 0.9, 0.2, 0.3, 0.01], far] {
            for axis in 0..2 {
                assert_eq!(ours.axis(axis).predict(&s), baseline.axis(axis).predict(&s));
            }
        }
    }

    #[test]
    fn the_cutoff_changes_only_predictions_far_from_the_fields() {
        let d = demos();
        let opts = FitOptions::new(Method::Lwpr);
        let zero = fit_lwpr_with_cutoff(&d, &opts, LWPR_INTERFACE_CUTOFF).unwrap();
        let c = fit_lwpr_with_cutoff(&d, &opts, LWPR_C_CUTOFF).unwrap();
        let (mz, mc) = (lwpr_of(&zero, 0), lwpr_of(&c, 0));
        // Training ignores the cutoff: the same fields, the same updates.
        assert_eq!(mz.centres(), mc.centres());
        assert_eq!(mz.params().cutoff, 0.0);
        // Far away every field's activation is below 0.001 but above 0: the C cutoff
        // answers 0 N, cutoff 0 still averages the fields.
        let far = [0.15, 2.5, 0.2, 0.3, 0.0];
        assert_eq!(mc.predict(&far), 0.0);
        assert!(mz.predict(&far) != 0.0 && mz.predict(&far).is_finite());
    }

    #[test]
    fn a_cutoff_on_another_method_or_out_of_range_is_an_error() {
        let d = demos();
        let e = fit_lwpr_with_cutoff(&d, &FitOptions::new(Method::Dlwr), 0.0).unwrap_err();
        assert!(e.to_string().contains("method"), "{e}");
        let e = fit_lwpr_with_cutoff(&d, &FitOptions::new(Method::Lwpr), 1.5).unwrap_err();
        assert!(e.to_string().contains("cutoff"), "{e}");
    }
}
