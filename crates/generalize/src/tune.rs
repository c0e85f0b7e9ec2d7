//! Hyperparameters by leave-one-demonstration-out validation: for every candidate of a
//! grid, hold each demonstration out in turn, fit on the others, predict the force along
//! the held-out demonstration's own motion and score it against the force it recorded
//! (RMSE per axis). With K demonstrations every fit sees K − 1 of them; a held-out
//! demonstration at either end of the set (the shallowest or the deepest) is scored by
//! extrapolation.

use align::Reference;
use motion::Demonstration;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::limits::Limits;
use crate::method::Method;
use crate::option_key::OptionKey;
use crate::params::{CheckedPolicyParams, LwprOptions, LwrOptions, MethodParams, PolicyParams};
use crate::recipe::AlignmentChoice;
use crate::training::TrainingSet;

/// The grid of a method's hyperparameters; a list left empty keeps the base value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TuneGrid {
    /// LWR and DLWR: receptive fields M.
    pub fields: Vec<usize>,
    /// LWR and DLWR: kernel bandwidth σ in z-units (DLWR's σ_Δ is the same σ).
    pub bandwidth: Vec<f64>,
    /// LWR and DLWR: relative ridge of the local solves.
    pub ridge: Vec<f64>,
    /// LWPR: training epochs.
    pub epochs: Vec<usize>,
    /// LWPR: prediction cutoff.
    pub cutoff: Vec<f64>,
    /// LWPR: initial distance metric of a new receptive field.
    pub init_d: Vec<f64>,
}

/// The documented grid of LWR and DLWR: M ∈ {15, 30, 60}, σ ∈ {0.25, 0.5, 1, 2, 4},
/// ridge ∈ {1e-6, 1e-3}.
pub const LWR_FIELDS_GRID: [usize; 3] = [15, 30, 60];
/// See [`LWR_FIELDS_GRID`].
pub const LWR_BANDWIDTH_GRID: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];
/// See [`LWR_FIELDS_GRID`].
pub const LWR_RIDGE_GRID: [f64; 2] = [1e-6, 1e-3];
/// The documented grid of LWPR: epochs ∈ {5, 10, 20}, cutoff ∈ {0, 0.001}, init_d ∈
/// {1.5625, 6.25, 25, 100} (new fields 4, 2, 1 and 0.5 times the default's width).
pub const LWPR_EPOCHS_GRID: [usize; 3] = [5, 10, 20];
/// See [`LWPR_EPOCHS_GRID`].
pub const LWPR_CUTOFF_GRID: [f64; 2] = [0.0, 0.001];
/// See [`LWPR_EPOCHS_GRID`].
pub const LWPR_INIT_D_GRID: [f64; 4] = [1.5625, 6.25, 25.0, 100.0];

impl TuneGrid {
    /// The documented grid of `method` (empty for LR and GWDL, which have no
    /// hyperparameters).
    pub fn default_for(method: Method) -> Self {
        let empty = Self {
            fields: Vec::new(),
            bandwidth: Vec::new(),
            ridge: Vec::new(),
            epochs: Vec::new(),
            cutoff: Vec::new(),
            init_d: Vec::new(),
        };
        match method {
            Method::Lwr | Method::Dlwr => Self {
                fields: LWR_FIELDS_GRID.to_vec(),
                bandwidth: LWR_BANDWIDTH_GRID.to_vec(),
                ridge: LWR_RIDGE_GRID.to_vec(),
                ..empty
            },
            Method::Lwpr => Self {
                epochs: LWPR_EPOCHS_GRID.to_vec(),
                cutoff: LWPR_CUTOFF_GRID.to_vec(),
                init_d: LWPR_INIT_D_GRID.to_vec(),
                ..empty
            },
            Method::Lr | Method::Gwdl => empty,
        }
    }

