//! LWR's parameters, declared once (see `crate::params::learner_params`).

use super::LWR_MAX_FIELDS;
pub use crate::choices::Centres;
use crate::params::{Domain, Free, NonNegative, Positive, Refusal, ShowValue};

impl ShowValue for Centres {
    fn show(&self) -> String {
        format!("{self:?}")
    }
}

/// Why the number of receptive fields is bounded.
const TOO_MANY_WHY: &str = "every query evaluates all of them, so query time and model size \
                            grow with their number";

/// `fields`: 1 to [`LWR_MAX_FIELDS`], unless explicit centres say how many.
struct FieldCount {
    explicit: bool,
}

impl Domain<usize> for FieldCount {
    fn admit(&self, n: &usize) -> std::result::Result<(), Refusal> {
        if self.explicit {
            Ok(())
        } else if *n == 0 {
            Err(Refusal::because("must be >= 1"))
        } else if *n > LWR_MAX_FIELDS {
            Err(Refusal::because(format!(
                "at most {LWR_MAX_FIELDS} receptive fields: {TOO_MANY_WHY}"
            )))
        } else {
            Ok(())
        }
    }
    fn describe(&self) -> String {
        format!("1 to {LWR_MAX_FIELDS}")
    }
    fn range(&self) -> Option<(usize, usize)> {
        Some((1, LWR_MAX_FIELDS))
    }
}

/// `centres`: rows of one length, finite, at least one and at most [`LWR_MAX_FIELDS`]
/// explicit ones (their length against the data's inputs is checked by the fit, which knows
/// them).
struct Placement;

impl Domain<Centres> for Placement {
    fn admit(&self, centres: &Centres) -> std::result::Result<(), Refusal> {
        match centres {
            Centres::Explicit { raw } => {
                if raw.is_empty() {
                    return Err(Refusal {
                        value: Some("Explicit with no rows".into()),
                        reason: "give at least one centre".into(),
                    });
                }
                if raw.len() > LWR_MAX_FIELDS {
                    return Err(Refusal {
                        value: Some(raw.len().to_string()),
                        reason: format!(
                            "at most {LWR_MAX_FIELDS} receptive fields: {TOO_MANY_WHY}"
                        ),
                    });
                }
                check_rows(raw.iter())
            }
            Centres::ArcLength { sequences } => {
                if sequences.iter().all(Vec::is_empty) {
                    return Err(Refusal {
                        value: Some("ArcLength with no rows".into()),
                        reason: "give at least one row".into(),
                    });
                }
                check_rows(sequences.iter().flatten())
            }
            Centres::KMeansPlusPlus { .. } => Ok(()),
        }
    }
    fn describe(&self) -> String {
        "rows of one length, finite".into()
    }
}

