//! The population of receptive fields that LWPR and RFWR share (decision 0080):
//! normalization of the inputs by `norm_in`, the activation pass over every field with its
//! grouped copy of centres and metric diagonals, the update of every field activated above
//! [`W_UPDATE`], the creation of a field where none is activated above `w_gen`, the pruning
//! of one of two fields activated above `w_prune`, the training epochs in file or shuffled
//! order, and the prediction as the activation-weighted mean of the trusted active fields.
//! What a receptive field learns is its own: LWPR's PLS field and RFWR's RLS field implement
//! [`LocalModel`].

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::FitOrder;
use crate::activations::{ACT_LANES, Activations, DistanceForm};
use crate::data::{Dataset, check_query};
use crate::error::{Error, Result, bad_model, invalid};
use crate::predict::Prediction;
use crate::sums::WeightedSums;

/// A receptive field is updated by a sample only when its activation exceeds this (the LWPR
/// library's constant, RFWR's too).
pub(crate) const W_UPDATE: f64 = 0.001;

/// The most inputs an incremental model takes; predictions work in stack buffers of this
/// size so that they never allocate.
pub(crate) const MAX_INPUTS: usize = 32;

/// The largest number of epochs of one call of `train`.
pub(crate) const MAX_EPOCHS: usize = 100_000;

/// The name of the incremental learners' parameter `epochs` (the row of LWPR's and RFWR's
/// tables), as errors and front ends spell it: it is no `set` key, so no key type names it.
pub const EPOCHS_PARAM: &str = "epochs";

/// One receptive field of a [`Population`]: its Gaussian activation and its local model.
pub(crate) trait LocalModel: Sized {
    /// The checked parameters a field is created and updated with.
    type Params;
    /// Scratch of one update, allocated once per model.
    type Scratch;

    /// The centre, in normalized units (n values).
    fn centre(&self) -> &[f64];
    /// The diagonal of the distance metric D (n values).
    fn metric_diagonal(&self) -> impl Iterator<Item = f64> + '_;
    /// Whether the field predicts (it has seen enough samples).
    fn trustworthy(&self) -> bool;
    /// `(x − c)ᵀ D (x − c)` at normalized `xn`, from the field's own arrays: the distance of
    /// the passes that do not read the grouped copy.
    fn dist(&self, xn: &[f64]) -> f64;
    /// How the grouped update pass sums a field's distance (the same arithmetic as the
    /// field's own distance in the update, lane by lane).
    const UPDATE_DISTANCE: DistanceForm;
    /// One sample `(xn, y)` with activation `w > W_UPDATE`; returns whether the metric
    /// changed (so the grouped copy must follow). `N`: the input count when the caller is
    /// a copy specialized for it, or 0.
    fn update<const N: usize>(
        &mut self,
        params: &Self::Params,
        scratch: &mut Self::Scratch,
        xn: &[f64],
        y: f64,
        w: f64,
    ) -> bool;
    /// A new field at normalized `xn` with target `y`; `nearest` is the most activated field
    /// and its activation (at most `w_gen`), if any field was activated at all.
    fn spawn(params: &Self::Params, xn: &[f64], y: f64, nearest: Option<(&Self, f64)>) -> Self;
    /// The local model's prediction at normalized `xn`.
    fn local_prediction(&self, xn: &[f64]) -> f64;
}

/// How a population creates and prunes fields and which passes read the grouped copy.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rules {
    /// A new field where no field is activated above this.
    pub(crate) w_gen: f64,
    /// One of two fields activated above this is pruned.
    pub(crate) w_prune: f64,
    /// The most fields.
    pub(crate) max_fields: usize,
    /// The squared distance beyond which an update needs no activation: below `W_UPDATE`
    /// and below what creation and pruning read, with a margin against rounding.
    pub(crate) skip_bound: f64,
    /// Whether the updates read (and keep) the grouped copy of centres and metrics; the
    /// queries read it whenever it is kept.
    pub(crate) grouped_updates: bool,
}