    /// Takes the option `key` (a `--set` key, [`PolicyParams::set`]) off the grid, so that
    /// every candidate keeps the base value; a key that is not on the grid is left alone.
    pub fn fix(&mut self, key: OptionKey) {
        match key {
            OptionKey::Fields => self.fields.clear(),
            OptionKey::Bandwidth => self.bandwidth.clear(),
            OptionKey::Ridge => self.ridge.clear(),
            OptionKey::Epochs => self.epochs.clear(),
            OptionKey::Cutoff => self.cutoff.clear(),
            OptionKey::InitD => self.init_d.clear(),
            OptionKey::Coupling | OptionKey::Nearest => {}
        }
    }

    /// Replaces the values of `key` with `values`, comma-separated numbers (the command
    /// line's `--grid key=v1,v2,…`). A key with no grid (`coupling`, `nearest`) is an error.
    pub fn set(&mut self, key: OptionKey, values: &str) -> Result<()> {
        fn list<T: std::str::FromStr>(key: OptionKey, values: &str, kind: &str) -> Result<Vec<T>> {
            values
                .split(',')
                .map(str::trim)
                .map(|v| {
                    v.parse().map_err(|_| Error::InvalidParameter {
                        name: key.name(),
                        value: v.to_string(),
                        reason: format!("not {kind}"),
                    })
                })
                .collect()
        }
        const COUNT: &str = "a whole number ≥ 0";
        const NUMBER: &str = "a number";
        match key {
            OptionKey::Fields => self.fields = list(key, values, COUNT)?,
            OptionKey::Bandwidth => self.bandwidth = list(key, values, NUMBER)?,
            OptionKey::Ridge => self.ridge = list(key, values, NUMBER)?,
            OptionKey::Epochs => self.epochs = list(key, values, COUNT)?,
            OptionKey::Cutoff => self.cutoff = list(key, values, NUMBER)?,
            OptionKey::InitD => self.init_d = list(key, values, NUMBER)?,
            OptionKey::Coupling | OptionKey::Nearest => {
                return Err(Error::InvalidParameter {
                    name: key.name(),
                    value: values.to_string(),
                    reason: "not a hyperparameter: give it with --set".into(),
                });
            }
        }
        Ok(())
    }

    /// Replaces the values of the option named `key` with `values` (comma-separated
    /// numbers) for a grid of `method`, and returns the key: [`TuneGrid::set`] for a key
    /// given by name, refusing a key that `method` does not tune.
    pub fn vary(&mut self, method: Method, key: &str, values: &str) -> Result<OptionKey> {
        let keys = MethodParams::defaults(method).keys();
        let Some(parsed) = OptionKey::parse(key).filter(|k| keys.contains(k)) else {
            let names: Vec<&str> = keys.iter().map(|k| k.name()).collect();
            return Err(Error::InvalidParameter {
                name: "grid",
                value: key.to_string(),
                reason: format!("{method} does not tune `{key}` (its keys: {})", names.join(", ")),
            });
        };
        self.set(parsed, values)?;
        Ok(parsed)
    }

    /// Every candidate of the grid around `base` (the base itself when the method has no
    /// hyperparameters or every list is empty), in a fixed order: fields, then bandwidth,
    /// then ridge (LWR, DLWR); epochs, then cutoff, then init_d (LWPR).
    pub fn candidates(&self, base: &MethodParams) -> Vec<MethodParams> {
        fn or<T: Copy>(v: &[T], base: T) -> Vec<T> {
            if v.is_empty() { vec![base] } else { v.to_vec() }
        }
        match base {
            MethodParams::Lwr(o) | MethodParams::Dlwr(o) => {
                let mut out = Vec::new();
                for &fields in &or(&self.fields, o.fields) {
                    for &bandwidth in &or(&self.bandwidth, o.bandwidth) {
                        for &ridge in &or(&self.ridge, o.ridge) {
                            let opts = LwrOptions { fields, bandwidth, ridge };
                            out.push(match base {
                                MethodParams::Lwr(_) => MethodParams::Lwr(opts),
                                _ => MethodParams::Dlwr(opts),
                            });
                        }
                    }
                }
                out
            }
            MethodParams::Lwpr(o) => {
                let mut out = Vec::new();
                for &epochs in &or(&self.epochs, o.epochs) {
                    for &cutoff in &or(&self.cutoff, o.cutoff) {
                        for &init_d in &or(&self.init_d, o.init_d) {
                            out.push(MethodParams::Lwpr(LwprOptions { epochs, cutoff, init_d }));
                        }
                    }
                }
                out
            }
            MethodParams::Lr | MethodParams::Gwdl => vec![base.clone()],
        }
    }
}

