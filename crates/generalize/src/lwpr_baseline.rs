//! The paper's LWPR baseline (the LWPR column of Table 1): the reference library's defaults
//! with every input divided by its standard deviation, trained for a fixed number of shuffled
//! epochs. Kept here, with the paper, rather than in `regress`, which knows no robots. The
//! same recipe trains RFWR for bench-suite's sensitivity row ([`fit_baseline`]).

use regress::faer::MatRef;
use regress::{Dataset, Fit, FitOrder, LwprModel, LwprParams, RfwrParams, Standardizer};

/// Number of epochs of the paper's LWPR baseline (passes over the shuffled training set).
pub const BASELINE_EPOCHS: usize = 10;

/// The prediction cutoff of the reference library's Matlab (`lwpr_predict.m`) and Python
/// (`lwprmodule.c`) interfaces, the ones a 2015 robotics paper most likely ran: every
/// trusted receptive field takes part in a prediction (docs/decisions/0020-lwpr-cutoff.md).
/// The baseline's default.
pub const LWPR_INTERFACE_CUTOFF: f64 = 0.0;

/// The prediction cutoff of the reference library's C++ wrapper and of
/// `forcegen_regress::LwprParams`' default: fields activated at or below 0.001 are left
/// out, and with none left LWPR answers 0.
pub const LWPR_C_CUTOFF: f64 = 0.001;

/// The initial distance metric of a new receptive field of the baseline: the reference
/// library's default, `D = 25 · I` in `norm_in` units.
pub const LWPR_INIT_D: f64 = 25.0;

/// An incremental learner the baseline's recipe trains: LWPR, and RFWR (its predecessor)
/// for the sensitivity row of Table 1.
pub trait BaselineLearner: Sized {
    /// The trained model.
    type Model;
    /// The parameters with the recipe's `norm_in`, cutoff, initial metric, epochs and order.
    fn recipe(
        self,
        norm_in: Vec<f64>,
        cutoff: f64,
        init_d: f64,
        epochs: usize,
        order: FitOrder,
    ) -> Self;
    /// Trains from an empty model.
    fn train(self, data: &Dataset<'_>) -> regress::Result<Self::Model>;
}

/// Both learners take the recipe through their builder setters of the same names, and train
/// by [`Fit::fit`].
macro_rules! baseline_learner {
    ($($params:ty => $model:ty),*) => {$(
        impl BaselineLearner for $params {
            type Model = $model;
            fn recipe(
                self,
                norm_in: Vec<f64>,
                cutoff: f64,
                init_d: f64,
                epochs: usize,
                order: FitOrder,
            ) -> Self {
                self.norm_in(norm_in).cutoff(cutoff).init_d(init_d).epochs(epochs).order(order)
            }
            fn train(self, data: &Dataset<'_>) -> regress::Result<$model> {
                self.fit(data)
            }
        }
    )*};
}
baseline_learner!(LwprParams => LwprModel, RfwrParams => regress::RfwrModel);

/// The baseline's recipe with the learner `params` on `x` (n × p) and `y` (n): `norm_in` =
/// the population standard deviation of every column of `x` (the [`Standardizer`]'s scale,
/// so 1 for a constant column), trained for `epochs` epochs (the paper's baseline:
/// [`BASELINE_EPOCHS`]) in `Shuffled { seed: 0, stream }` order, predicting with the given
/// cutoff (training is the same whatever the cutoff: updates use their own fixed
/// activation threshold); new fields start at `D = init_d · I` (the paper's baseline:
/// [`LWPR_INIT_D`]).
pub fn fit_baseline<P: BaselineLearner>(
    params: P,
    x: MatRef<'_, f64>,
    y: &[f64],
    epochs: usize,
    cutoff: f64,
    init_d: f64,
    stream: u64,
) -> regress::Result<P::Model> {
    let data = Dataset::new(x, y)?;
    let norm_in = Standardizer::fit(x)?.scale().to_vec();
    let order = FitOrder::Shuffled { seed: 0, stream };
    params.recipe(norm_in, cutoff, init_d, epochs, order).train(&data)
}

/// The paper's LWPR baseline: [`fit_baseline`] with LWPR's defaults.
pub(crate) fn fit_lwpr_baseline(
    x: MatRef<'_, f64>,
    y: &[f64],
    epochs: usize,
    cutoff: f64,
    init_d: f64,
    stream: u64,
) -> regress::Result<LwprModel> {
    fit_baseline(LwprParams::default(), x, y, epochs, cutoff, init_d, stream)
}

#[cfg(test)]
mod tests {
    use super::*;
    use regress::Predict;
    use regress::faer::Mat;

    #[test]
    fn baseline_scales_inputs_by_their_deviation() {
        // The same data in two unit systems give the same model once divided by the
        // standard deviation.
        let x = Mat::from_fn(300, 1, |i, _| -1.0 + 2.0 * i as f64 / 299.0);
        let y: Vec<f64> = (0..300).map(|i| (3.0 * x[(i, 0)]).sin()).collect();
        let scaled = Mat::from_fn(300, 1, |i, _| 1000.0 * x[(i, 0)]);
        let a = fit_lwpr_baseline(x.as_ref(), &y, BASELINE_EPOCHS, LWPR_C_CUTOFF, LWPR_INIT_D, 1)
            .unwrap();
        let b =
            fit_lwpr_baseline(scaled.as_ref(), &y, BASELINE_EPOCHS, LWPR_C_CUTOFF, LWPR_INIT_D, 1)
                .unwrap();
        assert_eq!(a.n_receptive_fields(), b.n_receptive_fields());
        let (qa, qb) = ([0.3], [300.0]);
        assert!((a.predict(&qa) - b.predict(&qb)).abs() < 1e-9);
        assert!((a.predict(&qa) - 0.9f64.sin()).abs() < 0.05, "{}", a.predict(&qa));
        let sd = Standardizer::fit(scaled.as_ref()).unwrap().scale()[0];
        assert_eq!(b.params().norm_in(), &[sd]);
        assert_eq!(b.params().epochs(), BASELINE_EPOCHS);
    }

    #[test]
    fn baseline_init_d_is_the_librarys_default() {
        use regress::ParamGuard;
        let library = regress::LwprParams::default().check().unwrap();
        assert_eq!(LWPR_INIT_D, library.init_d());
    }
}
