//! Model files: round trips, refusals, and robustness against damaged bytes.

mod common;

use forcegen_generalize::{
    Error, FORMAT_VERSION, MAGIC, Method, ModelFileError, PolicyParams, TaskPolicy,
};
use motion::Trajectory;
use proptest::prelude::*;

fn force(axis: usize, s: &[f64]) -> f64 {
    (s[0] * 2.0).sin() + 0.5 * s[1] - s[2] * s[3] + axis as f64 * s[4]
}

fn policy(method: Method) -> TaskPolicy {
    let demos = common::rich_demos(3, 90, 11, force);
    PolicyParams::new(method).check().unwrap().fit_aligned(&demos).unwrap()
}

fn reason(e: Error) -> ModelFileError {
    match e {
        Error::ModelFile { reason, .. } => reason,
        other => panic!("not a model-file error: {other}"),
    }
}

#[test]
fn save_load_predicts_bit_identically_for_every_method() {
    let dir = tempfile::tempdir().unwrap();
    let desired = common::rich_demos(1, 90, 12, force).remove(0).trajectory().clone();
    for method in Method::ALL {
        let p = policy(method);
        let path = dir.path().join(format!("{method}.fgp"));
        p.save(&path).unwrap();
        let q = TaskPolicy::load(&path).unwrap();
        assert_eq!(q.method(), method);
        assert_eq!(q.axes(), p.axes());
        assert_eq!(q.dt(), p.dt());
        assert_eq!(q.training_ranges(), p.training_ranges());
        let (a, b) = (p.force_profile(&desired).unwrap(), q.force_profile(&desired).unwrap());
        for (fa, fb) in a.force.iter().flatten().zip(b.force.iter().flatten()) {
            assert_eq!(fa.to_bits(), fb.to_bits(), "{method}");
        }
        assert_eq!(a, b);
        assert_eq!(q.to_bytes(), p.to_bytes());
    }
}

#[test]
fn desired_trajectory_without_an_axis_is_refused() {
    let p = policy(Method::Dlwr);
    let d = common::rich_demos(1, 90, 13, force).remove(0);
    let (axes, t, x, v, a) = d.trajectory().clone().into_parts();
    let renamed = Trajectory::new(vec![axes[0].clone(), "q".into()], t, x, v, a).unwrap();
    let e = p.force_profile(&renamed).unwrap_err();
    assert!(e.to_string().contains("no axis `p`"), "{e}");
}

#[test]
fn truncated_other_version_and_random_files_are_clear_errors() {
    let bytes = policy(Method::Gwdl).to_bytes();
    for cut in [0, 3, 8, 20, 27, bytes.len() / 2, bytes.len() - 1] {
        let r = reason(TaskPolicy::from_bytes(&bytes[..cut]).unwrap_err());
        assert!(matches!(r, ModelFileError::Truncated { .. }), "cut {cut}: {r}");
    }
    let mut other = bytes.clone();
    other[8..10].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    let r = reason(TaskPolicy::from_bytes(&other).unwrap_err());
    assert_eq!(
        r,
        ModelFileError::UnsupportedVersion { found: FORMAT_VERSION + 1, supported: FORMAT_VERSION }
    );
    let mut flipped = bytes.clone();
    let last = flipped.len() - 5;
    flipped[last] ^= 0x40;
    assert_eq!(reason(TaskPolicy::from_bytes(&flipped).unwrap_err()), ModelFileError::Checksum);
    assert_eq!(
        reason(TaskPolicy::from_bytes(b"t,x_n,f_n\n0,1,2\n").unwrap_err()),
        ModelFileError::BadMagic
    );
    let mut tagged = bytes.clone();
    tagged[10] = 1; // says LR, payload is GWDL
    assert_eq!(reason(TaskPolicy::from_bytes(&tagged).unwrap_err()), ModelFileError::BadMethod(1));
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        reason(TaskPolicy::from_bytes(&longer).unwrap_err()),
        ModelFileError::TrailingBytes(1)
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.fgp");
    std::fs::write(&path, &bytes[..40]).unwrap();
    let e = TaskPolicy::load(&path).unwrap_err().to_string();
    assert!(e.contains("bad.fgp") && e.contains("truncated"), "{e}");
}

#[test]
fn a_failed_save_leaves_the_existing_model() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.fgp");
    let p = policy(Method::Lr);
    p.save(&path).unwrap();
    let before = std::fs::read(&path).unwrap();
    assert!(policy(Method::Gwdl).save(&dir.path().join("no/such/dir/m.fgp")).is_err());
    // A save onto a path whose temporary file cannot be created fails without touching it:
    // a name of 240 bytes is a valid file, and its temporary's longer name is not.
    let long = dir.path().join(format!("{}.fgp", "m".repeat(236)));
    std::fs::write(&long, &before).unwrap();
    let e = policy(Method::Gwdl).save(&long).unwrap_err().to_string();
    assert!(e.contains("temporary file"), "{e}");
    assert_eq!(std::fs::read(&long).unwrap(), before);
    assert_eq!(std::fs::read(&path).unwrap(), before);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        prop_assert!(TaskPolicy::from_bytes(&bytes).is_err());
    }

    #[test]
    fn random_bytes_behind_a_valid_header_never_panic(tail in proptest::collection::vec(any::<u8>(), 0..400), tag in 0u8..7) {
        let mut b = MAGIC.to_vec();
        b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        b.push(tag);
        b.extend_from_slice(&(tail.len() as u64).to_le_bytes());
        // Correct checksum, so the decoder itself meets the random payload.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &x in &tail { h ^= x as u64; h = h.wrapping_mul(0x0000_0100_0000_01b3); }
        b.extend_from_slice(&h.to_le_bytes());
        b.extend_from_slice(&tail);
        prop_assert!(TaskPolicy::from_bytes(&b).is_err());
    }
}

#[test]
fn an_axis_whose_parts_disagree_is_refused_not_evaluated() {
    // The model of a fully coupled policy (5 inputs) beside the average path of a
    // decoupled one (3 inputs): well-formed bytes, inconsistent content.
    let full = policy(Method::Dlwr);
    let demos = common::rich_demos(3, 90, 11, force);
    let mut opts = PolicyParams::new(Method::Dlwr);
    opts.set("coupling", "none").unwrap();
    let decoupled = opts.clone().check().unwrap().fit_aligned(&demos).unwrap();
    let bytes = postcard::to_allocvec(&(
        full.axis(0).unwrap().model(),
        decoupled.axis(0).unwrap().average_path(),
    ))
    .unwrap();
    // postcard reports every custom error as one generic message; what matters is that
    // decoding fails instead of evaluating a 5-input model on 3-input points.
    assert!(postcard::from_bytes::<forcegen_generalize::AxisPolicy>(&bytes).is_err());
    // The same parts, well matched, decode.
    let good = postcard::to_allocvec(full.axis(0).unwrap()).unwrap();
    assert!(postcard::from_bytes::<forcegen_generalize::AxisPolicy>(&good).is_ok());
}
