//! Fuzz entry points, one function per target. Each takes arbitrary bytes, drives one
//! public API with them and asserts what must hold for every input: no panic, and the
//! properties named at each function. The fuzz targets in `fuzz_targets/` call these and
//! nothing else; `crates/cli/tests/fuzz_corpus.rs` compiles this same file and replays
//! the committed corpus through it on stable, so a crash found once stays a test.

use std::path::Path;

/// A cursor over the fuzzer's bytes; reading past the end gives zeros.
pub struct Bytes<'a> {
    data: &'a [u8],
}

impl<'a> Bytes<'a> {
    /// A reader over `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Self { data }
    }
    /// The next byte (0 once exhausted).
    pub fn byte(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }
    /// A number in `0..=max`.
    pub fn upto(&mut self, max: usize) -> usize {
        let v = u16::from_le_bytes([self.byte(), self.byte()]) as usize;
        v % (max + 1)
    }
    /// Any `f64`, NaN and infinities included.
    pub fn any_f64(&mut self) -> f64 {
        let mut b = [0u8; 8];
        b.iter_mut().for_each(|x| *x = self.byte());
        f64::from_le_bytes(b)
    }
    /// A value that is mostly small and finite, sometimes extreme or non-finite: one tag
    /// byte picks the kind.
    pub fn value(&mut self) -> f64 {
        match self.byte() % 16 {
            0 => self.any_f64(),
            1 => 0.0,
            2 => 1e300 * if self.byte().is_multiple_of(2) { 1.0 } else { -1.0 },
            _ => (self.byte() as i8) as f64 / 16.0,
        }
    }
    /// The rest of the bytes.
    pub fn rest(&mut self) -> &'a [u8] {
        std::mem::take(&mut self.data)
    }
}

/// The demonstration and trajectory CSV readers. Whatever the bytes, reading returns a
/// value or an error; a demonstration that reads is written back and read again to the
/// same value (the writer writes what the reader accepts).
pub fn csv_readers(data: &[u8]) {
    let source = Path::new("fuzz.csv");
    for header in [true, false] {
        let Ok(table) = motion::Table::from_reader(data, source, header) else { continue };
        // A table without columns (an empty file read without a header) is no CSV to
        // write back.
        if table.headers().is_empty() {
            continue;
        }
        if let Ok(text) = table.to_csv_string() {
            let back = motion::Table::from_reader(text.as_bytes(), source, true)
                .expect("a written table reads back");
            if table.rows() > 0 {
                assert_eq!(back.columns(), table.columns());
            }
        }
        for derivatives in [motion::DerivativeMode::Recompute, motion::DerivativeMode::Logged] {
            let opts = motion::ReadOptions { derivatives, ..Default::default() };
            let _ = motion::trajectory_from_table(&table, &opts);
            let Ok(demo) = motion::demonstration_from_table(&table, &opts) else { continue };
            let text = motion::demonstration_table(&demo, &Default::default())
                .to_csv_string()
                .expect("a demonstration is finite");
            let logged =
                motion::ReadOptions { derivatives: motion::DerivativeMode::Logged, ..opts };
            let back = motion::Table::from_reader(text.as_bytes(), source, true)
                .and_then(|t| motion::demonstration_from_table(&t, &logged))
                .expect("a written demonstration reads back");
            assert_eq!(back, demo);
        }
        resampled_at_1_khz(&table);
    }
}

