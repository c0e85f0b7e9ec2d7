//! Replays the committed fuzz corpus (`fuzz/corpus/<target>/`) and the inputs of past
//! crashes (`fuzz/regressions/<target>/`) through the same entry points the cargo-fuzz
//! targets call, on stable, so CI needs no fuzzer: an input that once crashed stays a
//! test.

#[path = "../../../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod entry;

#[path = "support/fixture_slices.rs"]
mod fixture_slices;
#[path = "../../motion/examples/support/ros2_bag.rs"]
mod ros2_bag;

use std::path::{Path, PathBuf};

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// Runs every file of `corpus/<target>` and `regressions/<target>` through `f`; returns
/// how many files there were.
fn replay(target: &str, f: fn(&[u8])) -> usize {
    let mut count = 0;
    for kind in ["corpus", "regressions"] {
        let dir = fuzz_dir().join(kind).join(target);
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        let mut files: Vec<PathBuf> = entries.map(|e| e.unwrap().path()).collect();
        files.sort();
        for file in files {
            let data = std::fs::read(&file).unwrap();
            let outcome = std::panic::catch_unwind(|| f(&data));
            assert!(outcome.is_ok(), "{} panicked", file.display());
            count += 1;
        }
    }
    count
}

macro_rules! replay_test {
    ($name:ident) => {
        #[test]
        fn $name() {
            let n = replay(stringify!($name), entry::$name);
            assert!(n > 0, "no corpus committed for fuzz target `{}`", stringify!($name));
        }
    };
}

replay_test!(csv_readers);
replay_test!(policy_load);
replay_test!(regress_load);
replay_test!(dtw);
replay_test!(lwpr_update);
replay_test!(nearest);
replay_test!(fit_set);
replay_test!(bag_import);
replay_test!(savgol_resample);

/// Inputs the `regress_load` fuzzer found that made a loaded `LwprModel` panic when it
/// predicted, before its payload (`d`, `c`, … of the receptive fields) was checked on
/// deserialize: they must now be refused or answer without a panic.
#[test]
fn regress_load_lwpr_payloads() {
    let n = replay("regress_load_lwpr", entry::regress_load);
    assert!(n > 0);
}

/// Writes the seed corpus: small valid inputs of every target, among them a policy file
/// of every method fitted by the command line on `fixtures/` and a postcard file of
/// every regress model. Run with `cargo test -p forcegen-cli --test fuzz_corpus --
/// --ignored make_seed_corpus`; the fuzzers grow the corpus from there.
#[test]
#[ignore = "writes fuzz/corpus; run by hand when the formats change"]
fn make_seed_corpus() {
    use regress::faer::Mat;
    let corpus = fuzz_dir().join("corpus");
    let write = |target: &str, name: &str, bytes: &[u8]| {
        let dir = corpus.join(target);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(name), bytes).unwrap();
    };
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    // CSV: the first 120 rows of a fixture, as a demonstration and as a trajectory.
    let demo = std::fs::read_to_string(fixtures.join("demo1.csv")).unwrap();
    let head: String = demo.lines().take(121).map(|l| format!("{l}\n")).collect();
    write("csv_readers", "seed-demo", head.as_bytes());
    let traj: String =
        head.lines().map(|l| l.split(',').take(5).collect::<Vec<_>>().join(",") + "\n").collect();
    write("csv_readers", "seed-trajectory", traj.as_bytes());
    // Policies: one file per method, fitted by the command line on 400 rows from the
    // middle of each fixture (small files keep the fuzzer fast).
    let tmp = tempfile::tempdir().unwrap();
    let slices = fixture_slices::fixture_slices(tmp.path());
    for method in ["gwdl", "dlwr", "lwr", "lwpr", "lr"] {
        let out = tmp.path().join(format!("{method}.fgp"));
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_forcegen"))
            .args(["fit", "--method", method, "--out"])
            .arg(&out)
            .args(&slices)
            .output()
            .unwrap();
        assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
        write("policy_load", &format!("seed-{method}"), &std::fs::read(&out).unwrap());
    }
    // Regress models on a small smooth problem.
    let x = Mat::from_fn(60, 2, |i, j| if j == 0 { i as f64 * 0.1 } else { (i % 7) as f64 });
    let y: Vec<f64> = (0..60).map(|i| (i as f64 * 0.1).sin() + 0.1 * (i % 7) as f64).collect();
    use regress::Fit;
    let data = regress::Dataset::new(x.as_ref(), &y).unwrap();
    let lr = regress::LrParams::default().fit(&data).unwrap();
    let lwr = regress::LwrParams::default().fields(5).fit(&data);
    let lwpr =
        regress::LwprParams::default().epochs(2).order(regress::FitOrder::File).fit(&data).unwrap();
    let tagged = |tag: u8, body: Vec<u8>| [vec![tag], body].concat();
    write("regress_load", "seed-lr", &tagged(0, postcard::to_allocvec(&lr).unwrap()));
    write("regress_load", "seed-lwr", &tagged(1, postcard::to_allocvec(&lwr.unwrap()).unwrap()));
    write("regress_load", "seed-lwpr", &tagged(2, postcard::to_allocvec(&lwpr).unwrap()));
    // Bags: 60 ms of the example bags' signals (wrench at 1 kHz, pose and twist at
    // 250 Hz, stamps jittered by up to 0.2 ms), one per chunk compression; and one
    // message of each type alone, for the decoder.
    for (name, compress) in [
        ("none", ros2_bag::Compress::None),
        ("zstd", ros2_bag::Compress::Zstd),
        ("lz4", ros2_bag::Compress::Lz4),
    ] {
        let topics = ros2_bag::demo_topics(1.0, 0.06, 1000.0, 250.0, 200_000, true);
        write("bag_import", &format!("seed-{name}"), &ros2_bag::mcap_bytes(&topics, compress));
    }
    let t0 = ros2_bag::EPOCH_NS;
    write("bag_import", "seed-wrench", &ros2_bag::wrench(t0, [1.0, -2.0, 3.5]));
    write("bag_import", "seed-pose", &ros2_bag::pose(t0, [0.1, 0.2, 0.3]));
    write("bag_import", "seed-twist", &ros2_bag::twist(t0, [0.01, 0.0, -0.02]));
    // Byte-driven targets: a few structured starts.
    let ramp: Vec<u8> = (0..=255u8).collect();
    write("dtw", "seed-ramp", &ramp);
    write("lwpr_update", "seed-ramp", &ramp);
    write("nearest", "seed-ramp", &ramp);
    write(
        "fit_set",
        "seed-keys",
        b"\x00fields=30\nbandwidth=1.0\nridge=1e-6\nnearest=standardized\ncoupling=x,v\n\
          clamp=100\ndistance_threshold=3\nmethod=lwr\nderivatives=logged\n",
    );
}
