//! Checks of a set of demonstrations for data that are valid but suspicious: copies of
//! one recording, a robot that never moves, a force sensor that reads a constant, and
//! recordings at different sample rates, and single samples far outside the rest of
//! their channel ([`outlier_fence`]).

use crate::schema::Quantity;
use crate::trajectory::{Demonstration, TIME_UNIFORMITY_TOLERANCE};

/// The tail probability of the quantiles [`outlier_fence`] starts from: the 0.1 % and
/// 99.9 % quantiles of a channel, which up to one sample in a thousand on either side
/// cannot move.
pub const OUTLIER_QUANTILE: f64 = 1e-3;
/// How far beyond its quantiles a value must lie to be an outlier, in multiples of the
/// distance between them (see [`outlier_fence`]).
pub const OUTLIER_FENCE_SPANS: f64 = 3.0;

/// A demonstration moves "not at all" when every axis's position range is at most this
/// fraction of the largest range of that axis over the set (or exactly zero when the set
/// has one demonstration).
pub const MOTIONLESS_FRACTION: f64 = 1e-3;

/// Something suspicious about a set of demonstrations. Demonstrations are counted from 1
/// in messages ("demonstration 2"), as every error of the workspace counts them.
#[derive(Clone, Debug, PartialEq)]
pub enum DataWarning {
    /// Two demonstrations hold the same positions and forces, sample for sample: the
    /// difference between them is zero, so they add nothing a method could learn from.
    Identical {
        /// 0-based index of the first.
        first: usize,
        /// 0-based index of the second.
        second: usize,
    },
    /// No axis moves (see [`MOTIONLESS_FRACTION`]).
    Motionless {
        /// 0-based index.
        demonstration: usize,
    },
    /// The force of one axis has the same value at every sample (a disconnected or
    /// saturated sensor, a column of zeros).
    ConstantForce {
        /// 0-based index.
        demonstration: usize,
        /// The axis.
        axis: String,
        /// The value.
        value: f64,
    },
    /// The sample step differs from the first demonstration's.
    MixedRates {
        /// 0-based index.
        demonstration: usize,
        /// Its step (s).
        dt: f64,
        /// The first demonstration's step (s).
        first_dt: f64,
    },
    /// Samples of one channel lie outside that channel's [`outlier_fence`] over the set: a
    /// glitch of the logger or the sensor, or a wrong unit, that would widen every range
    /// a policy records and pull every fit towards it.
    Outlier {
        /// 0-based index.
        demonstration: usize,
        /// The axis.
        axis: String,
        /// The channel: [`Quantity::Length`] (`x_`), [`Quantity::Velocity`] (`v_`),
        /// [`Quantity::Acceleration`] (`a_`) or [`Quantity::Force`] (`f_`).
        quantity: Quantity,
        /// 0-based sample of the value farthest outside the fence.
        sample: usize,
        /// Its time (s).
        t: f64,
        /// Its value (SI units).
        value: f64,
        /// How many samples of this channel of this demonstration lie outside.
        count: usize,
        /// The fence `(low, high)`.
        fence: (f64, f64),
    },
}

impl DataWarning {
    /// The warning in words, each demonstration called by `name(index)` (0-based): a
    /// program that read them from files passes their paths, so nothing has to rewrite the
    /// message. [`Display`](std::fmt::Display) calls them "demonstration 1", "demonstration 2", ….
    ///
    /// ```
    /// use forcegen::motion::DataWarning;
    /// let w = DataWarning::Motionless { demonstration: 1 };
    /// let files = ["a.csv", "b.csv"];
    /// assert!(w.describe(|k| files[k].to_string()).starts_with("b.csv: the robot does not move"));
    /// ```
    pub fn describe(&self, name: impl Fn(usize) -> String) -> String {
        match self {
            Self::Identical { first, second } => format!(
                "{} is identical to {} (same positions and forces at every sample): a copy \
                 adds no information, and the difference set of GWDL and DLWR is zero for the \
                 pair",
                name(*second),
                name(*first)
            ),
            Self::Motionless { demonstration } => format!(
                "{}: the robot does not move (every axis stays within {} of the range the \
                 others cover); the policy learns nothing about motion from it",
                name(*demonstration),
                MOTIONLESS_FRACTION
            ),
            Self::ConstantForce { demonstration, axis, value } => format!(
                "{}: the force of axis `{axis}` is {value} at every sample (is the sensor \
                 connected?)",
                name(*demonstration)
            ),
            Self::MixedRates { demonstration, dt, first_dt } => format!(
                "{}: sampled every {dt} s ({} Hz), {} every {first_dt} s ({} Hz); resample \
                 them onto one rate before aligning (`--rate {}` on the command line, \
                 `ReadOptions::resample` in the library)",
                name(*demonstration),
                rate_hz(*dt),
                name(0),
                rate_hz(*first_dt),
                rate_hz(*first_dt)
            ),
            Self::Outlier { demonstration, axis, quantity, sample, t, value, count, fence } => {
                format!(
                    "{}: sample {} (t = {t} s): `{}_{axis}` = {value:?} is an outlier, outside \
                     [{}, {}], {OUTLIER_FENCE_SPANS} times the span of the channel's 0.1 %–99.9 % \
                     quantiles beyond them{}",
                    name(*demonstration),
                    sample + 1,
                    quantity.role(),
                    fence.0,
                    fence.1,
                    if *count > 1 {
                        format!(" ({count} samples of the channel lie outside)")
                    } else {
                        String::new()
                    }
                )
            }
        }
    }
}