/// The table read as `--rate 1000` reads a log: a demonstration that reads is on the
/// 1 kHz grid and finite. Only tables whose grid stays under 10⁵ samples: the reader's
/// limit of 2·10⁷ samples per channel is a memory bound (nine columns of 2·10⁷ f64 are
/// 1.4 GB before any derivative), too close to libFuzzer's 2 GB allowance to fuzz.
fn resampled_at_1_khz(table: &motion::Table) {
    const RATE_HZ: f64 = 1000.0;
    let Ok(t) = table.column("t") else { return };
    let (Some(first), Some(last)) = (t.first(), t.last()) else { return };
    let grid_samples = (last - first).abs() * RATE_HZ;
    if grid_samples.is_nan() || grid_samples >= 1e5 {
        return;
    }
    let opts = motion::ReadOptions {
        resample: Some(motion::Resampling::new(RATE_HZ)),
        ..Default::default()
    };
    let _ = motion::trajectory_from_table(table, &opts);
    if let Ok(demo) = motion::demonstration_from_table(table, &opts) {
        assert!((demo.dt() * RATE_HZ - 1.0).abs() < 1e-9, "step {} s at 1 kHz", demo.dt());
        motion::demonstration_table(&demo, &Default::default())
            .to_csv_string()
            .expect("a resampled demonstration is finite");
    }
}

const POLICY_HEADER: usize = 8 + 2 + 1 + 8 + 8;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The policy model loader. The bytes are loaded as they are, and again with the header's
/// length and checksum made consistent with the payload (so that mutations reach the
/// payload decoder instead of stopping at the checksum). A policy that loads answers a
/// checked query with a value or an error, and saves to the same bytes it loads from.
pub fn policy_load(data: &[u8]) {
    let _ = generalize::TaskPolicy::from_bytes(data);
    if data.len() < POLICY_HEADER {
        return;
    }
    let mut fixed = data.to_vec();
    let body_len = (fixed.len() - POLICY_HEADER) as u64;
    let sum = fnv1a(&fixed[POLICY_HEADER..]);
    fixed[..8].copy_from_slice(&generalize::MAGIC);
    fixed[8..10].copy_from_slice(&generalize::FORMAT_VERSION.to_le_bytes());
    fixed[11..19].copy_from_slice(&body_len.to_le_bytes());
    fixed[19..27].copy_from_slice(&sum.to_le_bytes());
    let Ok(policy) = generalize::TaskPolicy::from_bytes(&fixed) else { return };
    for axis in policy.axis_policies() {
        let q = vec![0.5; axis.n_inputs()];
        if let Ok(out) = axis.predict(&q) {
            assert!(out.force.is_finite(), "a loaded policy predicted {}", out.force);
        }
    }
    let n = policy.axes().len();
    let mut state = policy.step_state();
    if let Ok(out) = policy.step(&vec![0.5; n], &vec![0.0; n], &vec![0.0; n], &mut state) {
        assert!(out.iter().all(|o| o.force.is_finite()), "a loaded policy stepped to {out:?}");
    }
    let again = generalize::TaskPolicy::from_bytes(&policy.to_bytes()).expect("saved bytes load");
    assert_eq!(again.to_bytes(), policy.to_bytes());
}

/// The regress model loaders (postcard, as inside policy files): the first byte picks
/// `LinearModel`, `LwrModel` or `LwprModel`. A model that loads answers a checked query of
/// its input count with a value or an error.
pub fn regress_load(data: &[u8]) {
    use regress::Predict;
    fn query<M: Predict>(m: &M) {
        if m.n_inputs() <= regress::LWR_MAX_INPUTS.max(64) {
            let _ = m.predict_checked(&vec![0.25; m.n_inputs()]);
        }
    }
    let Some((&kind, body)) = data.split_first() else { return };
    match kind % 3 {
        0 => {
            if let Ok(m) = postcard::from_bytes::<regress::LinearModel>(body) {
                query(&m);
            }
        }
        1 => {
            if let Ok(m) = postcard::from_bytes::<regress::LwrModel>(body) {
                query(&m);
            }
        }
        _ => {
            if let Ok(m) = postcard::from_bytes::<regress::LwprModel>(body) {
                query(&m);
            }
        }
    }
}

