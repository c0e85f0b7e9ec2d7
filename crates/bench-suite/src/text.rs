//! The number formats and JSON form every text output of the crate shares.

use serde::Serialize;

/// A figure in scientific notation with three decimals (`–` for NaN), as the Markdown
/// tables print E.
pub(crate) fn sci(v: f64) -> String {
    if v.is_nan() { "–".into() } else { format!("{v:.3e}") }
}

/// A figure as a CSV field: in full, or empty for NaN.
pub(crate) fn csv_number(v: f64) -> String {
    if v.is_nan() { String::new() } else { format!("{v}") }
}

/// `value` as pretty-printed JSON (its fields in declaration order) with one trailing
/// newline.
pub(crate) fn pretty_json(value: &impl Serialize) -> String {
    let mut s =
        serde_json::to_string_pretty(value).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    s.push('\n');
    s
}