/// The per-input reciprocals of `norm_in` for `n_in` inputs (1 to [`MAX_INPUTS`]): empty
/// means all 1, one value applies to every input, otherwise one per input.
pub(crate) fn inv_norm(method: &'static str, norm_in: &[f64], n_in: usize) -> Result<Vec<f64>> {
    if n_in == 0 {
        return Err(Error::DimensionMismatch {
            what: match method {
                "LWPR" => "number of LWPR inputs",
                _ => "number of RFWR inputs",
            },
            expected: 1,
            found: 0,
        });
    }
    if n_in > MAX_INPUTS {
        return Err(Error::TooManyInputs { method, found: n_in, max: MAX_INPUTS });
    }
    match norm_in.len() {
        0 => Ok(vec![1.0; n_in]),
        1 => Ok(vec![1.0 / norm_in[0]; n_in]),
        len if len == n_in => Ok(norm_in.iter().map(|v| 1.0 / v).collect()),
        len => Err(Error::DimensionMismatch {
            what: "entries of norm_in (one per input, or one for all)",
            expected: n_in,
            found: len,
        }),
    }
}

/// A growing set of receptive fields of one kind, with what every incremental learner keeps
/// beside them.
#[derive(Clone, Debug)]
pub(crate) struct Population<F> {
    pub(crate) method: &'static str,
    pub(crate) n_in: usize,
    pub(crate) inv_norm: Vec<f64>,
    pub(crate) rfs: Vec<F>,
    pub(crate) n_updates: u64,
    pub(crate) n_pruned: u64,
    pub(crate) rules: Rules,
    /// The activation pass's copy of every field's centre and metric diagonal; kept only
    /// with `rules.grouped_updates`.
    pub(crate) act: Activations,
}

impl<F: LocalModel> Population<F> {
    /// An empty population for `n_in` inputs.
    pub(crate) fn new(
        method: &'static str,
        norm_in: &[f64],
        n_in: usize,
        rules: Rules,
    ) -> Result<Self> {
        Ok(Self {
            method,
            inv_norm: inv_norm(method, norm_in, n_in)?,
            n_in,
            rfs: Vec::new(),
            n_updates: 0,
            n_pruned: 0,
            rules,
            act: Activations::default(),
        })
    }

    /// Takes the fields and counters of a loaded model, checking each field with `check`
    /// (its index named in the error) and their number against `max_fields`.
    pub(crate) fn load(
        &mut self,
        rfs: Vec<F>,
        n_updates: u64,
        n_pruned: u64,
        check: impl Fn(&F) -> std::result::Result<(), String>,
    ) -> Result<()> {
        let m = self.method;
        if rfs.len() > self.rules.max_fields {
            return Err(bad_model(
                m,
                "receptive fields",
                format!("{} of them, more than max_fields = {}", rfs.len(), self.rules.max_fields),
            ));
        }
        for (k, rf) in rfs.iter().enumerate() {
            check(rf).map_err(|reason| bad_model(m, format!("receptive field {k}"), reason))?;
        }
        self.rfs = rfs;
        self.act = Activations::default();
        if self.rules.grouped_updates {
            for rf in &self.rfs {
                self.act.push(rf.centre(), rf.metric_diagonal());
            }
        }
        self.n_updates = n_updates;
        self.n_pruned = n_pruned;
        Ok(())
    }

    /// One checked update with the sample `(x, y)`: errors on a wrong length or a
    /// non-finite value, leaving the population unchanged.
    pub(crate) fn update(
        &mut self,
        params: &F::Params,
        scratch: &mut F::Scratch,
        x: &[f64],
        y: f64,
    ) -> Result<()> {
        check_query(x, self.n_in)?;
        if !y.is_finite() {
            return Err(Error::NonFinite { what: "targets", row: 0, column: 0, value: y });
        }
        self.update_unchecked(params, scratch, x, y);
        Ok(())
    }