/// The `--set key=value` options of a method's hyperparameters (the keys
/// [`PolicyParams::set`] reads), in a fixed order.
pub fn method_options(method: &MethodParams) -> Vec<(String, String)> {
    let value = |key: &OptionKey| match (key, method) {
        (OptionKey::Fields, MethodParams::Lwr(o) | MethodParams::Dlwr(o)) => o.fields.to_string(),
        (OptionKey::Bandwidth, MethodParams::Lwr(o) | MethodParams::Dlwr(o)) => {
            o.bandwidth.to_string()
        }
        (OptionKey::Ridge, MethodParams::Lwr(o) | MethodParams::Dlwr(o)) => o.ridge.to_string(),
        (OptionKey::Epochs, MethodParams::Lwpr(o)) => o.epochs.to_string(),
        (OptionKey::Cutoff, MethodParams::Lwpr(o)) => o.cutoff.to_string(),
        (OptionKey::InitD, MethodParams::Lwpr(o)) => o.init_d.to_string(),
        _ => String::new(),
    };
    method.keys().iter().map(|k| (k.name().to_string(), value(k))).collect()
}

/// One candidate's validation scores.
///
/// A candidate whose options cannot be fitted or predicted with on some fold (receptive
/// fields so narrow that none has enough data, say) is not scored: `failure` says why,
/// `rmse` and `mean_rmse` are empty and `score` is +∞ (`null` in JSON). The other
/// candidates are still compared.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CandidateScore {
    /// The method with this candidate's options.
    pub method: MethodParams,
    /// `rmse[fold][axis]`: force RMSE (N) on held-out demonstration `fold`.
    pub rmse: Vec<Vec<f64>>,
    /// Mean over folds, per axis (N).
    pub mean_rmse: Vec<f64>,
    /// The criterion: the mean over folds and axes of the RMSE (N); lower is better.
    pub score: f64,
    /// Why this candidate was not scored: the error of the first fold that failed.
    pub failure: Option<String>,
}

/// What [`tune`] found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TuneReport {
    /// Axis names.
    pub axes: Vec<String>,
    /// Demonstrations (= folds); every fit saw all but one.
    pub demonstrations: usize,
    /// Every candidate, in grid order.
    pub candidates: Vec<CandidateScore>,
    /// Index of the chosen candidate: the lowest score, the first in grid order on a tie.
    pub best: usize,
}

impl TuneReport {
    /// The chosen candidate.
    pub fn chosen(&self) -> &CandidateScore {
        &self.candidates[self.best]
    }
}

/// The alignment reference of the fold that holds out `held`: the caller's index mapped
/// into the remaining list, or the medoid when the caller's reference is the one held out.
fn fold_reference(reference: &Reference, held: usize) -> Reference {
    match reference {
        Reference::Index(r) if *r == held => Reference::Medoid,
        Reference::Index(r) if *r > held => Reference::Index(r - 1),
        other => other.clone(),
    }
}

/// Every demonstration of `demos` but the one at `held`.
fn without(demos: &[Demonstration], held: usize) -> Vec<Demonstration> {
    demos.iter().enumerate().filter(|(k, _)| *k != held).map(|(_, d)| d.clone()).collect()
}

/// `demos` with derivatives as `params` gives them (demonstrations given aligned keep
/// their logged ones, as a fit keeps them); at least three, with the same axes.
fn prepare(params: &CheckedPolicyParams, demos: &[Demonstration]) -> Result<Vec<Demonstration>> {
    if demos.len() < 3 {
        return Err(Error::TooFewDemonstrations { found: demos.len(), required: 3 });
    }
    crate::training::check_same_axes(demos)?;
    let derivatives = match params.alignment() {
        AlignmentChoice::Given => motion::DerivativeMode::Logged,
        AlignmentChoice::Dtw { .. } => params.training().derivatives,
    };
    crate::recipe::with_derivatives(demos, derivatives)
}

