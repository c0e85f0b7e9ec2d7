//! The shape every method shares: unchecked parameters → [`ParamGuard::check`] → checked
//! parameters → [`Fit::fit`] on a [`Dataset`] → a model that implements [`Predict`].

use crate::choices::{Centres, FitOrder};
use crate::data::Dataset;
use crate::error::Result;
use crate::predict::Predict;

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

/// Why a value is outside its parameter's domain: the value as the error shows it (`None`:
/// the value itself) and what the parameter must satisfy.
pub(crate) struct Refusal {
    pub(crate) value: Option<String>,
    pub(crate) reason: String,
}

impl Refusal {
    /// A refusal of the value itself.
    pub(crate) fn because(reason: impl Into<String>) -> Self {
        Self { value: None, reason: reason.into() }
    }
}

/// The values a parameter of type `T` may take: its one check, and the words the help text
/// uses for it.
pub(crate) trait Domain<T: ?Sized> {
    /// `Ok` when `value` is in the domain.
    fn admit(&self, value: &T) -> std::result::Result<(), Refusal>;
    /// The domain in a few words (`> 0`, `[0, 1)`, `1 to 10000`).
    fn describe(&self) -> String;
    /// The smallest and largest whole number of a count's domain (`None`: not a count).
    fn range(&self) -> Option<(usize, usize)> {
        None
    }
}

/// A parameter's value as an error message and the help text show it.
pub(crate) trait ShowValue {
    fn show(&self) -> String;
}

macro_rules! show_by_display {
    ($($ty:ty),*) => {
        $(impl ShowValue for $ty {
            fn show(&self) -> String {
                self.to_string()
            }
        })*
    };
}
show_by_display!(f64, usize, bool);

impl ShowValue for Vec<f64> {
    fn show(&self) -> String {
        if self.is_empty() {
            "[] (all 1)".into()
        } else {
            self.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
        }
    }
}