/// A sample step's rate in Hz to a millionth of a hertz: a mean step of 0.0010000000000000002
/// s is "1000 Hz", not "999.9999999999998 Hz".
fn rate_hz(dt: f64) -> f64 {
    (1e6 / dt).round() / 1e6
}

impl std::fmt::Display for DataWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe(|k| format!("demonstration {}", k + 1)))
    }
}

fn range(x: &[f64]) -> f64 {
    let (lo, hi) =
        x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    hi - lo
}

/// The interval outside which a value of a channel is an outlier: with `lo` and `hi` the
/// [`OUTLIER_QUANTILE`] and `1 − OUTLIER_QUANTILE` quantiles of `values` (the nearest
/// ranks), `[lo − k·(hi − lo), hi + k·(hi − lo)]` with `k` = [`OUTLIER_FENCE_SPANS`].
/// Up to one value in a thousand on either side moves neither quantile, so a few glitches
/// do not widen the fence that finds them, while a channel's own transients (a plunge, a
/// stop) lie within a few spans of its bulk. `None` for no values or a non-finite one.
///
/// ```
/// use forcegen::motion::outlier_fence;
/// let mut f: Vec<f64> = (0..5000).map(|k| (k as f64 * 1e-3).sin()).collect();
/// f[1234] = 1e99;
/// let (lo, hi) = outlier_fence(&f).unwrap();
/// assert!(lo < -1.0 && hi > 1.0 && hi < 10.0);
/// ```
pub fn outlier_fence(values: &[f64]) -> Option<(f64, f64)> {
    if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut v = values.to_vec();
    let n = v.len();
    let rank = |q: f64| ((q * (n - 1) as f64).round() as usize).min(n - 1);
    let (r_lo, r_hi) = (rank(OUTLIER_QUANTILE), rank(1.0 - OUTLIER_QUANTILE));
    let lo = *v.select_nth_unstable_by(r_lo, f64::total_cmp).1;
    let hi = *v.select_nth_unstable_by(r_hi, f64::total_cmp).1;
    let pad = OUTLIER_FENCE_SPANS * (hi - lo);
    Some((lo - pad, hi + pad))
}