/// Every prepared demonstration but `held`, aligned as `alignment` says.
fn aligned_rest(
    prepared: &[Demonstration],
    held: usize,
    alignment: &AlignmentChoice,
) -> Result<Vec<Demonstration>> {
    let rest = without(prepared, held);
    match alignment {
        AlignmentChoice::Dtw { reference, options } => {
            Ok(align::align_demonstrations(&rest, fold_reference(reference, held), options)?
                .demonstrations)
        }
        AlignmentChoice::Given => Ok(rest),
    }
}

/// The folds of leave-one-demonstration-out validation, prepared once: every
/// demonstration with its derivatives, and for each fold the training set of the others,
/// aligned. Preparing aligns K times; [`LeaveOneOut::tune`] then fits and scores without
/// aligning, so several methods (LWR and DLWR, say) can be tuned on the same folds.
#[derive(Clone, Debug)]
pub struct LeaveOneOut {
    prepared: Vec<Demonstration>,
    sets: Vec<TrainingSet>,
    training: crate::params::TrainingParams,
    alignment: crate::recipe::AlignmentChoice,
}

impl LeaveOneOut {
    /// The folds of `demos` as `params` prepares them: derivatives as `params` says, and
    /// each fold's demonstrations aligned as `params` says (a reference index that is held
    /// out becomes the medoid of the rest). Needs at least three demonstrations (each fit
    /// needs two).
    pub fn new(params: &CheckedPolicyParams, demos: &[Demonstration]) -> Result<Self> {
        Self::build(params, demos, None)
    }

    /// [`LeaveOneOut::new`], reusing `aligned`: the alignment of all of `demos` that
    /// `params` makes (the [`Fitted::aligned`](crate::Fitted) of
    /// [`CheckedPolicyParams::fit`] on `demos`). With a reference index and a
    /// normalization that is not pooled, every demonstration is warped onto the reference
    /// on its own, so a fold that keeps the reference is the full alignment without the
    /// held-out demonstration: only the fold that holds out the reference is aligned
    /// again. Otherwise every fold is aligned, as `new` does. Either way the folds are
    /// `new`'s, bit for bit. An `aligned` with another number of demonstrations, another
    /// reference, or a reference that is not the reference demonstration as `params`
    /// prepares it, is an error.
    pub fn with_alignment(
        params: &CheckedPolicyParams,
        demos: &[Demonstration],
        aligned: &align::Aligned,
    ) -> Result<Self> {
        Self::build(params, demos, Some(aligned))
    }

    /// The training demonstrations of fold `held` as [`LeaveOneOut::new`] prepares them:
    /// every demonstration but `held`, given derivatives and aligned as `params` says. One
    /// task of a tune split across processes (see [`LeaveOneOut::from_aligned_folds`]).
    pub fn align_fold(
        params: &CheckedPolicyParams,
        demos: &[Demonstration],
        held: usize,
    ) -> Result<Vec<Demonstration>> {
        let prepared = prepare(params, demos)?;
        if held >= prepared.len() {
            return Err(Error::InvalidParameter {
                name: "fold",
                value: held.to_string(),
                reason: format!("there are {} folds, one per demonstration", prepared.len()),
            });
        }
        aligned_rest(&prepared, held, params.alignment())
    }

