//! The two readings of the paper's Eq. 12 for DLWR's first term.
//!
//! Eq. 11 writes the policy at the query `s′ = s_min + (s′ − s_min)` as LWR, so its
//! weights `w_m` are taken at `s′`; Eq. 12 splits the sum into
//! `π_j = Σ w_m π_m(s_min) / Σ w_m` and `Δπ_j`, and Eq. 13 then writes the first term as
//! `π_j(s_min)`, which reads as LWR evaluated at `s_min`, weights included. The two agree
//! when `s′ = s_min` and differ elsewhere. `Δπ` has its own fields in the space of
//! differences (Section 4.2: "the w_m of π_j and Δπ_j are separately defined"), so it is
//! evaluated at `s′ − s_min` in both readings; GWDL's `w` is one global linear model
//! without weights, so Eq. 10 has a single reading. The choice is recorded in
//! `docs/decisions/0021-eq12-weights.md`.

use motion::Trajectory;
use rayon::prelude::*;
use regress::{LWR_MIN_WEIGHT, LwrModel, Predict};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::inputs::MAX_INPUTS;
use crate::limits::Status;
use crate::methods::AxisModel;
use crate::nearest::Cursor;
use crate::policy::{ForceProfile, TaskPolicy};

/// Where DLWR's first term `π_j` takes its LWR weights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Eq12Weights {
    /// Eq. 13's notation `π_j(s_min)`: π evaluated at `s_min`, weights included (what
    /// [`TaskPolicy::force_profile`] computes).
    AtNearest,
    /// Eq. 11: the weights `w_m(s′)` of the query, applied to the local models at `s_min`.
    AtQuery,
}

impl Eq12Weights {
    /// The name in reports (`s_min`, `s′`).
    pub fn name(self) -> &'static str {
        match self {
            Self::AtNearest => "s_min",
            Self::AtQuery => "s′",
        }
    }
}

/// π's fields in z-units, unpacked once for evaluation at many queries.
struct Fields {
    centres: Vec<Vec<f64>>,
    local: Vec<(Vec<f64>, f64)>,
    inv2s2: f64,
}

impl Fields {
    fn of(pi: &LwrModel) -> Self {
        let bandwidth = pi.params().bandwidth();
        Self {
            centres: pi.centres_z(),
            local: pi.local_models(),
            inv2s2: 0.5 / (bandwidth * bandwidth),
        }
    }

    /// `Σ w_m(z_q) π_m(z_min) / Σ w_m(z_q)`; when every weight at the query is below
    /// [`LWR_MIN_WEIGHT`], the local model of the field nearest the query, at `z_min` (the
    /// fallback LWR itself uses).
    fn weighted_at(&self, zq: &[f64], zmin: &[f64]) -> f64 {
        let (mut wsum, mut ysum, mut wmax) = (0.0, 0.0, 0.0f64);
        let (mut near_d2, mut near_y) = (f64::INFINITY, 0.0);
        for (c, (b, a)) in self.centres.iter().zip(&self.local) {
            let mut d2 = 0.0;
            let mut local = *a;
            for j in 0..c.len() {
                let u = zq[j] - c[j];
                d2 += u * u;
                local += b[j] * (zmin[j] - c[j]);
            }
            let w = (-d2 * self.inv2s2).exp();
            wsum += w;
            ysum += w * local;
            wmax = wmax.max(w);
            if d2 < near_d2 {
                near_d2 = d2;
                near_y = local;
            }
        }
        if wmax < LWR_MIN_WEIGHT { near_y } else { ysum / wsum }
    }
}

/// The force profile of `policy` along `desired` with DLWR's first term read as
/// `weights` says; clamping and counts as [`TaskPolicy::force_profile`], which it equals
/// bit for bit with [`Eq12Weights::AtNearest`]. Every method other than DLWR has no
/// Eq. 12 and gets its [`TaskPolicy::force_profile`].
pub fn force_profile_eq12(
    policy: &TaskPolicy,
    desired: &Trajectory,
    weights: Eq12Weights,
) -> Result<ForceProfile> {
    let prof = policy.force_profile(desired)?;
    if weights == Eq12Weights::AtNearest {
        return Ok(prof);
    }
    at_query(policy, desired, prof, None)
}

