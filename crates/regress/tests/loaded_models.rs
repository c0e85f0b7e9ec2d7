//! A stored model is checked when it is loaded: no byte sequence may give a model that
//! panics (or indexes out of bounds) when it predicts or, for LWPR, keeps learning.

use faer::Mat;
use forcegen_regress::{
    Centres, Dataset, Fit, LinearModel, LrParams, LwprModel, LwprParams, LwrModel, LwrParams,
    Predict,
};
use proptest::prelude::*;

fn data() -> (Mat<f64>, Vec<f64>) {
    let x = Mat::from_fn(120, 2, |i, j| ((i * (j + 3)) % 23) as f64 * 0.1 - 1.1 + 0.05 * j as f64);
    let y = (0..120).map(|i| (2.0 * x[(i, 0)]).sin() + x[(i, 1)] * x[(i, 0)]).collect();
    (x, y)
}

/// Serialized models of every kind: LR, LWR, odd LWR, LWPR with a diagonal and with a full
/// metric.
fn payloads() -> Vec<(&'static str, Vec<u8>)> {
    let (x, y) = data();
    let d = Dataset::new(x.as_ref(), &y).unwrap();
    let lr = LrParams::default().fit(&d).unwrap();
    let lwr = LwrParams::default().fields(6).fit(&d).unwrap();
    let odd = LwrParams::default()
        .odd(true)
        .centres(Centres::Explicit { raw: vec![vec![0.5, 0.5], vec![-0.2, 0.7]] })
        .fit(&d)
        .unwrap();
    let diag = LwprParams::default().epochs(3).fit(&d).unwrap();
    let full = LwprParams::default().epochs(3).diag_only(false).fit(&d).unwrap();
    assert!(diag.n_receptive_fields() > 1 && full.n_receptive_fields() > 1);
    vec![
        ("lr", postcard::to_allocvec(&lr).unwrap()),
        ("lwr", postcard::to_allocvec(&lwr).unwrap()),
        ("odd", postcard::to_allocvec(&odd).unwrap()),
        ("lwpr", postcard::to_allocvec(&diag).unwrap()),
        ("lwpr", postcard::to_allocvec(&full).unwrap()),
    ]
}

const QUERIES: [[f64; 2]; 4] = [[0.0, 0.0], [0.3, -0.4], [1e3, -1e3], [-0.9, 0.2]];

/// Loads `bytes` as a model of `kind` and, if it loads, uses it every way a caller can.
fn load_and_use(kind: &str, bytes: &[u8]) -> bool {
    fn use_model(m: &impl Predict) {
        let p = m.n_inputs();
        for q in QUERIES {
            let q: Vec<f64> = (0..p).map(|j| q[j % 2]).collect();
            let _ = m.predict(&q);
            let _ = m.evaluate(&q);
            let _ = m.predict_checked(&q);
        }
        let _ = m.predict_checked(&[]);
    }
    match kind {
        "lr" => postcard::from_bytes::<LinearModel>(bytes).map(|m| use_model(&m)).is_ok(),
        "lwr" | "odd" => postcard::from_bytes::<LwrModel>(bytes)
            .map(|m| {
                use_model(&m);
                let q = vec![0.1; m.n_inputs()];
                let _ = (m.max_weight(&q), m.centres_z(), m.local_models());
            })
            .is_ok(),
        _ => postcard::from_bytes::<LwprModel>(bytes)
            .map(|mut m| {
                use_model(&m);
                let q = vec![0.1; m.n_inputs()];
                let _ = m.predict_with_confidence(&q);
                let _ = (m.metric_diagonals(), m.centres(), m.n_projections());
                for k in 0..20 {
                    let q: Vec<f64> =
                        (0..m.n_inputs()).map(|j| 0.1 * (k + j) as f64 - 1.0).collect();
                    m.update(&q, 0.5).unwrap();
                }
                use_model(&m);
            })
            .is_ok(),
    }
}

#[test]
fn intact_payloads_load_and_round_trip() {
    for (kind, bytes) in payloads() {
        assert!(load_and_use(kind, &bytes), "{kind} did not load");
        let again = match kind {
            "lr" => postcard::to_allocvec(&postcard::from_bytes::<LinearModel>(&bytes).unwrap()),
            "lwr" | "odd" => {
                postcard::to_allocvec(&postcard::from_bytes::<LwrModel>(&bytes).unwrap())
            }
            _ => postcard::to_allocvec(&postcard::from_bytes::<LwprModel>(&bytes).unwrap()),
        };
        assert_eq!(again.unwrap(), bytes, "{kind} does not round-trip");
    }
}