    /// The folds of `demos` from their training demonstrations, `folds[i]` being what
    /// [`LeaveOneOut::align_fold`] gives for fold i: [`LeaveOneOut::new`]'s folds, bit
    /// for bit, without aligning. With [`LeaveOneOut::score_candidate`] and
    /// [`LeaveOneOut::report`] this is [`tune`] as independent tasks (each fold's
    /// alignment, then each candidate) that another engine can run anywhere.
    pub fn from_aligned_folds(
        params: &CheckedPolicyParams,
        demos: &[Demonstration],
        folds: &[Vec<Demonstration>],
    ) -> Result<Self> {
        let prepared = prepare(params, demos)?;
        if folds.len() != prepared.len() {
            return Err(Error::InvalidParameter {
                name: "folds",
                value: format!("{} folds", folds.len()),
                reason: format!("{} demonstrations make {} folds", prepared.len(), prepared.len()),
            });
        }
        let training = params.training();
        let sets = folds
            .iter()
            .enumerate()
            .map(|(held, fold)| {
                if fold.len() + 1 != prepared.len() {
                    return Err(Error::InvalidParameter {
                        name: "folds",
                        value: format!("fold {held} of {} demonstrations", fold.len()),
                        reason: format!("each fold holds {}", prepared.len() - 1),
                    });
                }
                TrainingSet::new(fold, &training.coupling)
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            prepared,
            sets,
            training: training.clone(),
            alignment: params.alignment().clone(),
        })
    }

    fn build(
        params: &CheckedPolicyParams,
        demos: &[Demonstration],
        full: Option<&align::Aligned>,
    ) -> Result<Self> {
        let prepared = prepare(params, demos)?;
        let training = params.training();
        let alignment = params.alignment();
        let reusable = match (full, alignment) {
            (Some(full), AlignmentChoice::Dtw { reference: Reference::Index(r), options }) => {
                let wrong = |reason: String| Error::InvalidParameter {
                    name: "aligned",
                    value: format!(
                        "{} demonstrations onto {}",
                        full.demonstrations.len(),
                        full.reference
                    ),
                    reason,
                };
                if full.demonstrations.len() != prepared.len() {
                    return Err(wrong(format!(
                        "not an alignment of these {} demonstrations",
                        prepared.len()
                    )));
                }
                if full.reference != align::AlignedReference::Demonstration(*r)
                    || full.demonstrations.get(*r) != prepared.get(*r)
                {
                    return Err(wrong(format!(
                        "its reference is not demonstration {r} as these parameters \
                         prepare it"
                    )));
                }
                (options.dtw.normalization != align::Normalization::Pooled).then_some((full, *r))
            }
            _ => None,
        };
        let sets: Vec<TrainingSet> = (0..prepared.len())
            .into_par_iter()
            .map(|held| {
                if let Some((full, r)) = reusable
                    && held != r
                {
                    return TrainingSet::new(
                        &without(&full.demonstrations, held),
                        &training.coupling,
                    );
                }
                TrainingSet::new(&aligned_rest(&prepared, held, alignment)?, &training.coupling)
            })
            .collect::<Vec<Result<TrainingSet>>>()
            .into_iter()
            .collect::<Result<_>>()?;
        Ok(Self { prepared, sets, training: training.clone(), alignment: alignment.clone() })
    }

    /// The number of folds (= demonstrations).
    pub fn folds(&self) -> usize {
        self.prepared.len()
    }

    /// [`tune`] on these folds: `params` must prepare demonstrations as the folds were
    /// prepared (the same derivatives, coupling and alignment; its method, options and
    /// nearest-point metric may differ), else the error says which setting differs.
    pub fn tune(
        &self,
        params: &CheckedPolicyParams,
        grid: &TuneGrid,
        limits: Limits,
    ) -> Result<TuneReport> {
        let mut reports = self.tune_each(&[(params.clone(), grid.clone())], limits);
        // One request gives one report.
        reports.swap_remove(0)
    }