/// DTW on arbitrary series and options: `dtw`, `dtw_distance` and `lb_keogh` return a
/// value or an error; the distance without the path equals the one with it; the path
/// runs from (0, 0) to (n − 1, m − 1) in unit steps; LB_Keogh never exceeds the banded
/// distance it bounds.
pub fn dtw(data: &[u8]) {
    let mut b = Bytes::new(data);
    let channels = b.upto(4);
    let n = b.upto(48);
    let m = b.upto(48);
    let normalization = match b.byte() % 3 {
        0 => align::Normalization::None,
        1 => align::Normalization::PerSeries,
        _ => align::Normalization::Pooled,
    };
    let band = b.byte().is_multiple_of(2).then(|| b.upto(60));
    let weights = b.byte().is_multiple_of(4).then(|| (0..b.upto(5)).map(|_| b.value()).collect());
    let upper_bound = b.byte().is_multiple_of(2).then(|| b.value());
    let xa: Vec<f64> = (0..n * channels.max(1)).map(|_| b.value()).collect();
    let xb: Vec<f64> = (0..m * channels.max(1)).map(|_| b.value()).collect();
    let opts =
        align::DtwOptions { band, normalization, weights, upper_bound, ..Default::default() };
    let full = align::dtw(&xa, &xb, channels, &opts);
    let plain = align::DtwOptions { upper_bound: None, ..opts.clone() };
    let dist = align::dtw_distance(&xa, &xb, channels, &plain);
    let _ = align::dtw_distance(&xa, &xb, channels, &opts);
    match (&full, &dist) {
        (Ok(al), Ok(Some(d))) => {
            assert_eq!(al.distance, *d, "the distance with and without the path differ");
            let (nn, mm) = (xa.len() / channels, xb.len() / channels);
            assert_eq!(al.path.first(), Some(&(0, 0)));
            assert_eq!(al.path.last(), Some(&(nn - 1, mm - 1)));
            for w in al.path.windows(2) {
                let step = (w[1].0 - w[0].0, w[1].1 - w[0].1);
                assert!(matches!(step, (1, 1) | (1, 0) | (0, 1)), "step {step:?}");
            }
            if nn == mm {
                let r = band.unwrap_or(nn);
                if let Ok(lb) = align::lb_keogh(&xa, &xb, channels, r, &opts) {
                    assert!(lb <= al.distance * (1.0 + 1e-9) + 1e-9, "LB {lb} > {}", al.distance);
                }
            }
        }
        (Ok(_), Ok(None)) => panic!("dtw_distance abandoned without an upper bound"),
        (Ok(al), Err(e)) => panic!("dtw gave {} but dtw_distance failed: {e}", al.distance),
        _ => {}
    }
}

/// The LWPR update stream: an empty model, then updates with arbitrary values (non-finite
/// ones must be refused and leave the model as it was) and predictions between them.
pub fn lwpr_update(data: &[u8]) {
    let mut b = Bytes::new(data);
    let n_inputs = 1 + b.upto(3);
    use regress::ParamGuard;
    let mut params = regress::LwprParams::default();
    if b.byte().is_multiple_of(2) {
        params = params.init_d(b.value());
    }
    if b.byte().is_multiple_of(2) {
        params = params.meta(true);
    }
    if b.byte().is_multiple_of(2) {
        params = params.diag_only(false);
    }
    let Ok(valid) = params.check() else { return };
    let Ok(mut model) = regress::LwprModel::new(&valid, n_inputs) else { return };
    let steps = b.upto(300);
    for _ in 0..steps {
        let x: Vec<f64> = (0..n_inputs).map(|_| b.value()).collect();
        let y = b.value();
        let finite = x.iter().all(|v| v.is_finite()) && y.is_finite();
        let before = model.n_updates();
        let result = model.update(&x, y);
        if !finite {
            assert!(result.is_err(), "a non-finite sample was accepted");
            assert_eq!(model.n_updates(), before);
        }
        let _ = regress::Predict::predict_checked(&model, &x);
    }
}

