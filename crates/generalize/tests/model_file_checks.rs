//! What a fit saves loads again, and what loads is finite where the model needs it.

mod common;

use std::path::Path;

use forcegen_generalize::{LWPR_INIT_D_GRID, Method, ModelFileError, PolicyParams, TaskPolicy};
use proptest::prelude::*;

fn lwpr(epochs: usize, cutoff: f64, init_d: f64) -> PolicyParams {
    let mut p = PolicyParams::new(Method::Lwpr);
    p.set("epochs", &epochs.to_string()).unwrap();
    p.set("cutoff", &cutoff.to_string()).unwrap();
    p.set("init_d", &init_d.to_string()).unwrap();
    p
}

/// The policy's bytes decode to a policy with the same bytes.
fn assert_loads_again(policy: &TaskPolicy, what: &str) {
    let bytes = policy.to_bytes();
    let loaded = TaskPolicy::from_bytes(&bytes)
        .unwrap_or_else(|e| panic!("{what}: the fitted policy does not load: {e}"));
    assert_eq!(loaded.to_bytes(), bytes, "{what}");
}

/// The failure first seen: LWPR at init_d = 6.25 on the plant's demonstrations drives one
/// input's metric entry of a receptive field to zero, which the loader refused.
#[test]
fn lwpr_on_the_fixtures_at_the_tune_grids_init_d_loads_again() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let demos: Vec<_> = (1..=3)
        .map(|k| {
            let path = root.join(format!("demo{k}.csv"));
            motion::read_demonstration(&path, &Default::default()).unwrap()
        })
        .collect();
    let fitted = lwpr(20, 0.001, 6.25).check().unwrap().fit(&demos).unwrap();
    assert_loads_again(&fitted.policy, "fixtures, init_d = 6.25");
}

#[test]
fn lwpr_policies_over_the_tune_grid_load_again() {
    let demos = common::plunge_demos(&[760, 760, 760]);
    for epochs in [5, 10, 20] {
        for cutoff in [0.0, 0.001] {
            for init_d in LWPR_INIT_D_GRID {
                let policy = lwpr(epochs, cutoff, init_d).check().unwrap().fit_aligned(&demos);
                let what = format!("epochs {epochs}, cutoff {cutoff}, init_d {init_d}");
                assert_loads_again(&policy.unwrap(), &what);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn lwpr_policies_over_random_parameters_load_again(
        epochs in 1usize..=20,
        cutoff in prop_oneof![Just(0.0), 0.0..0.05f64],
        log_init_d in -2.0..3.0f64,
        seed in 0u64..1000,
    ) {
        let init_d = 10f64.powf(log_init_d);
        let demos = common::rich_demos(3, 300, seed, |i, s| (3.0 * s[0]).sin() + i as f64 * s[3] * s[4]);
        let policy = lwpr(epochs, cutoff, init_d).check().unwrap().fit_aligned(&demos).unwrap();
        assert_loads_again(&policy, &format!("epochs {epochs}, cutoff {cutoff}, init_d {init_d}"));
    }
}

/// The paths (map keys and array indices, dotted) of every float in `v`.
fn float_paths(v: &ciborium::Value, path: &str, out: &mut Vec<String>) {
    use ciborium::Value;
    match v {
        Value::Float(_) => out.push(path.to_string()),
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                float_paths(v, &format!("{path}.{i}"), out);
            }
        }
        Value::Map(m) => {
            for (k, v) in m {
                let key = k.as_text().map_or_else(|| format!("{k:?}"), str::to_string);
                float_paths(v, &format!("{path}.{key}"), out);
            }
        }
        Value::Tag(_, v) => float_paths(v, path, out),
        _ => {}
    }
}

/// Sets the float at `path` (as [`float_paths`] spells it) to `value`; returns the old one.
fn set_float(v: &mut ciborium::Value, path: &[&str], value: f64) -> f64 {
    use ciborium::Value;
    match (v, path) {
        (Value::Float(f), []) => std::mem::replace(f, value),
        (Value::Array(a), [i, rest @ ..]) => {
            set_float(&mut a[i.parse::<usize>().unwrap()], rest, value)
        }
        (Value::Map(m), [key, rest @ ..]) => {
            let (_, v) = m
                .iter_mut()
                .find(|(k, _)| k.as_text().map_or_else(|| format!("{k:?}"), str::to_string) == *key)
                .unwrap();
            set_float(v, rest, value)
        }
        (Value::Tag(_, v), path) => set_float(v, path, value),
        (other, path) => panic!("no float at {path:?} in {other:?}"),
    }
}

/// Every number of a policy of every method made NaN, +∞ and −∞ in turn: the policy is
/// refused, except where infinity means something (a distance threshold of +∞ turns the
/// far check off). The numbers are reached through a self-describing copy of the policy
/// (CBOR keeps NaN and infinities), deserialized as a model file's payload is.
#[test]
fn a_non_finite_number_anywhere_in_a_policy_is_refused() {
    let demos =
        common::rich_demos(3, 60, 11, |i, s| (s[0] * 2.0).sin() + 0.5 * s[1] + i as f64 * s[4]);
    for method in Method::ALL {
        let params = match method {
            // Wide fields, one epoch: a few receptive fields, each with every kind of number.
            Method::Lwpr => lwpr(1, 0.001, 0.05),
            _ => PolicyParams::new(method),
        };
        let policy = params.check().unwrap().fit_aligned(&demos).unwrap();
        let mut value = ciborium::Value::serialized(&policy).unwrap();
        let mut paths = Vec::new();
        float_paths(&value, "", &mut paths);
        assert!(paths.len() > 10, "{method}: {} numbers", paths.len());
        let mut accepted = Vec::new();
        for path in &paths {
            let parts: Vec<&str> = path.split('.').skip(1).collect();
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let original = set_float(&mut value, &parts, bad);
                if value.deserialized::<TaskPolicy>().is_ok() {
                    accepted.push(format!("{path} = {bad}"));
                }
                set_float(&mut value, &parts, original);
            }
        }
        let allowed = [".limits.distance_threshold = inf".to_string()];
        accepted.retain(|a| !allowed.contains(a));
        assert!(accepted.is_empty(), "{method}: accepted {accepted:#?}");
    }
}

/// A refusal of a model file names the part and the reason, not only "does not decode".
#[test]
fn a_refused_payload_names_the_part_and_the_reason() {
    let demos = common::rich_demos(3, 90, 11, |i, s| s[0] + i as f64 * s[4]);
    let policy = PolicyParams::new(Method::Lr).check().unwrap().fit_aligned(&demos).unwrap();
    let mut bytes = policy.to_bytes();
    // The last eight bytes of an LR policy's payload are a float of its last part;
    // NaN there is refused by that part's check. The checksum is made valid again.
    let n = bytes.len();
    bytes[n - 8..].copy_from_slice(&f64::NAN.to_le_bytes());
    let sum = bytes[27..]
        .iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3));
    bytes[19..27].copy_from_slice(&sum.to_le_bytes());
    match TaskPolicy::from_bytes(&bytes) {
        Err(forcegen_generalize::Error::ModelFile {
            reason: ModelFileError::Inconsistent(r),
            ..
        }) => {
            assert!(r.contains("NaN") || r.contains("finite"), "{r}");
            assert!(!r.contains("Serde Deserialization Error"), "{r}");
        }
        other => panic!("not refused as inconsistent: {other:?}"),
    }
}
