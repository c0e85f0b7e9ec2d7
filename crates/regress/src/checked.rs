//! Deserialization that checks what it reads and keeps the reason when it refuses.
//!
//! Every fitted model and parameter set of this workspace is deserialized through its plain
//! representation and then checked (`TryFrom`). Self-describing formats carry the check's
//! message in their error; postcard, the model files' format, keeps only "Serde
//! Deserialization Error". [`deserialize_checked`] therefore also keeps the message of the
//! last refusal on this thread, which [`take_refusal`] returns, so a model file's loader can
//! say which part was wrong and why.

use std::cell::RefCell;
use std::fmt::Display;

use serde::{Deserialize, Deserializer};

thread_local! {
    static LAST_REFUSAL: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Deserializes `R`, then checks it into `T`; a failed check is `D`'s custom error with the
/// check's message, which [`take_refusal`] also returns afterwards on this thread.
pub fn deserialize_checked<'de, D, R, T>(deserializer: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    R: Deserialize<'de>,
    T: TryFrom<R>,
    T::Error: Display,
{
    let repr = R::deserialize(deserializer)?;
    T::try_from(repr).map_err(|e| {
        let reason = e.to_string();
        LAST_REFUSAL.with(|last| *last.borrow_mut() = Some(reason.clone()));
        serde::de::Error::custom(reason)
    })
}

/// `D`'s custom error with `reason`, kept for [`take_refusal`] like a failed check's.
pub(crate) fn refuse<E: serde::de::Error>(reason: String) -> E {
    LAST_REFUSAL.with(|last| *last.borrow_mut() = Some(reason.clone()));
    E::custom(reason)
}

/// The message of the check that last refused deserialized data on this thread (the
/// innermost one: an outer check never runs once an inner one refused), and forgets it.
/// Call it once before deserializing, to forget a stale one, and once after a failure.
pub fn take_refusal() -> Option<String> {
    LAST_REFUSAL.with(|last| last.borrow_mut().take())
}

/// Implements `Deserialize` for `$ty` through its plain representation `$repr` and
/// `TryFrom<$repr>`, with [`deserialize_checked`].
#[macro_export]
macro_rules! checked_deserialize {
    ($ty:ty, $repr:ty) => {
        impl<'de> ::serde::Deserialize<'de> for $ty {
            fn deserialize<D: ::serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                $crate::deserialize_checked::<D, $repr, Self>(d)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use crate::{Dataset, Fit, ParamGuard};
    use crate::{LinearModel, LrParams};

    #[test]
    fn postcard_refusals_keep_their_reason() {
        let x = faer::Mat::from_fn(4, 1, |i, _| i as f64);
        let y: Vec<f64> = (0..4).map(|i| 2.0 * i as f64 + 1.0).collect();
        let model: LinearModel = LrParams::default()
            .check()
            .unwrap()
            .fit(&Dataset::new(x.as_ref(), &y).unwrap())
            .unwrap();
        let mut bytes = postcard::to_allocvec(&model).unwrap();
        // The last coefficient's eight bytes become NaN.
        let n = bytes.len();
        bytes[n - 8..].copy_from_slice(&f64::NAN.to_le_bytes());
        super::take_refusal();
        let e = postcard::from_bytes::<LinearModel>(&bytes).unwrap_err();
        assert_eq!(e.to_string(), "Serde Deserialization Error");
        let reason = super::take_refusal().expect("the check's reason is kept");
        assert!(reason.contains("NaN"), "{reason}");
        assert_eq!(super::take_refusal(), None, "taken once");
    }
}