/// The Eq. 9 search: on an arbitrary average path and metric, the tree search and the
/// tracked search give the exhaustive scan's answer for arbitrary finite queries.
pub fn nearest(data: &[u8]) {
    let mut b = Bytes::new(data);
    let p = b.upto(generalize::MAX_INPUTS + 1);
    let n = b.upto(200);
    let metric = if b.byte().is_multiple_of(2) {
        generalize::NearestMetric::Raw
    } else {
        generalize::NearestMetric::Standardized
    };
    let raw: Vec<f64> = (0..n * p).map(|_| b.value()).collect();
    let mean: Vec<f64> = (0..p).map(|_| b.value()).collect();
    let scale: Vec<f64> = (0..p).map(|_| b.value()).collect();
    let Ok(standardizer) = regress::Standardizer::from_parts(mean, scale) else { return };
    let Ok(path) = generalize::AveragePath::new(raw, p, metric, standardizer) else { return };
    let mut cursor = generalize::Cursor::default();
    for _ in 0..1 + b.upto(20) {
        let q: Vec<f64> = (0..p).map(|_| b.value()).collect();
        if q.iter().any(|v| !v.is_finite()) {
            continue;
        }
        // Where a squared distance overflows, every point is "infinitely far" and any
        // answer is as good: the property is about the searches' arithmetic, not ties at
        // infinity.
        let metric_q: Vec<f64> = match metric {
            generalize::NearestMetric::Raw => q.clone(),
            generalize::NearestMetric::Standardized => {
                q.iter().zip(path.mean()).zip(path.scale()).map(|((v, m), s)| (v - m) / s).collect()
            }
        };
        let overflow = (0..path.len()).any(|i| {
            let pt: Vec<f64> = match metric {
                generalize::NearestMetric::Raw => path.point(i).to_vec(),
                generalize::NearestMetric::Standardized => path
                    .point(i)
                    .iter()
                    .zip(path.mean())
                    .zip(path.scale())
                    .map(|((v, m), s)| (v - m) / s)
                    .collect(),
            };
            !metric_q.iter().zip(&pt).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().is_finite()
        });
        if overflow {
            continue;
        }
        let want = path.nearest_exhaustive(&q);
        assert_eq!(path.nearest(&q), want, "tree search disagrees with the scan");
        assert_eq!(path.nearest_tracked(&q, &mut cursor), want, "tracked search disagrees");
    }
}

/// The `--set key=value` parsing of fit options: every line of the input is one setting;
/// each is accepted or refused with an error, and options that were accepted pass the
/// options check.
pub fn fit_set(data: &[u8]) {
    let Some((&m, rest)) = data.split_first() else { return };
    let methods = [
        generalize::Method::Gwdl,
        generalize::Method::Dlwr,
        generalize::Method::Lwr,
        generalize::Method::Lwpr,
        generalize::Method::Lr,
    ];
    let mut params = generalize::PolicyParams::new(methods[m as usize % methods.len()]);
    let text = String::from_utf8_lossy(rest);
    for line in text.lines() {
        let (k, v) = line.split_once('=').unwrap_or((line, ""));
        let mut trial = params.clone();
        if trial.set(k.trim(), v.trim()).is_ok() {
            trial.check_ref().expect("an accepted setting leaves valid parameters");
            params = trial;
        }
    }
}

/// The ROS 2 bag reader: the bytes as an MCAP file, listed and imported with the topics
/// of the example bags (with and without the twist), and as one message of every type
/// the decoder reads. Whatever the bytes: a value or an error, never a panic; a
/// demonstration that imports is finite (it writes as CSV) and on the grid asked for.
pub fn bag_import(data: &[u8]) {
    let source = Path::new("fuzz.mcap");
    let _ = motion::list_bag_topics_bytes(data, source);
    let mut opts = motion::BagOptions::new("/ft_sensor/wrench", "/tool/pose", 500.0);
    for twist in [None, Some("/tool/twist")] {
        opts.twist_topic = twist.map(str::to_string);
        if let Ok(import) = motion::import_bag_bytes(data, source, &opts) {
            let d = &import.demonstration;
            assert!((d.dt() * 500.0 - 1.0).abs() < 1e-9, "step {} s at 500 Hz", d.dt());
            motion::demonstration_table(d, &Default::default())
                .to_csv_string()
                .expect("an imported demonstration is finite");
        }
    }
    for kind in [
        motion::MessageKind::WrenchStamped,
        motion::MessageKind::PoseStamped,
        motion::MessageKind::TwistStamped,
    ] {
        let _ = motion::decode_stamped(kind, data);
    }
}