crate::params::learner_params! {
    method: "LWR",
/// Locally weighted regression (Eq. 6); see the module documentation for the formulas.
///
/// Each receptive field's local model is a real weighted least-squares solve over the
/// augmented, centred input `[z − c_m, 1]` (the paper prints `b_m` as a vector divided by a
/// scalar, which is weighted least squares only for one regressor): the (p + 1) × (p + 1)
/// normal matrix is formed row by row and solved by Cholesky, with the relative ridge `γ_m`
/// on the slopes only. Receptive fields with too few effective points are left out and
/// reported ([`LwrModel::skipped_fields`](crate::LwrModel::skipped_fields)). Fields are solved in parallel; the result does
/// not depend on the thread count. Inputs: at most [`LWR_MAX_INPUTS`](crate::LWR_MAX_INPUTS); no per-row weights.
///
/// With `odd = true` the standardizer is [`Standardizer::zero_mean`](crate::Standardizer::zero_mean), every placed centre
/// `c` gets a twin `−c` whose local model is the mirror of `c`'s (same slopes, negated
/// intercept), and the model is odd bit for bit, so `f(0) = 0` exactly. On training data
/// that are symmetric under negation (a set and its negative) this is, in exact arithmetic,
/// the unconstrained fit with the same centres.
///
/// ```
/// use forcegen::regress::{Dataset, Fit, LwrParams, ParamGuard, Predict};
/// use forcegen::regress::faer::Mat;
///
/// let x = Mat::from_fn(50, 1, |i, _| i as f64 * 0.1);
/// let y: Vec<f64> = (0..50).map(|i| (i as f64 * 0.1).sin()).collect();
/// let params = LwrParams::default().fields(10).bandwidth(0.3).check()?;
/// let model = params.fit(&Dataset::new(x.as_ref(), &y)?)?;
/// assert!((model.predict(&[2.0]) - 2f64.sin()).abs() < 0.05);
/// assert!(!model.evaluate(&[1e3]).supported);
/// # Ok::<(), forcegen::regress::Error>(())
/// ```
    unchecked: LwrParams,
    /// Checked parameters of LWR, built by [`LwrParams::check`](crate::ParamGuard::check);
    /// see [`LwrParams`] for their meaning. Stored in every [`LwrModel`](crate::LwrModel).
    ///
    /// Deserializing one checks it, so a stored value is as valid as a checked one.
    checked: LwrValidParams,
    /// A key of [`LwrParams::set`], named as the parameter.
    keys: LwrKey,
    rows(p) {
        /// Number of receptive fields M placed by k-means++ or arc length. With
        /// `odd`, the number of the positive half; ignored by explicit centres.
        fields [key]: usize = 30 => FieldCount { explicit: matches!(p.centres, Centres::Explicit { .. }) };
        /// Gaussian kernel width σ in z-units. The default 1.0 lets a receptive field
        /// see about one standard deviation of every input around its centre.
        bandwidth [key]: f64 = 1.0 => Positive;
        /// Relative ridge on the local slopes, `γ_m = ridge · tr(S̃ᵀW_mS̃)/p`. The
        /// default 1e-6 is scale-free, and small enough to leave well-determined directions
        /// untouched.
        ridge [key]: f64 = 1e-6 => NonNegative;
        /// Centre placement: k-means++ with seed 0 by default; at most
        /// [`LWR_MAX_FIELDS`] explicit rows.
        centres: Centres as &Centres = Centres::default() => Placement;
        /// Constrain the model to be odd, `f(−x) = −f(x)` bit for bit.
        odd: bool = false => Free;
    }
}

impl LwrValidParams {
    /// The number of values of every centre row, if the placement has rows.
    pub(super) fn centre_row_len(&self) -> Option<usize> {
        match &self.centres {
            Centres::Explicit { raw } => raw.first().map(Vec::len),
            Centres::ArcLength { sequences } => sequences.iter().flatten().next().map(Vec::len),
            Centres::KMeansPlusPlus { .. } => None,
        }
    }
}

/// Centre rows: non-empty, all of one length, finite.
fn check_rows<'a>(
    mut rows: impl Iterator<Item = &'a Vec<f64>>,
) -> std::result::Result<(), Refusal> {
    let refuse = |value: String, reason: String| Err(Refusal { value: Some(value), reason });
    let Some(first) = rows.next() else { return Ok(()) };
    let p = first.len();
    if p == 0 {
        return refuse(
            "row 0 with no values".into(),
            "every centre row needs one value per input".into(),
        );
    }
    for (i, r) in std::iter::once(first).chain(rows).enumerate() {
        if r.len() != p {
            return refuse(
                format!("row {i} with {} values", r.len()),
                format!("every centre row needs the {p} values of row 0 (one per input)"),
            );
        }
        if let Some(j) = r.iter().position(|v| !v.is_finite()) {
            return refuse(
                format!("row {i}, column {j} = {}", r[j]),
                "centre rows must be finite".into(),
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::testing::{fit, grid};
    use super::*;
    use crate::{Error, ParamGuard};

    #[test]
    fn check_names_the_bound_and_why() {
        let e = LwrParams::default().fields(LWR_MAX_FIELDS + 1).check().unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("`fields` = 10001") && msg.contains("at most 10000"), "{msg}");
    }

    #[test]
    fn bad_parameters_are_named() {
        let x = grid(3);
        let y = vec![0.0; 9];
        for (p, name) in [
            (LwrParams::default().fields(0), "fields"),
            (LwrParams::default().bandwidth(-1.0), "bandwidth"),
            (LwrParams::default().ridge(f64::NAN), "ridge"),
            (LwrParams::default().fields(LWR_MAX_FIELDS + 1), "fields"),
            (LwrParams::default().centres(Centres::Explicit { raw: vec![vec![1.0]] }), "centres"),
            (
                LwrParams::default()
                    .centres(Centres::Explicit { raw: vec![vec![1.0, 2.0], vec![1.0]] }),
                "centres",
            ),
        ] {
            let e = fit(p, &x, &y).unwrap_err();
            assert!(matches!(e, Error::InvalidParameter { name: n, .. } if n == name), "{e}");
        }
    }
}
