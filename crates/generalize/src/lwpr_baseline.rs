//! The paper's LWPR column: the reference library's defaults with `norm_in` = the inputs'
//! standard deviations, trained for a number of shuffled epochs from an empty model.

use faer::MatRef;
use regress::{FitOrder, Lwpr, LwprModel, LwprParams};

/// Training epochs of the LWPR baseline (passes over the shuffled training set).
pub const BASELINE_EPOCHS: usize = 10;

/// The LWPR baseline on `x` (n × p) and `y` (n): `epochs` passes in
/// `Shuffled { seed: 0, stream }` order (ChaCha8), one stream per axis.
pub(crate) fn fit_lwpr_baseline(
    x: MatRef<'_, f64>,
    y: &[f64],
    epochs: usize,
    stream: u64,
) -> regress::Result<LwprModel> {
    regress::check_xy(x, y)?;
    let params = LwprParams::default().with_norm_in(LwprParams::std_norm_in(x));
    let mut model = Lwpr::new(params, x.ncols())?;
    model.fit(x, y, epochs, FitOrder::Shuffled { seed: 0, stream })?;
    Ok(model)
}