/// The Savitzky–Golay filter and the resampling onto a grid, at a rate, window, order and
/// derivative the bytes choose (rates from 1 Hz to 10 MHz, or any `f64`). A filter that
/// answers gives one value per sample, and smoothing a constant gives the constant; work
/// beyond `MAX_FILTER_WORK` is refused before any grid is built; a resampled
/// demonstration is on the grid of the rate and finite.
pub fn savgol_resample(data: &[u8]) {
    let mut b = Bytes::new(data);
    let rate = match b.byte() % 4 {
        0 => b.any_f64(),
        1 => 10f64.powf(b.upto(70) as f64 / 10.0),
        2 => [100.0, 500.0, 1000.0, 2000.0, 1e5, 1e6][b.upto(5)],
        _ => b.value().abs() * 1000.0,
    };
    let window = match b.byte() % 3 {
        0 => 0.051,
        1 => b.any_f64(),
        _ => b.upto(1000) as f64 * 1e-3,
    };
    let order = b.upto(5);
    let deriv = b.upto(order + 1);
    let sg = motion::SavitzkyGolay { window, order };
    let n = b.upto(2048);
    let constant = b.byte().is_multiple_of(2);
    let c = b.value();
    let y: Vec<f64> = (0..n).map(|_| if constant { c } else { b.value() }).collect();
    let dt = 1.0 / rate;
    if let Ok(out) = sg.derivative(&y, dt, deriv) {
        assert_eq!(out.len(), n);
        if constant && deriv == 0 && c.abs() <= 1e6 {
            for (k, v) in out.iter().enumerate() {
                assert!((v - c).abs() <= 1e-6 * (1.0 + c.abs()), "sample {k}: {v} for {c}");
            }
        }
    }
    // A log with times the bytes choose, read as `--rate` reads it.
    let rows = b.upto(300);
    let mut t = b.value();
    let mut cols = vec![Vec::new(); 3];
    for _ in 0..rows {
        cols[0].push(t);
        cols[1].push(b.value());
        cols[2].push(b.value());
        t += match b.byte() % 4 {
            0 => b.value(),
            _ => 1e-3 * (1.0 + (b.byte() as i8) as f64 / 512.0),
        };
    }
    let headers = ["t", "x_a", "f_a"].map(String::from).to_vec();
    let Ok(table) = motion::Table::new(headers, cols) else { return };
    let Ok(times) = table.column("t") else { return };
    let (Some(&first), Some(&last)) = (times.first(), times.last()) else { return };
    // The grid's samples as the reader counts them before it resamples.
    let grid = ((last - first) * rate).floor() + 1.0;
    if !grid.is_finite() || grid < 1.0 {
        return;
    }
    let costly = sg
        .check_cost(dt, grid.min(1e18) as usize)
        .is_err_and(|e| matches!(e, motion::Error::FilterTooCostly { .. }));
    // Grids above 10⁵ samples are left out (memory, as in `csv_readers`) unless the filter
    // refuses them, which it must do before the grid is built.
    if grid >= 1e5 && !costly {
        return;
    }
    let opts = motion::ReadOptions {
        savgol: sg,
        resample: Some(motion::Resampling { rate, max_gap_steps: 1.0 + b.upto(20) as f64 }),
        ..Default::default()
    };
    match motion::demonstration_from_table(&table, &opts) {
        Ok(demo) => {
            assert!(!costly, "a filter beyond the limit ran");
            assert!((demo.dt() * rate - 1.0).abs() < 1e-9, "step {} s at {rate} Hz", demo.dt());
            motion::demonstration_table(&demo, &Default::default())
                .to_csv_string()
                .expect("a resampled demonstration is finite");
        }
        Err(e) => {
            if costly && grid >= 1e5 {
                assert!(e.to_string().contains("multiply-adds"), "{e}");
            }
        }
    }
}