/// The channels of `demos` with outliers: for every axis and every quantity of
/// `quantities` (positions, velocities, accelerations or forces; time is checked by the
/// uniform-grid rule instead), the [`outlier_fence`] of that channel over every
/// demonstration that has the first one's axes, then per demonstration one
/// [`DataWarning::Outlier`] naming the sample farthest outside it. In demonstration,
/// axis, then `quantities` order.
pub fn find_outliers(demos: &[Demonstration], quantities: &[Quantity]) -> Vec<DataWarning> {
    let mut out = Vec::new();
    let Some(first) = demos.first() else { return out };
    let same: Vec<usize> = (0..demos.len()).filter(|&k| demos[k].axes() == first.axes()).collect();
    fn channel(d: &Demonstration, i: usize, q: Quantity) -> Option<&[f64]> {
        match q {
            Quantity::Length => Some(d.trajectory().position(i)),
            Quantity::Velocity => Some(d.trajectory().velocity(i)),
            Quantity::Acceleration => Some(d.trajectory().acceleration(i)),
            Quantity::Force => Some(d.force(i)),
            Quantity::Time => None,
        }
    }
    let mut fences = Vec::new();
    for i in 0..first.axes().len() {
        for &q in quantities {
            let mut pooled = Vec::new();
            for &k in &same {
                pooled.extend_from_slice(channel(&demos[k], i, q).unwrap_or_default());
            }
            fences.push(outlier_fence(&pooled));
        }
    }
    for &k in &same {
        let d = &demos[k];
        for (i, axis) in d.axes().iter().enumerate() {
            for (j, &q) in quantities.iter().enumerate() {
                let (Some(vals), Some((lo, hi))) =
                    (channel(d, i, q), fences[i * quantities.len() + j])
                else {
                    continue;
                };
                let beyond = |v: f64| (lo - v).max(v - hi);
                let mut count = 0;
                let mut worst: Option<usize> = None;
                for (s, &v) in vals.iter().enumerate() {
                    if beyond(v) > 0.0 {
                        count += 1;
                        if worst.is_none_or(|w| beyond(v) > beyond(vals[w])) {
                            worst = Some(s);
                        }
                    }
                }
                if let Some(sample) = worst {
                    out.push(DataWarning::Outlier {
                        demonstration: k,
                        axis: axis.clone(),
                        quantity: q,
                        sample,
                        t: d.t()[sample],
                        value: vals[sample],
                        count,
                        fence: (lo, hi),
                    });
                }
            }
        }
    }
    out
}

/// The suspicious things about `demos`, in a fixed order: identical pairs, motionless
/// demonstrations, constant forces, sample rates, then outliers of the positions and
/// forces ([`find_outliers`]; velocities and accelerations are left to the caller, who
/// knows whether they were logged or computed from the positions). An empty list says
/// nothing was found. Demonstrations with different axes are compared on their positions only where
/// the axes agree (the alignment refuses different axes with its own error).
pub fn inspect_demonstrations(demos: &[Demonstration]) -> Vec<DataWarning> {
    let mut out = Vec::new();
    for (j, b) in demos.iter().enumerate() {
        if let Some(i) = demos[..j].iter().position(|a| same_recording(a, b)) {
            out.push(DataWarning::Identical { first: i, second: j });
        }
    }
    let axes = demos.first().map_or(0, |d| d.axes().len());
    let widest: Vec<f64> = (0..axes)
        .map(|i| {
            demos
                .iter()
                .filter(|d| d.axes().len() == axes)
                .map(|d| range(d.trajectory().position(i)))
                .fold(0.0, f64::max)
        })
        .collect();
    for (k, d) in demos.iter().enumerate() {
        let n_axes = d.axes().len();
        let still = (0..n_axes).all(|i| {
            let r = range(d.trajectory().position(i));
            let w = if n_axes == axes { widest[i] } else { r };
            r == 0.0 || (demos.len() > 1 && r <= MOTIONLESS_FRACTION * w)
        });
        if still {
            out.push(DataWarning::Motionless { demonstration: k });
        }
    }
    for (k, d) in demos.iter().enumerate() {
        for (i, axis) in d.axes().iter().enumerate() {
            let f = d.force(i);
            if range(f) == 0.0 {
                out.push(DataWarning::ConstantForce {
                    demonstration: k,
                    axis: axis.clone(),
                    value: f[0],
                });
            }
        }
    }
    if let Some(first) = demos.first() {
        let first_dt = first.dt();
        for (k, d) in demos.iter().enumerate().skip(1) {
            if (d.dt() / first_dt - 1.0).abs() > TIME_UNIFORMITY_TOLERANCE {
                out.push(DataWarning::MixedRates { demonstration: k, dt: d.dt(), first_dt });
            }
        }
    }
    out.extend(find_outliers(demos, &[Quantity::Length, Quantity::Force]));
    out
}