    /// [`LeaveOneOut::tune`] for several methods (or grids) at once, one report each, in
    /// order. Every fold fits all their candidates together with
    /// [`CheckedPolicyParams::fit_set_each`], so what candidates share is fitted once: an
    /// LWR and a DLWR candidate with equal options share their π. Each report is the one
    /// [`LeaveOneOut::tune`] gives for its request.
    pub fn tune_each(
        &self,
        requests: &[(CheckedPolicyParams, TuneGrid)],
        limits: Limits,
    ) -> Vec<Result<TuneReport>> {
        let checked: Vec<Result<()>> =
            requests.iter().map(|(params, _)| self.check_prepared_like(params)).collect();
        let candidates: Vec<Vec<MethodParams>> = requests
            .iter()
            .map(|(params, grid)| grid.candidates(&params.training().method))
            .collect();
        // Every candidate of every request that was prepared like the folds, flattened:
        // (request, candidate, its parameters or why they are not valid).
        let mut flat: Vec<(usize, usize, std::result::Result<CheckedPolicyParams, String>)> =
            Vec::new();
        for (r, (params, _)) in requests.iter().enumerate() {
            if checked[r].is_err() {
                continue;
            }
            for (c, method) in candidates[r].iter().enumerate() {
                flat.push((r, c, self.candidate_params(params, method)));
            }
        }
        let valid: Vec<CheckedPolicyParams> =
            flat.iter().filter_map(|(_, _, p)| p.as_ref().ok().cloned()).collect();
        // rmse[fold][k]: the k-th valid candidate's per-axis RMSE on held-out `fold`, or
        // its failure. Folds run one after the other: a fold's policies are all held at
        // once, and the candidates within it are parallel enough.
        let rmse: Vec<Vec<std::result::Result<Vec<f64>, String>>> =
            (0..self.folds()).map(|fold| self.fold_rmse(fold, &valid, limits)).collect();
        let mut scores: Vec<Vec<CandidateScore>> =
            candidates.iter().map(|c| Vec::with_capacity(c.len())).collect();
        let mut k = 0;
        for (r, c, p) in &flat {
            let method = candidates[*r][*c].clone();
            let per_fold: std::result::Result<Vec<Vec<f64>>, String> = match p {
                Err(e) => Err(e.clone()),
                Ok(_) => {
                    let folds = rmse.iter().map(|f| f[k].clone()).collect();
                    k += 1;
                    folds
                }
            };
            scores[*r].push(candidate_score(method, per_fold));
        }
        checked
            .into_iter()
            .zip(scores)
            .map(|(checked, scores)| {
                checked?;
                report(self.prepared[0].axes().to_vec(), self.folds(), scores)
            })
            .collect()
    }

    /// One candidate of a grid around `params`' method scored on every fold: the
    /// [`CandidateScore`] that [`LeaveOneOut::tune`] reports for `method`, bit for bit.
    /// A task of a tune split across processes; [`LeaveOneOut::report`] merges them.
    pub fn score_candidate(
        &self,
        params: &CheckedPolicyParams,
        method: &MethodParams,
        limits: Limits,
    ) -> Result<CandidateScore> {
        self.check_prepared_like(params)?;
        let per_fold = self.candidate_params(params, method).and_then(|candidate| {
            let one = std::slice::from_ref(&candidate);
            (0..self.folds()).map(|fold| self.fold_rmse(fold, one, limits).swap_remove(0)).collect()
        });
        Ok(candidate_score(method.clone(), per_fold))
    }

    /// The report of `candidates` scored by [`LeaveOneOut::score_candidate`], in grid
    /// order: what [`LeaveOneOut::tune`] gives for that grid.
    pub fn report(&self, candidates: Vec<CandidateScore>) -> Result<TuneReport> {
        if let Some((i, c)) = candidates
            .iter()
            .enumerate()
            .find(|(_, c)| c.failure.is_none() && c.rmse.len() != self.folds())
        {
            return Err(Error::InvalidParameter {
                name: "candidates",
                value: format!("candidate {i} with {} folds", c.rmse.len()),
                reason: format!("these folds are {}", self.folds()),
            });
        }
        report(self.prepared[0].axes().to_vec(), self.folds(), candidates)
    }

    /// The candidate `method` with `params`' preparation and these folds' alignment, or
    /// why it is not a valid set of parameters.
    fn candidate_params(
        &self,
        params: &CheckedPolicyParams,
        method: &MethodParams,
    ) -> std::result::Result<CheckedPolicyParams, String> {
        PolicyParams::from(params.training().clone())
            .method(method.clone())
            .alignment(self.alignment.clone())
            .check()
            .map_err(|e| e.to_string())
    }

