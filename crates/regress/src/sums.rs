//! The running sums of a kernel-weighted prediction, `Σ w` and `Σ w y` in a fixed order
//! (LWPR's and RFWR's, `crate::incremental`), which pass over a term too small to change
//! either sum's bits without computing its exponential.
//!
//! A weight is `w = e^(−a)` (glibc's `exp`, within one unit in the last place). With
//! `t = a · log₂e` rounded (within a relative 2⁻⁵² of the exact exponent), `w` is below
//! `2^−(⌊t⌋−1)`. An addend below a quarter of a sum's unit in the last place rounds back
//! to that sum; for `w · y`, whose sign may point to the smaller spacing below a power of
//! two, the test asks for an eighth. The sums must be normal and `Σ w y` above 2⁻⁹²³, so
//! that the product's own rounding, even into the subnormals, stays below that; otherwise
//! nothing is passed over. Passing over a term that rounds away leaves the sums as adding
//! it would, so every later decision, and the result, is the full sum's bit for bit.

/// `Σ w` and `Σ w y`, with the least exponents at which a term rounds away.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WeightedSums {
    pub(crate) w: f64,
    pub(crate) wy: f64,
    /// The least `t` at which `w` is below a quarter unit of `Σ w` (∞: none).
    t_w: f64,
    /// With the biased exponent of `y` added, the least `t` at which `w · y` is below an
    /// eighth of a unit of `Σ w y`.
    t_wy: i64,
}

impl WeightedSums {
    pub(crate) const EMPTY: Self = Self { w: 0.0, wy: 0.0, t_w: f64::INFINITY, t_wy: 0 };

    /// Adds a term's weight `w` and weighted value `wy`.
    #[inline(always)]
    pub(crate) fn add(&mut self, w: f64, wy: f64) {
        self.w += w;
        self.wy += wy;
        let (e_w, e_wy) = (biased_exponent(self.w), biased_exponent(self.wy));
        let vouch = e_w >= 1 && (100..2047).contains(&e_wy);
        self.t_w = if vouch { (1078 - e_w) as f64 } else { f64::INFINITY };
        self.t_wy = 57 - e_wy;
    }

    /// Whether the term `w = e^(−a)`, `w · y` would leave both sums unchanged (false
    /// where that is not shown: a NaN `a` or `y` is never passed over).
    #[inline(always)]
    pub(crate) fn unchanged_by(&self, a: f64, y: f64) -> bool {
        self.unchanged_by_t(a * std::f64::consts::LOG2_E, biased_exponent(y))
    }

    #[inline(always)]
    fn unchanged_by_t(&self, t: f64, e_y: i64) -> bool {
        (t >= self.t_w) & (e_y < 2047) & (t >= (e_y + self.t_wy) as f64)
    }
}

/// The biased exponent field of `v` (0 for zero and subnormals, 2047 for ∞ and NaN).
#[inline(always)]
fn biased_exponent(v: f64) -> i64 {
    ((v.to_bits() >> 52) & 0x7ff) as i64
}

#[cfg(test)]
mod tests {
    use super::WeightedSums;

    /// A stream of uniform numbers in [−1, 1), the same on every run.
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    /// Sums and values over 120 binades and both signs, powers of two among them (where
    /// the spacing below is half the spacing above), and exponents `a` in [0, 120).
    fn cases(seed: u64, n: usize) -> impl Iterator<Item = (WeightedSums, f64, f64)> {
        let mut next = uniform(seed);
        (0..n).map(move |i| {
            let scale = |u: f64| 2f64.powi((u * 60.0) as i32);
            let w = if i % 7 == 0 { scale(next()) } else { scale(next()) * (1.0 + next().abs()) };
            let wy =
                if i % 5 == 0 { scale(next()).copysign(next()) } else { next() * scale(next()) };
            let y =
                if i % 3 == 0 { scale(next()).copysign(next()) } else { next() * scale(next()) };
            let mut sums = WeightedSums::EMPTY;
            sums.add(w, wy);
            (sums, (1.0 + next()) * 60.0, y)
        })
    }

    #[test]
    fn a_term_said_to_round_away_rounds_away() {
        let mut passed_over = 0;
        for (sums, a, y) in cases(11, 400_000) {
            if sums.unchanged_by(a, y) {
                passed_over += 1;
                let w = (-a).exp();
                assert_eq!((sums.w + w).to_bits(), sums.w.to_bits(), "{sums:?} a {a} w {w:e}");
                assert_eq!((sums.wy + w * y).to_bits(), sums.wy.to_bits(), "{sums:?} y {y:e}");
            }
        }
        // The test is only a test if many terms took the shortcut.
        assert!(passed_over > 100_000, "{passed_over}");
    }

    #[test]
    fn nothing_is_passed_over_that_the_sums_cannot_vouch_for() {
        let with = |w: f64, wy: f64| {
            let mut sums = WeightedSums::EMPTY;
            sums.add(w, wy);
            sums
        };
        assert!(with(1.0, 1.0).unchanged_by(700.0, 1.0));
        assert!(!WeightedSums::EMPTY.unchanged_by(700.0, 1.0));
        assert!(!with(1.0, 0.0).unchanged_by(700.0, 1.0));
        assert!(!with(1.0, 1e-300).unchanged_by(700.0, 1.0));
        assert!(!with(1.0, f64::INFINITY).unchanged_by(700.0, 1.0));
        assert!(!with(1.0, 1.0).unchanged_by(700.0, f64::INFINITY));
        assert!(!with(1.0, 1.0).unchanged_by(700.0, f64::NAN));
        assert!(!with(1.0, 1.0).unchanged_by(f64::NAN, 1.0));
        // e^−35 is above a quarter unit of 1.
        assert!(!with(1.0, 1.0).unchanged_by(35.0, 1.0));
        assert!(with(1.0, 1.0).unchanged_by(40.0, 1.0));
    }
}