fn same_recording(a: &Demonstration, b: &Demonstration) -> bool {
    a.len() == b.len()
        && a.axes() == b.axes()
        && (0..a.axes().len()).all(|i| {
            a.trajectory().position(i) == b.trajectory().position(i) && a.force(i) == b.force(i)
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Trajectory;

    fn demo(n: usize, dt: f64, scale: f64, force: impl Fn(f64) -> f64) -> Demonstration {
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let x: Vec<f64> = t.iter().map(|t| scale * t.sin()).collect();
        let f: Vec<f64> = t.iter().map(|&t| force(t)).collect();
        let z = vec![0.0; n];
        let tr = Trajectory::new(vec!["n".into()], t, vec![x], vec![z.clone()], vec![z]).unwrap();
        Demonstration::new(tr, vec![f]).unwrap()
    }

    #[test]
    fn a_clean_set_has_no_warnings() {
        let demos = [demo(100, 1e-3, 1.0, |t| t), demo(120, 1e-3, 1.1, |t| 2.0 * t)];
        assert!(inspect_demonstrations(&demos).is_empty());
    }

    #[test]
    fn each_suspicious_case_is_named() {
        let demos = [
            demo(100, 1e-3, 1.0, |t| t),
            demo(100, 1e-3, 1.0, |t| t),
            demo(100, 1e-3, 1e-5, |t| t),
            demo(100, 1e-3, 1.0, |_| 0.0),
            demo(50, 2e-3, 1.0, |t| t),
        ];
        let w = inspect_demonstrations(&demos);
        assert_eq!(
            w,
            [
                DataWarning::Identical { first: 0, second: 1 },
                DataWarning::Motionless { demonstration: 2 },
                DataWarning::ConstantForce { demonstration: 3, axis: "n".into(), value: 0.0 },
                DataWarning::MixedRates { demonstration: 4, dt: 2e-3, first_dt: 1e-3 },
            ]
        );
        let text: Vec<String> = w.iter().map(ToString::to_string).collect();
        assert!(text[0].contains("demonstration 2 is identical to demonstration 1"), "{}", text[0]);
        assert!(text[1].contains("demonstration 3") && text[1].contains("does not move"));
        assert!(text[2].contains("axis `n`") && text[2].contains("every sample"));
        assert!(text[3].contains("(500 Hz)") && text[3].contains("`--rate 1000`"), "{}", text[3]);
    }

    #[test]
    fn one_still_demonstration_alone_is_motionless_only_when_exactly_still() {
        assert!(inspect_demonstrations(&[demo(100, 1e-3, 1e-5, |t| t)]).is_empty());
        assert_eq!(
            inspect_demonstrations(&[demo(100, 1e-3, 0.0, |t| t)]),
            [DataWarning::Motionless { demonstration: 0 }]
        );
    }

    #[test]
    fn one_wild_force_sample_is_an_outlier_named_with_its_sample_and_value() {
        let mut bad = demo(2000, 1e-3, 1.0, |t| 10.0 * t.sin());
        let clean = demo(2000, 1e-3, 1.1, |t| 9.0 * t.sin());
        let mut f = bad.force(0).to_vec();
        f[700] = 1e99;
        bad = Demonstration::new(bad.trajectory().clone(), vec![f]).unwrap();
        let w = inspect_demonstrations(&[clean.clone(), bad]);
        assert_eq!(w.len(), 1, "{w:?}");
        let DataWarning::Outlier { demonstration, quantity, sample, value, count, fence, .. } =
            &w[0]
        else {
            panic!("{w:?}")
        };
        assert_eq!(
            (*demonstration, *quantity, *sample, *value, *count),
            (1, Quantity::Force, 700, 1e99, 1)
        );
        // The fence is set by the bulk of the data, not widened by the outlier.
        assert!(fence.1 < 100.0, "{fence:?}");
        let text = w[0].to_string();
        assert!(
            text.starts_with("demonstration 2: sample 701 (t = 0.7")
                && text.contains("`f_n` = 1e99"),
            "{text}"
        );
        // A clean set: nothing.
        assert!(
            inspect_demonstrations(&[clean.clone(), clean])
                .iter()
                .all(|w| !matches!(w, DataWarning::Outlier { .. }))
        );
    }

    #[test]
    fn the_fence_ignores_up_to_one_sample_in_a_thousand_on_either_side() {
        let mut v: Vec<f64> = (0..10_000).map(|k| k as f64 / 10_000.0).collect();
        let (lo, hi) = outlier_fence(&v).unwrap();
        v[3] = -1e300;
        v[9] = 1e300;
        assert_eq!(
            outlier_fence(&v).map(|(l, h)| (l < lo + 1e-3, h > hi - 1e-3)),
            Some((true, true))
        );
        assert!(outlier_fence(&v).unwrap().1 < 5.0);
        assert_eq!(outlier_fence(&[]), None);
        assert_eq!(outlier_fence(&[1.0, f64::NAN]), None);
    }
}