    /// Every candidate fitted on fold `fold`'s training set and scored on its held-out
    /// demonstration: per-axis RMSE or the failure, in `candidates`' order.
    fn fold_rmse(
        &self,
        fold: usize,
        candidates: &[CheckedPolicyParams],
        limits: Limits,
    ) -> Vec<std::result::Result<Vec<f64>, String>> {
        let held = &self.prepared[fold];
        let policies = CheckedPolicyParams::fit_set_each(candidates, &self.sets[fold]);
        // Candidates with one nearest-point metric share this fold's average paths, so
        // Eq. 9's answers along the held-out motion are found once.
        let mut metrics: Vec<(crate::NearestMetric, Option<Vec<Vec<usize>>>)> = Vec::new();
        for policy in policies.iter().flatten() {
            let metric = policy.training().nearest;
            if !metrics.iter().any(|(m, _)| *m == metric) {
                metrics.push((metric, policy.nearest_along(held.trajectory()).ok()));
            }
        }
        policies
            .into_par_iter()
            .map(|policy| {
                let policy = policy.and_then(|mut p| {
                    p.set_limits(limits)?;
                    Ok(p)
                });
                held_out_rmse(policy, held, &metrics).map_err(|e| e.to_string())
            })
            .collect()
    }

    /// Whether `params` prepares demonstrations as these folds were prepared.
    fn check_prepared_like(&self, params: &CheckedPolicyParams) -> Result<()> {
        let training = params.training();
        let differs = if training.derivatives != self.training.derivatives {
            Some("derivatives")
        } else if training.coupling != self.training.coupling {
            Some(OptionKey::Coupling.name())
        } else if params.alignment() != &self.alignment {
            Some("alignment")
        } else {
            None
        };
        match differs {
            None => Ok(()),
            Some(setting) => Err(Error::InvalidParameter {
                name: "folds",
                value: setting.into(),
                reason: format!(
                    "the {} parameters' {setting} differs from the one the folds were \
                     prepared with: prepare the folds with these parameters",
                    training.method.method()
                ),
            }),
        }
    }
}

/// Leave-one-demonstration-out validation of every candidate of `grid` around `params`'
/// method: for fold i, demonstration i is held out, the others are given derivatives as
/// `params` says and aligned as `params` says (a reference index that is held out becomes
/// the medoid of the rest), a policy is fitted with each candidate (limits `limits`) and
/// its force profile along demonstration i's own motion is compared with demonstration
/// i's recorded force. Needs at least three demonstrations (each fit needs two).
/// Deterministic: candidates run in parallel, results in grid order.
pub fn tune(
    params: &CheckedPolicyParams,
    demos: &[Demonstration],
    grid: &TuneGrid,
    limits: Limits,
) -> Result<TuneReport> {
    LeaveOneOut::new(params, demos)?.tune(params, grid, limits)
}

/// The force RMSE per axis of `policy` along the held-out demonstration's own motion,
/// with Eq. 9's answers from `nearest` where it holds them for the policy's metric.
fn held_out_rmse(
    policy: Result<crate::TaskPolicy>,
    held: &Demonstration,
    nearest: &[(crate::NearestMetric, Option<Vec<Vec<usize>>>)],
) -> Result<Vec<f64>> {
    let policy = policy?;
    let given = nearest.iter().find(|(m, _)| *m == policy.training().nearest);
    let profile = match given {
        Some((_, Some(nearest))) => {
            policy.force_profile_given_nearest(held.trajectory(), nearest)?
        }
        _ => policy.force_profile(held.trajectory())?,
    };
    Ok(profile
        .force
        .iter()
        .enumerate()
        .map(|(axis, f)| {
            let g = held.force(axis);
            let s: f64 = f.iter().zip(g).map(|(a, b)| (a - b) * (a - b)).sum();
            (s / f.len() as f64).sqrt()
        })
        .collect())
}