#[test]
fn lwpr_with_short_arrays_or_an_indefinite_metric_is_refused() {
    let (x, y) = data();
    let d = Dataset::new(x.as_ref(), &y).unwrap();
    let full = LwprParams::default().epochs(3).diag_only(false).fit(&d).unwrap();
    let text = serde_json::to_string(&full).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = value.clone();
        f(&mut v["rfs"][0]);
        serde_json::from_value::<LwprModel>(v)
    };
    assert!(edit(&|_| {}).is_ok());
    for key in ["d", "c", "mean_x", "slope", "ss2"] {
        let e = edit(&|rf| {
            rf[key].as_array_mut().unwrap().pop();
        })
        .unwrap_err();
        assert!(e.to_string().contains(&format!("{key}: ")), "{key}: {e}");
    }
    // D = [[1, 2], [2, 1]] is symmetric but indefinite, so no factor M gives it as MᵀM.
    let e = edit(&|rf| rf["d"] = serde_json::json!([1.0, 2.0, 2.0, 1.0])).unwrap_err();
    assert!(e.to_string().contains("d[0][0] = 1 is not the metric of its factor m"), "{e}");
    let e = edit(&|rf| rf["n_reg"] = serde_json::json!(0)).unwrap_err();
    assert!(e.to_string().contains("projections"), "{e}");
    let mut v = value.clone();
    v["n_in"] = serde_json::json!(3);
    assert!(serde_json::from_value::<LwprModel>(v).is_err());
    let mut v = value.clone();
    v["params"]["cutoff"] = serde_json::json!(2.0);
    assert!(serde_json::from_value::<LwprModel>(v).is_err());
}

/// One edit of a payload: overwrite a byte, or cut the payload short.
#[derive(Clone, Debug)]
enum Mutation {
    Set { at: usize, byte: u8 },
    Truncate { at: usize },
    Insert { at: usize, byte: u8 },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        8 => (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::Set { at, byte }),
        1 => any::<usize>().prop_map(|at| Mutation::Truncate { at }),
        1 => (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::Insert { at, byte }),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    if bytes.is_empty() {
        return;
    }
    match *m {
        Mutation::Set { at, byte } => {
            let i = at % bytes.len();
            bytes[i] = byte;
        }
        Mutation::Truncate { at } => bytes.truncate(at % bytes.len()),
        Mutation::Insert { at, byte } => {
            let i = at % bytes.len();
            bytes.insert(i, byte)
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Mutated payloads either fail to load or give a model that predicts, evaluates and
    /// (LWPR) learns without panicking.
    #[test]
    fn mutated_payloads_never_panic(
        which in 0usize..5,
        edits in proptest::collection::vec(mutation(), 1..6),
    ) {
        let payloads = payloads_cached();
        let (kind, original) = &payloads[which];
        let mut bytes = original.clone();
        for m in &edits {
            apply(&mut bytes, m);
        }
        load_and_use(kind, &bytes);
    }
}

fn payloads_cached() -> &'static [(&'static str, Vec<u8>)] {
    static CELL: std::sync::OnceLock<Vec<(&'static str, Vec<u8>)>> = std::sync::OnceLock::new();
    CELL.get_or_init(payloads)
}

#[test]
fn every_single_byte_edit_is_refused_or_harmless() {
    // Every position, three edits each: a low bit flipped (a nearby value or length), the
    // byte zeroed, the byte set to 0xFF (a NaN-like exponent, a long varint).
    for (kind, original) in payloads_cached() {
        let mut loaded = 0;
        for i in 0..original.len() {
            for edit in [original[i] ^ 1, 0, 0xFF] {
                let mut bytes = original.clone();
                bytes[i] = edit;
                loaded += usize::from(load_and_use(kind, &bytes));
            }
        }
        eprintln!(
            "{kind}: {} bytes, {loaded} of {} edits load",
            original.len(),
            3 * original.len()
        );
        // Most edits change a number, and most numbers may take other finite values.
        assert!(loaded > original.len(), "{kind}: only {loaded} edits load");
    }
}