/// A parameter's value read from text (`set`, the CLI's `--set`): `Err` holds the text that
/// did not parse and why.
pub(crate) trait FromText: Sized {
    fn from_text(text: &str) -> std::result::Result<Self, (String, &'static str)>;
}

impl FromText for f64 {
    fn from_text(text: &str) -> std::result::Result<Self, (String, &'static str)> {
        text.trim().parse().map_err(|_| (text.to_string(), "not a number"))
    }
}

impl FromText for usize {
    fn from_text(text: &str) -> std::result::Result<Self, (String, &'static str)> {
        text.trim().parse().map_err(|_| (text.to_string(), "not a non-negative integer"))
    }
}

impl FromText for bool {
    fn from_text(text: &str) -> std::result::Result<Self, (String, &'static str)> {
        match text.trim() {
            "true" => Ok(true),
            "false" => Ok(false),
            _ => Err((text.to_string(), "expected `true` or `false`")),
        }
    }
}

/// One number for every input, or a comma-separated list.
impl FromText for Vec<f64> {
    fn from_text(text: &str) -> std::result::Result<Self, (String, &'static str)> {
        text.split(',').map(f64::from_text).collect()
    }
}

/// Any value (a flag, an order).
pub(crate) struct Free;

impl<T: ?Sized> Domain<T> for Free {
    fn admit(&self, _: &T) -> std::result::Result<(), Refusal> {
        Ok(())
    }
    fn describe(&self) -> String {
        "any".into()
    }
}

/// Finite and > 0.
pub(crate) struct Positive;

impl Domain<f64> for Positive {
    fn admit(&self, v: &f64) -> std::result::Result<(), Refusal> {
        if v.is_finite() && *v > 0.0 {
            Ok(())
        } else {
            Err(Refusal::because("must be finite and > 0"))
        }
    }
    fn describe(&self) -> String {
        "> 0".into()
    }
}

/// Finite and ≥ 0.
pub(crate) struct NonNegative;

impl Domain<f64> for NonNegative {
    fn admit(&self, v: &f64) -> std::result::Result<(), Refusal> {
        if v.is_finite() && *v >= 0.0 {
            Ok(())
        } else {
            Err(Refusal::because("must be finite and ≥ 0"))
        }
    }
    fn describe(&self) -> String {
        "≥ 0".into()
    }
}

/// Whether an end of an interval belongs to it.
#[derive(Clone, Copy)]
pub(crate) enum End {
    Open,
    Closed,
}

/// Within 0 to 1, each end open or closed.
pub(crate) struct Unit(pub(crate) End, pub(crate) End);

impl Domain<f64> for Unit {
    fn admit(&self, v: &f64) -> std::result::Result<(), Refusal> {
        let lo = match self.0 {
            End::Open => *v > 0.0,
            End::Closed => *v >= 0.0,
        };
        let hi = match self.1 {
            End::Open => *v < 1.0,
            End::Closed => *v <= 1.0,
        };
        if lo && hi {
            Ok(())
        } else {
            Err(Refusal::because(format!("must lie in {}", self.describe())))
        }
    }
    fn describe(&self) -> String {
        let l = if matches!(self.0, End::Open) { "(0" } else { "[0" };
        let h = if matches!(self.1, End::Open) { "1)" } else { "1]" };
        format!("{l}, {h}")
    }
}

/// Finite and above another parameter's value (`name`, `value`).
pub(crate) struct Above(pub(crate) &'static str, pub(crate) f64);

impl Domain<f64> for Above {
    fn admit(&self, v: &f64) -> std::result::Result<(), Refusal> {
        if v.is_finite() && *v > self.1 {
            Ok(())
        } else {
            Err(Refusal::because(format!("must be finite and > {} = {}", self.0, self.1)))
        }
    }
    fn describe(&self) -> String {
        format!("> {}", self.0)
    }
}

/// A whole number from `min` to `max`, with why the bound is there.
pub(crate) struct Count(pub(crate) usize, pub(crate) usize, pub(crate) &'static str);

impl Domain<usize> for Count {
    fn admit(&self, v: &usize) -> std::result::Result<(), Refusal> {
        if (self.0..=self.1).contains(v) {
            Ok(())
        } else {
            let why = if self.2.is_empty() { String::new() } else { format!(": {}", self.2) };
            Err(Refusal::because(format!("must lie in {} to {}{why}", self.0, self.1)))
        }
    }
    fn describe(&self) -> String {
        format!("{} to {}", self.0, self.1)
    }
    fn range(&self) -> Option<(usize, usize)> {
        Some((self.0, self.1))
    }
}

/// Every entry finite and > 0.
pub(crate) struct EachPositive;

impl Domain<Vec<f64>> for EachPositive {
    fn admit(&self, v: &Vec<f64>) -> std::result::Result<(), Refusal> {
        match v.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            None => Ok(()),
            Some(bad) => Err(Refusal {
                value: Some(bad.to_string()),
                reason: "every entry must be finite and > 0".into(),
            }),
        }
    }
    fn describe(&self) -> String {
        "each > 0".into()
    }
}

/// Checks `value` of the parameter `name` against `domain`.
pub(crate) fn admit<T: ShowValue + ?Sized>(
    name: &'static str,
    value: &T,
    domain: &impl Domain<T>,
) -> Result<()> {
    domain
        .admit(value)
        .map_err(|r| crate::error::invalid(name, r.value.unwrap_or_else(|| value.show()), r.reason))
}

/// One line of a parameter table's help text: the doc's first clause (up to `. ` or `: `;
/// a table's docs leave the domain and the default to the table), the domain and the
/// default.
pub(crate) fn help_line(name: &str, doc: &str, domain: &str, default: &str) -> String {
    let doc = doc_text(doc);
    let mut first = doc.as_str();
    for stop in [". ", ": "] {
        if let Some(i) = first.find(stop) {
            first = &first[..i];
        }
    }
    let first = first.trim().trim_end_matches('.');
    format!("  {name:<14} {first} ({domain}; default {default})\n")
}

/// A table row's doc as plain text: white space folded, intra-doc links as code.
pub(crate) fn doc_text(doc: &str) -> String {
    let doc = doc.split_whitespace().collect::<Vec<_>>().join(" ");
    doc.replace("[`", "`").replace("`]", "`")
}

/// A parameter's value as a front end passes it ([`ParamTable::set_value`]) and as a table
/// gives its default ([`ParamSpec::default`]).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// A real number (`f64`).
    Real(f64),
    /// A whole number (`usize`).
    Count(usize),
    /// A flag.
    Flag(bool),
    /// A list of real numbers (`norm_in`).
    Reals(Vec<f64>),
    /// The row order of a fit.
    Order(FitOrder),
    /// LWR's centre placement.
    Centres(Centres),
}

/// One row of a learner's parameter table, for a front end that builds its own arguments
/// from the table (the Python package's keyword arguments).
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSpec {
    /// The parameter's name (the builder setter's, and the key of `set` when keyed).
    pub name: &'static str,
    /// Whether `set` and the CLI's `--set` take it by key.
    pub keyed: bool,
    /// What it means (the table's doc, as plain text).
    pub doc: String,
    /// Its domain in a few words, as the help text shows it (`> 0`, `[0, 1)`).
    pub domain: String,
    /// A count's smallest and largest value.
    pub range: Option<(usize, usize)>,
    /// Its default.
    pub default: ParamValue,
}

/// The parameter table of a learner, as front ends read and fill it: implemented by every
/// unchecked params type that `learner_params!` declares.
pub trait ParamTable: Default {
    /// The method's name in messages (`LWPR`).
    const METHOD: &'static str;
    /// Every row of the table, in its order, with the defaults of `Self::default()` (a
    /// domain that reads another parameter is described against its default).
    fn specs() -> Vec<ParamSpec>;
    /// Sets the parameter `name` to `value`: an unknown name, or a value of another type
    /// than the parameter's, is [`crate::Error::InvalidParameter`]. The domains are checked
    /// by `check`, as for the builder setters.
    fn set_value(&mut self, name: &str, value: ParamValue) -> Result<()>;
}

/// The parameter types of the tables, to and from [`ParamValue`].
pub(crate) trait TableValue: Sized {
    fn to_value(&self) -> ParamValue;
    fn from_value(value: ParamValue) -> Option<Self>;
}

macro_rules! table_value {
    ($($ty:ty => $variant:ident by $copy:ident),*) => {
        $(impl TableValue for $ty {
            fn to_value(&self) -> ParamValue {
                let value: &$ty = self;
                ParamValue::$variant(table_value!(@$copy value))
            }
            fn from_value(value: ParamValue) -> Option<Self> {
                match value {
                    ParamValue::$variant(v) => Some(v),
                    _ => None,
                }
            }
        })*
    };
    (@copy $v:ident) => {
        *$v
    };
    (@clone $v:ident) => {
        $v.clone()
    };
}
table_value!(
    f64 => Real by copy,
    usize => Count by copy,
    bool => Flag by copy,
    Vec<f64> => Reals by clone,
    FitOrder => Order by copy,
    Centres => Centres by clone
);

/// The parameters of a learner, declared once: from one table (name, type, default, domain,
/// doc) it yields the unchecked builder, the checked type with its getters and its checked
/// serde, the key type and list, `set(key, value)`, the one check of each parameter and the
/// help text of the CLI's `--set` (docs/decisions/0078-parameter-tables.md).
///
/// ```text
/// learner_params! {
///     method: "LWPR",
///     /// unchecked docs
///     unchecked: LwprParams,
///     /// checked docs
///     checked: LwprValidParams,
///     /// key docs
///     keys: LwprKey,
///     rows(p) {
///         /// doc
///         name [key]: Type = default => domain;      // settable by key
///         name: Type as &Borrowed = default => domain; // not settable; borrowed getter
///     }
/// }
/// ```
/// A domain may read the other parameters through `p` (the checked parameters being
/// checked), as `w_prune`'s `Above("w_gen", p.w_gen)`.
macro_rules! learner_params {
    (
        method: $method:literal,
        $(#[$umeta:meta])*
        unchecked: $unchecked:ident,
        $(#[$cmeta:meta])*
        checked: $checked:ident,
        $(#[$kmeta:meta])*
        keys: $keys:ident,
        rows($p:ident) {
            $(
                $(#[doc = $doc:literal])*
                $name:ident $([$key:ident])? : $ty:ty $(as $get:ty)? = $default:expr => $domain:expr;
            )*
        }
    ) => {
        $(#[$cmeta])*
        #[derive(Clone, Debug, PartialEq, ::serde::Serialize)]
        pub struct $checked {
            $(pub(crate) $name: $ty,)*
        }

        impl<'de> ::serde::Deserialize<'de> for $checked {
            fn deserialize<D: ::serde::Deserializer<'de>>(d: D) -> ::std::result::Result<Self, D::Error> {
                /// The serialized form: the same fields, checked on the way in.
                #[derive(::serde::Deserialize)]
                struct Repr {
                    $($name: $ty,)*
                }
                impl TryFrom<Repr> for $checked {
                    type Error = $crate::error::Error;
                    fn try_from(r: Repr) -> $crate::error::Result<Self> {
                        let p = $checked { $($name: r.$name,)* };
                        p.check_all()?;
                        Ok(p)
                    }
                }
                $crate::deserialize_checked::<D, Repr, Self>(d)
            }
        }

        $(#[$umeta])*
        #[derive(Clone, Debug, PartialEq)]
        pub struct $unchecked($checked);

        impl Default for $unchecked {
            fn default() -> Self {
                Self($checked { $($name: $default,)* })
            }
        }

        impl $unchecked {
            $(
                $(#[doc = $doc])*
                #[doc = ""]
                #[doc = concat!("Default `", stringify!($default), "`; domain `", stringify!($domain), "`.")]
                pub fn $name(mut self, $name: $ty) -> Self {
                    self.0.$name = $name;
                    self
                }
            )*

            #[doc = concat!("The parameter names accepted by [`", stringify!($unchecked), "::set`] (and the CLI's `--set`).")]
            pub const KEYS: &[&str] = &[$($($crate::params::learner_params!(@pick $key stringify!($name)),)?)*];

            /// Sets one parameter from text: numbers as Rust parses them, booleans as
            /// `true`/`false`, a list as one number or comma-separated numbers. Only the text
            /// is checked here (an unknown key, a value that does not parse); the domains are
            /// checked by `check`.
            pub fn set(&mut self, key: &str, value: &str) -> $crate::error::Result<()> {
                let key: $keys = key.parse()?;
                self.set_key(key, value)
            }

            /// [`Self::set`] with a typed key.
            pub fn set_key(&mut self, key: $keys, value: &str) -> $crate::error::Result<()> {
                use $crate::params::FromText as _;
                let bad = |(text, why): (String, &'static str)| {
                    $crate::error::invalid(key.name(), text, why)
                };
                match key {
                    $($(
                        $keys::$name => {
                            let _ = stringify!($key);
                            self.0.$name = <$ty>::from_text(value).map_err(bad)?
                        }
                    )?)*
                }
                Ok(())
            }

            /// Checks one parameter against its domain alone (those whose domain reads
            /// another parameter against its current value here).
            pub fn check_key(&self, key: $keys) -> $crate::error::Result<()> {
                let $p = &self.0;
                match key {
                    $($(
                        $keys::$name => {
                            let _ = stringify!($key);
                            $crate::params::admit(stringify!($name), &$p.$name, &$domain)
                        }
                    )?)*
                }
            }

            /// The help text of the keys: one line each with its meaning, domain and default.
            pub fn help() -> String {
                let defaults = Self::default();
                let $p = &defaults.0;
                let mut out = String::new();
                $(
                    $crate::params::learner_params!(
                        @help out, [$($key)?], stringify!($name), concat!($($doc, " ",)*),
                        $crate::params::Domain::<$ty>::describe(&$domain),
                        $crate::params::ShowValue::show(&$p.$name)
                    );
                )*
                out
            }
        }

        $(#[$kmeta])*
        #[allow(non_camel_case_types)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $keys {
            $($(
                #[doc = concat!("`", stringify!($name), "`: see [`", stringify!($unchecked), "::", stringify!($name), "`].")]
                #[doc = concat!("<!-- ", stringify!($key), " -->")]
                $name,
            )?)*
        }

        impl $keys {
            /// Every key, in the table's order.
            pub const ALL: &[$keys] = &[$($($crate::params::learner_params!(@pick $key $keys::$name),)?)*];

            /// The key as `set` and the CLI's `--set` spell it.
            pub fn name(self) -> &'static str {
                match self {
                    $($(
                        $keys::$name => $crate::params::learner_params!(@pick $key stringify!($name)),
                    )?)*
                }
            }
        }

        impl ::std::fmt::Display for $keys {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl ::std::str::FromStr for $keys {
            type Err = $crate::error::Error;
            fn from_str(key: &str) -> $crate::error::Result<Self> {
                Self::ALL.iter().copied().find(|k| k.name() == key).ok_or_else(|| {
                    $crate::error::invalid(
                        "key",
                        key,
                        format!(
                            concat!("unknown ", $method, " parameter; expected one of {}"),
                            $unchecked::KEYS.join(", ")
                        ),
                    )
                })
            }
        }

        $crate::params::learner_params!(@getters $checked; $($(#[doc = $doc])* $name: $ty $(as $get)?;)*);

        impl $checked {
            /// The one check of every parameter against its domain, in the table's order.
            pub(crate) fn check_all(&self) -> $crate::error::Result<()> {
                let $p = self;
                $($crate::params::admit(stringify!($name), &$p.$name, &$domain)?;)*
                Ok(())
            }
        }

        impl $crate::params::ParamTable for $unchecked {
            const METHOD: &'static str = $method;

            fn specs() -> Vec<$crate::params::ParamSpec> {
                use $crate::params::TableValue as _;
                let defaults = Self::default();
                let $p = &defaults.0;
                vec![$(
                    $crate::params::ParamSpec {
                        name: stringify!($name),
                        keyed: $crate::params::learner_params!(@keyed $($key)?),
                        doc: $crate::params::doc_text(concat!($($doc, " ",)*)),
                        domain: $crate::params::Domain::<$ty>::describe(&$domain),
                        range: $crate::params::Domain::<$ty>::range(&$domain),
                        default: $p.$name.to_value(),
                    },
                )*]
            }

            fn set_value(
                &mut self,
                name: &str,
                value: $crate::params::ParamValue,
            ) -> $crate::error::Result<()> {
                use $crate::params::TableValue as _;
                $(
                    if name == stringify!($name) {
                        let shown = format!("{value:?}");
                        self.0.$name = <$ty>::from_value(value).ok_or_else(|| {
                            $crate::error::invalid(
                                stringify!($name),
                                shown,
                                format!(
                                    "expected {}",
                                    ::std::any::type_name::<$ty>()
                                ),
                            )
                        })?;
                        return Ok(());
                    }
                )*
                Err($crate::error::invalid(
                    "name",
                    name,
                    format!(
                        concat!("unknown ", $method, " parameter; expected one of {}"),
                        [$(stringify!($name)),*].join(", ")
                    ),
                ))
            }
        }

        $crate::params::param_guard!($unchecked, $checked);
    };
    (@pick $key:ident $e:expr) => {
        $e
    };
    (@keyed) => {
        false
    };
    (@keyed $key:ident) => {
        true
    };
    (@help $out:ident, [], $($rest:tt)*) => {};
    (@help $out:ident, [$key:ident], $name:expr, $doc:expr, $domain:expr, $default:expr) => {
        $out.push_str(&$crate::params::help_line($name, $doc, &$domain, &$default))
    };
    (@getters $checked:ident; $($(#[doc = $doc:literal])* $name:ident : $ty:ty $(as $get:ty)?;)*) => {
        impl $checked {
            $($crate::params::learner_params!(@getter $(#[doc = $doc])* $name: $ty $(as $get)?);)*
        }
    };
    (@getter $(#[doc = $doc:literal])* $name:ident : $ty:ty) => {
        $(#[doc = $doc])*
        pub fn $name(&self) -> $ty {
            self.$name
        }
    };
    (@getter $(#[doc = $doc:literal])* $name:ident : $ty:ty as $get:ty) => {
        $(#[doc = $doc])*
        pub fn $name(&self) -> $get {
            &self.$name
        }
    };
}
pub(crate) use learner_params;
