//! The Cholesky solver of small symmetric positive definite systems (LWR's local normal
//! equations), with the pivot test that refuses a (nearly) singular one.

/// A pivot this small relative to its diagonal entry means the local system has (nearly) no
/// information in that direction; solving would amplify rounding into the slopes.
const PIVOT_REL: f64 = 1e-13;

/// Solves `A x = r` in place for symmetric positive definite `A` (q × q, upper triangle
/// filled, row-major); `None` when a pivot is not clearly positive.
pub(crate) fn cholesky_solve(a: &mut [f64], r: &mut [f64], q: usize) -> Option<()> {
    // Upper factor U with A = UᵀU, stored over the upper triangle of `a`.
    for k in 0..q {
        let diag = a[k * q + k];
        let mut piv = diag;
        for i in 0..k {
            piv -= a[i * q + k] * a[i * q + k];
        }
        if !piv.is_finite() || piv <= PIVOT_REL * diag.abs() {
            return None;
        }
        let ukk = piv.sqrt();
        a[k * q + k] = ukk;
        for l in k + 1..q {
            let mut v = a[k * q + l];
            for i in 0..k {
                v -= a[i * q + k] * a[i * q + l];
            }
            a[k * q + l] = v / ukk;
        }
    }
    for k in 0..q {
        let mut v = r[k];
        for i in 0..k {
            v -= a[i * q + k] * r[i];
        }
        r[k] = v / a[k * q + k];
    }
    for k in (0..q).rev() {
        let mut v = r[k];
        for l in k + 1..q {
            v -= a[k * q + l] * r[l];
        }
        r[k] = v / a[k * q + k];
    }
    r.iter().all(|v| v.is_finite()).then_some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_small_system() {
        // A = [[4, 2], [2, 3]], x = [1, -1] → r = [2, -1].
        let mut a = vec![4.0, 2.0, 0.0, 3.0];
        let mut r = vec![2.0, -1.0];
        cholesky_solve(&mut a, &mut r, 2).unwrap();
        assert!((r[0] - 1.0).abs() < 1e-15 && (r[1] + 1.0).abs() < 1e-15, "{r:?}");
        let mut a = vec![1.0, 1.0, 0.0, 1.0];
        assert!(cholesky_solve(&mut a, &mut [1.0, 1.0], 2).is_none());
    }
}