/// [`force_profile_eq12`] of every `(policy, weights)` request along one `desired`, in
/// request order, each result that function's bit for bit (its error included), with the
/// work requests share done once: Eq. 9's search for every set of policies with the same
/// input layout and average paths (policies of several methods fitted on one training set
/// with one nearest-point metric have them), and the profile at `s_min` of a policy asked
/// for with both readings. Requests run in parallel.
///
/// ```no_run
/// use forcegen::generalize::{Eq12Weights, Method, PolicyParams, force_profiles_eq12};
/// use forcegen::motion::{ReadOptions, read_demonstration};
/// let demos = ["demo1.csv", "demo2.csv", "demo3.csv"]
///     .map(|p| read_demonstration(p.as_ref(), &ReadOptions::default()))
///     .into_iter()
///     .collect::<Result<Vec<_>, _>>()?;
/// let fit = |m: Method| PolicyParams::new(m).check()?.fit(&demos);
/// let (lwr, dlwr) = (fit(Method::Lwr)?.policy, fit(Method::Dlwr)?.policy);
/// let desired = demos[2].trajectory();
/// // One Eq. 9 search along `desired` serves all three profiles.
/// let profiles = force_profiles_eq12(
///     &[(&lwr, Eq12Weights::AtNearest), (&dlwr, Eq12Weights::AtNearest), (&dlwr, Eq12Weights::AtQuery)],
///     desired,
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn force_profiles_eq12(
    requests: &[(&TaskPolicy, Eq12Weights)],
    desired: &Trajectory,
) -> Vec<Result<ForceProfile>> {
    // The first request of each set of policies that would search alike leads it.
    let leader: Vec<usize> = (0..requests.len())
        .map(|r| (0..r).find(|&l| requests[l].0.searches_like(requests[r].0)).unwrap_or(r))
        .collect();
    let nearest: Vec<Option<Vec<Vec<usize>>>> = (0..requests.len())
        .into_par_iter()
        .map(|r| (leader[r] == r).then(|| requests[r].0.nearest_along(desired).ok()).flatten())
        .collect();
    // One profile at s_min per distinct policy; an AtQuery request starts from it.
    let first_of_policy: Vec<usize> = (0..requests.len())
        .map(|r| (0..r).find(|&l| std::ptr::eq(requests[l].0, requests[r].0)).unwrap_or(r))
        .collect();
    let base: Vec<Option<Result<ForceProfile>>> = (0..requests.len())
        .into_par_iter()
        .map(|r| {
            (first_of_policy[r] == r).then(|| match &nearest[leader[r]] {
                Some(n) => requests[r].0.force_profile_given_nearest(desired, n),
                // The search failed: the policy's own profile says why.
                None => requests[r].0.force_profile(desired),
            })
        })
        .collect();
    (0..requests.len())
        .into_par_iter()
        .map(|r| {
            let (policy, weights) = requests[r];
            let prof = match &base[first_of_policy[r]] {
                Some(Ok(prof)) => prof.clone(),
                Some(Err(_)) | None => policy.force_profile(desired)?,
            };
            if weights == Eq12Weights::AtNearest {
                return Ok(prof);
            }
            at_query(policy, desired, prof, nearest[leader[r]].as_deref())
        })
        .collect()
}