    /// `epochs` (1 to [`MAX_EPOCHS`]) passes of updates over the rows of `data` (no per-row
    /// weights), in file order or in a fresh ChaCha8 permutation every epoch.
    pub(crate) fn train(
        &mut self,
        params: &F::Params,
        scratch: &mut F::Scratch,
        data: &Dataset<'_>,
        epochs: usize,
        order: FitOrder,
    ) -> Result<()> {
        if data.weights().is_some() {
            return Err(Error::UnusedWeights { method: self.method });
        }
        if !(1..=MAX_EPOCHS).contains(&epochs) {
            return Err(invalid(
                EPOCHS_PARAM,
                epochs,
                format!("must lie in 1 to {MAX_EPOCHS}: each epoch is a full pass of updates"),
            ));
        }
        let (x, y) = (data.x(), data.y());
        if x.ncols() != self.n_in {
            return Err(Error::DimensionMismatch {
                what: match self.method {
                    "LWPR" => "input columns vs LWPR inputs",
                    _ => "input columns vs RFWR inputs",
                },
                expected: self.n_in,
                found: x.ncols(),
            });
        }
        let mut rng = match order {
            FitOrder::File => None,
            FitOrder::Shuffled { seed, stream } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(stream);
                Some(rng)
            }
        };
        let mut rows: Vec<usize> = (0..x.nrows()).collect();
        // The samples row by row, copied once: every epoch reads each row whole.
        let n = self.n_in;
        let by_row: Vec<f64> =
            (0..x.nrows()).flat_map(|i| (0..n).map(move |j| (i, j))).map(|ij| x[ij]).collect();
        for _ in 0..epochs {
            if let Some(rng) = rng.as_mut() {
                for (k, r) in rows.iter_mut().enumerate() {
                    *r = k;
                }
                rows.shuffle(rng);
            }
            for &i in &rows {
                self.update_unchecked(params, scratch, &by_row[i * n..(i + 1) * n], y[i]);
            }
        }
        Ok(())
    }

    /// The update: every field activated above [`W_UPDATE`] takes the sample; then a field
    /// is added at `x` if none was activated above `w_gen` (and fewer than `max_fields`
    /// exist), or else of two fields activated above `w_prune` the one with the smaller
    /// trace of D (the wider) is removed, the second most activated on a tie.
    fn update_unchecked(
        &mut self,
        params: &F::Params,
        scratch: &mut F::Scratch,
        x: &[f64],
        y: f64,
    ) {
        let n = self.n_in;
        let mut buf = [0.0; MAX_INPUTS];
        let xn = self.normalize(x, &mut buf);
        self.n_updates += 1;
        let rules = self.rules;
        let mut best = Best { w_max: 0.0, i_max: usize::MAX, w_sec: 0.0, i_sec: usize::MAX };
        if rules.grouped_updates {
            by_input_dimension!(n => self.grouped_update_pass::<N>(params, scratch, xn, y, &mut best));
        } else {
            for k in 0..self.rfs.len() {
                let q = self.rfs[k].dist(xn);
                self.take_sample::<0>(params, scratch, k, q, xn, y, &mut best);
            }
        }
        let Best { w_max, i_max, w_sec, i_sec } = best;
        if w_max <= rules.w_gen {
            if self.rfs.len() >= rules.max_fields {
                return;
            }
            let nearest = (i_max != usize::MAX).then(|| (&self.rfs[i_max], w_max));
            let field = F::spawn(params, xn, y, nearest);
            if rules.grouped_updates {
                self.act.push(field.centre(), field.metric_diagonal());
            }
            self.rfs.push(field);
        } else if w_sec > rules.w_prune && i_sec != usize::MAX {
            let trace = |rf: &F| rf.metric_diagonal().sum::<f64>();
            let victim =
                if trace(&self.rfs[i_max]) < trace(&self.rfs[i_sec]) { i_max } else { i_sec };
            self.rfs.swap_remove(victim);
            if rules.grouped_updates {
                self.act.swap_remove(victim, n);
            }
            self.n_pruned += 1;
        }
    }

    /// The update's pass over every field from the grouped copy of centres and metrics,
    /// for `N` inputs (0: any), compiled for the widest vector unit this machine has (the
    /// same operations in the same order on any: Rust does not fuse them).
    fn grouped_update_pass<const N: usize>(
        &mut self,
        params: &F::Params,
        scratch: &mut F::Scratch,
        xn: &[f64],
        y: f64,
        best: &mut Best,
    ) {
        struct Pass<'a, F: LocalModel, const N: usize> {
            pop: &'a mut Population<F>,
            params: &'a F::Params,
            scratch: &'a mut F::Scratch,
            xn: &'a [f64],
            y: f64,
            best: &'a mut Best,
        }
        impl<F: LocalModel, const N: usize> pulp::WithSimd for Pass<'_, F, N> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) {
                let Pass { pop, params, scratch, xn, y, best } = self;
                let (n, fields, bound) = (pop.n_in, pop.rfs.len(), pop.rules.skip_bound);
                for g in 0..fields.div_ceil(ACT_LANES) {
                    // A field's update changes only its own metric, so the distances of the
                    // rest of its group, computed before, are still current.
                    let group = pop.act.distances_in::<N>(F::UPDATE_DISTANCE, g, xn);
                    let lanes = (fields - g * ACT_LANES).min(ACT_LANES);
                    if all_far(&group, lanes, |q| q > bound) {
                        continue;
                    }
                    for (lane, &q) in group[..lanes].iter().enumerate() {
                        let k = g * ACT_LANES + lane;
                        if pop.take_sample::<N>(params, scratch, k, q, xn, y, best) {
                            pop.act.set_metric(k, n, pop.rfs[k].metric_diagonal());
                        }
                    }
                }
            }
        }
        pulp::Arch::new().dispatch(Pass::<F, N> { pop: self, params, scratch, xn, y, best });
    }

    /// Field `k` at squared distance `q` from the normalized sample `xn`: its activation
    /// ranked in `best` and, above [`W_UPDATE`], the update; whether its metric changed.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn take_sample<const N: usize>(
        &mut self,
        params: &F::Params,
        scratch: &mut F::Scratch,
        k: usize,
        q: f64,
        xn: &[f64],
        y: f64,
        best: &mut Best,
    ) -> bool {
        // A field this far is neither updated, nor the most active one a new field could
        // copy, nor one of two to prune: its activation is not needed.
        if q > self.rules.skip_bound {
            return false;
        }
        let w = (-0.5 * q).exp();
        if w > best.w_sec {
            if w > best.w_max {
                (best.w_sec, best.i_sec) = (best.w_max, best.i_max);
                (best.w_max, best.i_max) = (w, k);
            } else {
                (best.w_sec, best.i_sec) = (w, k);
            }
        }
        w > W_UPDATE && self.rfs[k].update::<N>(params, scratch, xn, y, w)
    }

    /// `x` (raw units) times the reciprocals of `norm_in`, into `buf`.
    #[inline]
    pub(crate) fn normalize<'b>(&self, x: &[f64], buf: &'b mut [f64; MAX_INPUTS]) -> &'b [f64] {
        let xn = &mut buf[..self.n_in];
        for ((v, xi), s) in xn.iter_mut().zip(x).zip(&self.inv_norm) {
            *v = xi * s;
        }
        xn
    }

    /// Calls `f` with every trusted field whose activation at normalized `xn` exceeds
    /// `cutoff` and that activation, in field order; `bound` is a squared distance at and
    /// beyond which the activation is at or below the cutoff (with a margin against
    /// rounding).
    #[inline]
    pub(crate) fn for_each_active(
        &self,
        xn: &[f64],
        cutoff: f64,
        bound: f64,
        mut f: impl FnMut(&F, f64),
    ) {
        self.for_each_near(xn, bound, |rf, q| {
            let w = (-0.5 * q).exp();
            if w > cutoff {
                f(rf, w);
            }
        });
    }

    /// Calls `f` with every trusted field nearer normalized `xn` than squared distance
    /// `bound` and that squared distance, in field order.
    #[inline]
    fn for_each_near(&self, xn: &[f64], bound: f64, mut f: impl FnMut(&F, f64)) {
        if !self.rules.grouped_updates {
            for rf in self.rfs.iter().filter(|rf| rf.trustworthy()) {
                let q = rf.dist(xn);
                if q < bound {
                    f(rf, q);
                }
            }
            return;
        }
        // One copy per small input dimension.
        by_input_dimension!(self.n_in => self.grouped_query_pass::<N>(xn, bound, f));
    }

    /// [`Self::for_each_near`] from the contiguous copy of every centre and metric
    /// diagonal, for `N` inputs (0: any), compiled for the widest vector unit this machine
    /// has (the same operations in the same order on any): a query tests every field, and
    /// with a cutoff most are too far for their own data to be read.
    fn grouped_query_pass<const N: usize>(&self, xn: &[f64], bound: f64, f: impl FnMut(&F, f64)) {
        struct Pass<'a, F: LocalModel, G: FnMut(&F, f64), const N: usize> {
            pop: &'a Population<F>,
            xn: &'a [f64],
            bound: f64,
            f: G,
        }
        impl<F: LocalModel, G: FnMut(&F, f64), const N: usize> pulp::WithSimd for Pass<'_, F, G, N> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) {
                let Pass { pop, xn, bound, mut f } = self;
                let fields = pop.rfs.len();
                for g in 0..fields.div_ceil(ACT_LANES) {
                    let group = pop.act.distances_dv_v::<N>(g, xn);
                    let lanes = (fields - g * ACT_LANES).min(ACT_LANES);
                    if all_far(&group, lanes, |q| q >= bound) {
                        continue;
                    }
                    for (lane, &q) in group[..lanes].iter().enumerate() {
                        let rf = &pop.rfs[g * ACT_LANES + lane];
                        if q < bound && rf.trustworthy() {
                            f(rf, q);
                        }
                    }
                }
            }
        }
        pulp::Arch::new().dispatch(Pass::<F, _, N> { pop: self, xn, bound, f });
    }

    /// The activation-weighted mean of the active fields' local predictions at raw `x`; not
    /// supported (value 0) where none is active. Never allocates.
    ///
    /// The sums run in field order, as every field's terms would be added; a field whose
    /// terms are too small to change either sum's bits (`crate::sums`) is passed over
    /// without its exponential. At cutoff 0 that is most fields (85 % of the terms of
    /// the LWPR rows of a default map cell), and the result is the full sum's bit for bit.
    pub(crate) fn evaluate(&self, x: &[f64], cutoff: f64, bound: f64) -> Prediction {
        let mut buf = [0.0; MAX_INPUTS];
        let xn = self.normalize(x, &mut buf);
        let mut sums = WeightedSums::EMPTY;
        self.for_each_near(xn, bound, |rf, q| {
            let y = rf.local_prediction(xn);
            if sums.unchanged_by(0.5 * q, y) {
                return;
            }
            let w = (-0.5 * q).exp();
            if w > cutoff {
                sums.add(w, w * y);
            }
        });
        let WeightedSums { w: sw, wy: swy, .. } = sums;
        if sw > 0.0 {
            Prediction { value: swy / sw, supported: true }
        } else {
            Prediction { value: 0.0, supported: false }
        }
    }

    /// The prediction and the confidence bound of LWPR's 2005 paper (Section 3.4) at raw `x`:
    /// `local(field, xn, w)` gives an active field's prediction `y_k` and variance `σ²_k`,
    /// and `conf = √|Σ w_k σ²_k + Σ w_k y_k² − (Σ w_k) ŷ²| / Σ w_k`. None active: `(0, ∞)`.
    /// Never allocates.
    pub(crate) fn predict_with_confidence(
        &self,
        x: &[f64],
        cutoff: f64,
        bound: f64,
        mut local: impl FnMut(&F, &[f64], f64) -> (f64, f64),
    ) -> (f64, f64) {
        let mut buf = [0.0; MAX_INPUTS];
        let xn = self.normalize(x, &mut buf);
        let (mut sw, mut swy, mut swyy, mut sconf) = (0.0, 0.0, 0.0, 0.0);
        self.for_each_active(xn, cutoff, bound, |rf, w| {
            let (yk, sigma2) = local(rf, xn, w);
            sw += w;
            swy += w * yk;
            swyy += w * yk * yk;
            sconf += w * sigma2;
        });
        if sw > 0.0 {
            let yp = swy / sw;
            (yp, (sconf + swyy - swy * yp).abs().sqrt() / sw)
        } else {
            (0.0, f64::INFINITY)
        }
    }

    /// Centres of the fields in input units.
    pub(crate) fn centres(&self) -> Vec<Vec<f64>> {
        self.rfs
            .iter()
            .map(|rf| rf.centre().iter().zip(&self.inv_norm).map(|(c, s)| c / s).collect())
            .collect()
    }

    /// Diagonals of the fields' distance metrics in input units: `D_jj · s_j²` for the
    /// reciprocal `s_j` of input j's `norm_in`.
    pub(crate) fn metric_diagonals(&self) -> Vec<Vec<f64>> {
        self.rfs
            .iter()
            .map(|rf| rf.metric_diagonal().zip(&self.inv_norm).map(|(d, s)| d * (s * s)).collect())
            .collect()
    }
}