/// A candidate's score from its per-fold RMSEs, or its failure (a candidate's own failure
/// is recorded, not returned: one bad corner of the grid must not hide the rest).
fn candidate_score(
    method: MethodParams,
    per_fold: std::result::Result<Vec<Vec<f64>>, String>,
) -> CandidateScore {
    let per_fold = match per_fold {
        Ok(per_fold) => per_fold,
        Err(e) => {
            return CandidateScore {
                method,
                rmse: Vec::new(),
                mean_rmse: Vec::new(),
                score: f64::INFINITY,
                failure: Some(e),
            };
        }
    };
    let folds = per_fold.len();
    let axes = per_fold.first().map_or(0, Vec::len);
    let mean_rmse: Vec<f64> =
        (0..axes).map(|a| per_fold.iter().map(|r| r[a]).sum::<f64>() / folds as f64).collect();
    let score = mean_rmse.iter().sum::<f64>() / axes.max(1) as f64;
    CandidateScore { method, rmse: per_fold, mean_rmse, score, failure: None }
}

/// The report of scored candidates: the lowest finite score, the first in grid order on
/// a tie.
fn report(axes: Vec<String>, folds: usize, scores: Vec<CandidateScore>) -> Result<TuneReport> {
    let best = scores
        .iter()
        .enumerate()
        .fold(None::<(usize, f64)>, |best, (i, s)| {
            if !s.score.is_finite() {
                return best;
            }
            match best {
                Some((_, b)) if s.score >= b => best,
                _ => Some((i, s.score)),
            }
        })
        .map(|(i, _)| i)
        .ok_or_else(|| Error::InvalidParameter {
            name: "grid",
            value: format!("{} candidates", scores.len()),
            reason: match scores.iter().find_map(|s| s.failure.as_deref()) {
                Some(first) => {
                    format!("no candidate could be scored; the first failed with: {first}")
                }
                None => "no candidate gave a finite validation score".into(),
            },
        })?;
    Ok(TuneReport { axes, demonstrations: folds, candidates: scores, best })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_orders_candidates_and_keeps_unlisted_values() {
        let g = TuneGrid {
            fields: vec![10, 20],
            bandwidth: vec![0.5, 1.0],
            ridge: Vec::new(),
            epochs: Vec::new(),
            cutoff: Vec::new(),
            init_d: Vec::new(),
        };
        let c = g.candidates(&MethodParams::Dlwr(LwrOptions::default().ridge(1e-4)));
        assert_eq!(c.len(), 4);
        assert_eq!(
            c[1],
            MethodParams::Dlwr(LwrOptions { fields: 10, bandwidth: 1.0, ridge: 1e-4 })
        );
        assert_eq!(g.candidates(&MethodParams::Gwdl), vec![MethodParams::Gwdl]);
        assert_eq!(TuneGrid::default_for(Method::Lwr).candidates(&Method::Lwr.into()).len(), 30);
        assert_eq!(TuneGrid::default_for(Method::Lwpr).candidates(&Method::Lwpr.into()).len(), 24);
    }

    #[test]
    fn lwpr_options_round_trip_through_set() {
        let m = MethodParams::Lwpr(LwprOptions::default().epochs(5).cutoff(0.001).init_d(6.25));
        let mut p = PolicyParams::new(Method::Lwpr);
        for (k, v) in method_options(&m) {
            p.set(&k, &v).unwrap();
        }
        assert_eq!(p.training().method, m);
    }

    #[test]
    fn options_round_trip_through_set() {
        let m = MethodParams::Lwr(LwrOptions { fields: 15, bandwidth: 0.25, ridge: 1e-3 });
        let mut p = PolicyParams::new(Method::Lwr);
        for (k, v) in method_options(&m) {
            p.set(&k, &v).unwrap();
        }
        assert_eq!(p.training().method, m);
    }

    #[test]
    fn fold_reference_maps_the_index() {
        assert_eq!(fold_reference(&Reference::Index(2), 2), Reference::Medoid);
        assert_eq!(fold_reference(&Reference::Index(2), 0), Reference::Index(1));
        assert_eq!(fold_reference(&Reference::Index(0), 2), Reference::Index(0));
    }
}