/// DLWR's profile `prof` (at `s_min`) with its first term reweighted at the query;
/// `nearest`, when given, are Eq. 9's answers of [`TaskPolicy::nearest_along`] for it.
fn at_query(
    policy: &TaskPolicy,
    desired: &Trajectory,
    mut prof: ForceProfile,
    nearest: Option<&[Vec<usize>]>,
) -> Result<ForceProfile> {
    for i in 0..policy.axes().len() {
        let pol = policy.axis(i)?;
        let (lo, hi) = policy.force_bounds(i)?;
        let AxisModel::Dlwr { pi, dpi } = pol.model() else {
            return Ok(prof);
        };
        let fields = Fields::of(pi);
        let st = pi.standardizer();
        let rows = policy.layout().inputs(i, desired)?;
        let p = rows.cols;
        let (mut zq, mut zmin, mut d) = ([0.0; MAX_INPUTS], [0.0; MAX_INPUTS], [0.0; MAX_INPUTS]);
        let mut cursor = Cursor::default();
        let given = nearest.and_then(|n| n.get(i)).filter(|n| n.len() == rows.rows);
        for k in 0..rows.rows {
            let s = rows.row(k);
            let nearest = match given {
                Some(n) => n[k],
                None => pol.query_tracked_unchecked(s, &mut cursor).nearest,
            };
            let smin = pol.average_path().point(nearest);
            st.transform_into(s, &mut zq[..p]);
            st.transform_into(smin, &mut zmin[..p]);
            for j in 0..p {
                d[j] = s[j] - smin[j];
            }
            let force = fields.weighted_at(&zq[..p], &zmin[..p]) + dpi.predict(&d[..p]);
            if !force.is_finite() {
                return Err(Error::NonFiniteForce { axis: policy.axes()[i].clone(), value: force });
            }
            let fc = force.clamp(lo, hi);
            let status = prof.status[i][k].without(Status::CLAMPED);
            prof.status[i][k] = if fc != force { status | Status::CLAMPED } else { status };
            prof.force[i][k] = fc;
        }
    }
    Ok(prof)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Method, PolicyParams, TaskPolicy};

    fn fit(demos: &[Demonstration], method: Method) -> TaskPolicy {
        PolicyParams::new(method).check().unwrap().fit_aligned(demos).unwrap()
    }
    use motion::Demonstration;

    fn demo(scale: f64) -> Demonstration {
        let n = 400;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let x = vec![
            t.iter().map(|t| scale * t).collect::<Vec<_>>(),
            t.iter().map(|t| (scale * t * 9.0).sin()).collect(),
        ];
        let v = vec![
            t.iter().map(|t| (t * 5.0 * scale).cos()).collect::<Vec<_>>(),
            t.iter().map(|t| scale * t * t).collect(),
        ];
        let a = vec![t.iter().map(|t| (t * 7.0 * scale).sin()).collect::<Vec<_>>(), vec![scale; n]];
        let f = (0..2)
            .map(|i: usize| {
                (0..n).map(|k| (3.0 * x[i][k]).sin() * 4.0 - v[i][k] + x[1 - i][k]).collect()
            })
            .collect();
        let traj = Trajectory::new(vec!["n".into(), "p".into()], t, x, v, a).unwrap();
        Demonstration::new(traj, f).unwrap()
    }

    #[test]
    fn at_nearest_is_the_policy_profile_and_at_query_differs_off_the_path() {
        let demos = [demo(1.0), demo(1.2), demo(0.8)];
        let policy = fit(&demos, Method::Dlwr);
        let on_path = demo(1.0);
        let off_path = demo(1.1);
        let base = policy.force_profile(off_path.trajectory()).unwrap();
        let near =
            force_profile_eq12(&policy, off_path.trajectory(), Eq12Weights::AtNearest).unwrap();
        assert_eq!(near, base);
        let query =
            force_profile_eq12(&policy, off_path.trajectory(), Eq12Weights::AtQuery).unwrap();
        let diff = (0..2)
            .flat_map(|i| base.force[i].iter().zip(&query.force[i]).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        assert!(diff > 1e-6, "the readings coincide off the path: {diff}");
        // On a demonstration's own inputs s′ is close to s_min and the readings nearly agree.
        let a = policy.force_profile(on_path.trajectory()).unwrap();
        let b = force_profile_eq12(&policy, on_path.trajectory(), Eq12Weights::AtQuery).unwrap();
        let on = (0..2)
            .flat_map(|i| a.force[i].iter().zip(&b.force[i]).map(|(p, q)| (p - q).abs()))
            .fold(0.0, f64::max);
        assert!(on < diff, "on the path {on}, off it {diff}");
    }

    #[test]
    fn other_methods_have_one_reading() {
        let demos = [demo(1.0), demo(1.2), demo(0.8)];
        for m in [Method::Gwdl, Method::Lwr] {
            let policy = fit(&demos, m);
            let d = demo(1.1);
            assert_eq!(
                force_profile_eq12(&policy, d.trajectory(), Eq12Weights::AtQuery).unwrap(),
                policy.force_profile(d.trajectory()).unwrap()
            );
        }
    }

    #[test]
    fn shared_profiles_are_the_profiles_one_by_one() {
        use crate::NearestMetric;
        use Eq12Weights::{AtNearest, AtQuery};
        let demos = [demo(1.0), demo(1.2), demo(0.8)];
        let (lwr, dlwr, gwdl) =
            (fit(&demos, Method::Lwr), fit(&demos, Method::Dlwr), fit(&demos, Method::Gwdl));
        // Another metric, and other demonstrations: other average paths, searched apart.
        let z = PolicyParams::new(Method::Dlwr)
            .nearest(NearestMetric::Standardized)
            .check()
            .unwrap()
            .fit_aligned(&demos)
            .unwrap();
        let other = fit(&[demo(1.0), demo(1.3), demo(0.7)], Method::Lwr);
        assert!(lwr.searches_like(&dlwr) && lwr.searches_like(&gwdl));
        assert!(!dlwr.searches_like(&z) && !lwr.searches_like(&other));
        let requests = [
            (&dlwr, AtQuery),
            (&lwr, AtNearest),
            (&dlwr, AtNearest),
            (&gwdl, AtQuery),
            (&z, AtQuery),
            (&z, AtNearest),
            (&other, AtNearest),
        ];
        for d in [demo(1.1), demo(0.9)] {
            let shared = force_profiles_eq12(&requests, d.trajectory());
            assert_eq!(shared.len(), requests.len());
            for ((policy, weights), got) in requests.iter().zip(shared) {
                let alone = force_profile_eq12(policy, d.trajectory(), *weights).unwrap();
                assert_eq!(got.unwrap(), alone, "{:?} {weights:?}", policy.method());
            }
        }
        // A trajectory the policies cannot read: each request has its own error.
        let d = demo(1.1);
        let t = d.trajectory();
        let renamed = Trajectory::new(
            vec!["a".into(), "b".into()],
            t.t().to_vec(),
            (0..2).map(|i| t.position(i).to_vec()).collect(),
            (0..2).map(|i| t.velocity(i).to_vec()).collect(),
            (0..2).map(|i| t.acceleration(i).to_vec()).collect(),
        )
        .unwrap();
        for ((policy, weights), got) in
            requests.iter().zip(force_profiles_eq12(&requests, &renamed))
        {
            let alone = force_profile_eq12(policy, &renamed, *weights).unwrap_err();
            assert_eq!(got.unwrap_err().to_string(), alone.to_string());
        }
    }
}
