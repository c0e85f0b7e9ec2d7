//! The shape every method shares: unchecked parameters → [`ParamGuard::check`] → checked
//! parameters → [`Fit::fit`] on a [`Dataset`] → a model that implements [`Predict`].

use crate::Predict;
use crate::data::Dataset;
use crate::error::Result;

/// Parameters that are checked before use. The unchecked type (`*Params`) has `Default` and
/// builder setters; its checked counterpart (`*ValidParams`) has private fields and getters,
/// and `check` is the only way to obtain one, so a checked value is always valid.
pub trait ParamGuard {
    /// The checked parameters.
    type Checked;

    /// Checks the parameters and borrows the checked form: [`crate::Error::InvalidParameter`]
    /// naming the first bad parameter, its value and why.
    fn check_ref(&self) -> Result<&Self::Checked>;

    /// Checks the parameters and returns the checked form.
    fn check(self) -> Result<Self::Checked>;
}

/// Fits a model to a [`Dataset`]. Implemented by every checked params type, and by every
/// unchecked one (which checks first, so a fit never runs on invalid parameters).
pub trait Fit {
    /// The fitted model.
    type Model: Predict;

    /// Fits the model; the data were checked when the dataset was built, so the errors here
    /// are about the data's content against the method (too few rows, a singular system, a
    /// size the parameters do not accept).
    fn fit(&self, data: &Dataset<'_>) -> Result<Self::Model>;
}

/// Implements [`ParamGuard`] for a newtype `$params($valid)` whose `$valid` has an inherent
/// `fn check_all(&self) -> Result<()>`, and [`Fit`] for `$params` by checking first.
macro_rules! param_guard {
    ($params:ty, $valid:ty) => {
        impl $crate::params::ParamGuard for $params {
            type Checked = $valid;
            fn check_ref(&self) -> $crate::error::Result<&$valid> {
                self.0.check_all()?;
                Ok(&self.0)
            }
            fn check(self) -> $crate::error::Result<$valid> {
                self.0.check_all()?;
                Ok(self.0)
            }
        }

        impl $crate::params::Fit for $params {
            type Model = <$valid as $crate::params::Fit>::Model;
            fn fit(&self, data: &$crate::data::Dataset<'_>) -> $crate::error::Result<Self::Model> {
                use $crate::params::ParamGuard as _;
                self.check_ref()?.fit(data)
            }
        }
    };
}
pub(crate) use param_guard;