/// What an incremental model (a struct with `params`, the checked parameters with
/// `cutoff`, `epochs` and `order`; `dist_bound`; and `pop`, its [`Population`]) answers the
/// same way whatever its fields learn, written once: its [`Fit`](crate::Fit) (an empty
/// model trained for `epochs` in `order`), its [`Predict`](crate::Predict) (the
/// population's activation-weighted mean, with the model's own documentation of
/// `evaluate`), `params` and the population's counters, centres and metric diagonals.
macro_rules! population_model {
    ($model:ident, $params:ident, $method:literal, $(#[$evaluate:meta])* evaluate) => {
        impl $crate::params::Fit for $params {
            type Model = $model;

            /// Trains an empty model for `epochs` passes over the rows in `order` (no
            /// per-row weights).
            fn fit(&self, data: &$crate::data::Dataset<'_>) -> $crate::error::Result<$model> {
                if data.weights().is_some() {
                    return Err($crate::error::Error::UnusedWeights { method: $method });
                }
                let mut model = $model::new(self, data.n_inputs())?;
                model.train(data, self.epochs, self.order)?;
                Ok(model)
            }
        }

        impl $crate::predict::Predict for $model {
            fn n_inputs(&self) -> usize {
                self.pop.n_in
            }

            /// [`Predict::evaluate`](crate::Predict::evaluate)'s value. Unchecked: a
            /// wrong length panics, a NaN gives NaN.
            fn predict(&self, x: &[f64]) -> f64 {
                $crate::predict::Predict::evaluate(self, x).value
            }

            $(#[$evaluate])*
            fn evaluate(&self, x: &[f64]) -> $crate::predict::Prediction {
                self.pop.evaluate(x, self.params.cutoff, self.dist_bound)
            }
        }

        impl $model {
            /// The parameters the model was built with.
            pub fn params(&self) -> &$params {
                &self.params
            }

            /// Number of receptive fields.
            pub fn n_receptive_fields(&self) -> usize {
                self.pop.rfs.len()
            }

            /// Number of samples the model has been updated with.
            pub fn n_updates(&self) -> u64 {
                self.pop.n_updates
            }

            /// Number of receptive fields removed by pruning.
            pub fn n_pruned(&self) -> u64 {
                self.pop.n_pruned
            }

            /// Centres of the receptive fields in input units (one vector of n_inputs per
            /// receptive field).
            pub fn centres(&self) -> Vec<Vec<f64>> {
                self.pop.centres()
            }

            /// Diagonals of the receptive fields' distance metrics `D_k` in input units
            /// (one vector of n_inputs per receptive field, each in 1 / input unit²):
            /// `1/√D_jj` is receptive field k's width along input j, so a small entry
            /// marks an input it has learned to ignore.
            pub fn metric_diagonals(&self) -> Vec<Vec<f64>> {
                self.pop.metric_diagonals()
            }
        }
    };
}
pub(crate) use population_model;

/// The update of a receptive field in one copy per small input dimension:
/// `by_input_dimension!(n => self.update_n::<N>(args…))` calls `update_n::<1>` to
/// `update_n::<6>` for n = 1 to 6 and the general copy `update_n::<0>` for any other n.
/// With n a constant ([`dim`]) the loops over inputs unroll and lose their bounds checks,
/// which at n = 2 are most of an update's instructions; every copy does the same operations
/// in the same order, so the results are bit for bit those of the general one.
macro_rules! by_input_dimension {
    ($n:expr => $recv:ident . $method:ident ::<N>($($arg:expr),* $(,)?)) => {
        match $n {
            1 => $recv.$method::<1>($($arg),*),
            2 => $recv.$method::<2>($($arg),*),
            3 => $recv.$method::<3>($($arg),*),
            4 => $recv.$method::<4>($($arg),*),
            5 => $recv.$method::<5>($($arg),*),
            6 => $recv.$method::<6>($($arg),*),
            _ => $recv.$method::<0>($($arg),*),
        }
    };
}
pub(crate) use by_input_dimension;

/// The input dimension: the constant `N` of a copy specialized by [`by_input_dimension`],
/// or `n` in the general one (`N = 0`).
#[inline(always)]
pub(crate) const fn dim<const N: usize>(n: usize) -> usize {
    if N == 0 { n } else { N }
}

/// The dot product of `a` and `b` (over the shorter of the two).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// Whether each of the first `lanes` distances of a group is `far` (a full group in one
/// test, without a branch per field).
#[inline(always)]
fn all_far(group: &[f64; ACT_LANES], lanes: usize, far: impl Fn(f64) -> bool) -> bool {
    if lanes == ACT_LANES {
        group.iter().fold(true, |all, &q| all & far(q))
    } else {
        group[..lanes].iter().all(|&q| far(q))
    }
}

/// A sample of two inputs and its target.
#[cfg(test)]
pub(crate) type TwoInputSample = ([f64; 2], f64);

/// 4000 noisy samples of a sine ridge over [−2, 2)², and 3000 queries inside those data,
/// at their edge and far beyond them; the same on every run.
#[cfg(test)]
pub(crate) fn sine_ridge_and_queries() -> (Vec<TwoInputSample>, Vec<Vec<f64>>) {
    let mut state = 3u64;
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let samples = (0..4000)
        .map(|_| {
            let x = [2.0 * next(), 2.0 * next()];
            (x, (3.0 * x[0]).sin() * x[1] + 0.1 * next())
        })
        .collect();
    let queries = (0..3000)
        .map(|i| {
            let r = [0.5, 2.0, 2.5, 6.0, 40.0][i % 5];
            vec![r * next(), r * next()]
        })
        .collect();
    (samples, queries)
}

#[cfg(test)]
impl<F: LocalModel> Population<F> {
    /// Asserts that [`Self::evaluate`] at `queries` is, bit for bit, every active field's
    /// terms added in field order, at cutoff 0 and at LWPR's default cutoff, and that at
    /// cutoff 0 it passed over more than a fifth of the terms (so the comparison tested
    /// the shortcut).
    pub(crate) fn assert_evaluate_is_the_full_sum(&self, queries: &[Vec<f64>]) {
        let (mut terms, mut passed_over) = (0usize, 0usize);
        for cutoff in [0.0, 0.001] {
            let bound = dist_bound(cutoff);
            for x in queries {
                let mut buf = [0.0; MAX_INPUTS];
                let xn = self.normalize(x, &mut buf);
                let (mut sw, mut swy) = (0.0, 0.0);
                let mut sums = WeightedSums::EMPTY;
                self.for_each_active(xn, cutoff, bound, |rf, w| {
                    let y = rf.local_prediction(xn);
                    if cutoff == 0.0 {
                        terms += 1;
                        passed_over += usize::from(sums.unchanged_by(-w.ln(), y));
                    }
                    sw += w;
                    swy += w * y;
                    sums.add(w, w * y);
                });
                let got = self.evaluate(x, cutoff, bound);
                assert_eq!(got.supported, sw > 0.0, "{x:?} cutoff {cutoff}");
                let full = if sw > 0.0 { swy / sw } else { 0.0 };
                assert_eq!(got.value.to_bits(), full.to_bits(), "{x:?} cutoff {cutoff}");
            }
        }
        assert!(passed_over * 5 > terms, "{passed_over} of {terms} terms passed over");
    }
}

/// The two most activated fields of an update so far (index `usize::MAX`: none).
struct Best {
    w_max: f64,
    i_max: usize,
    w_sec: f64,
    i_sec: usize,
}

/// The squared distance at and beyond which the activation `exp(−q/2)` is at or below
/// `cutoff` (with a relative margin, so that rounding cannot drop a field the cutoff keeps);
/// at cutoff 0, where the activation underflows to 0 (e^−750 is below half the smallest
/// subnormal), which no cutoff keeps either.
pub(crate) fn dist_bound(cutoff: f64) -> f64 {
    if cutoff > 0.0 { -2.0 * cutoff.ln() * (1.0 + 1e-12) } else { ACTIVATION_UNDERFLOW_Q }
}

/// The squared distance at and beyond which an activation `exp(−q / 2)` is 0 in f64.
pub(crate) const ACTIVATION_UNDERFLOW_Q: f64 = 1500.0;

#[cfg(test)]
mod tests {
    use super::EPOCHS_PARAM;
    use crate::{LwprParams, ParamTable, RfwrParams};

    #[test]
    fn the_epochs_name_is_a_row_of_both_tables() {
        for names in [LwprParams::specs(), RfwrParams::specs()]
            .map(|specs| specs.into_iter().map(|s| s.name).collect::<Vec<_>>())
        {
            assert!(names.contains(&EPOCHS_PARAM), "{names:?}");
        }
    }
}
