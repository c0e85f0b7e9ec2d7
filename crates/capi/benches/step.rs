//! One control-loop step of the fixtures' GWDL policy, both axes per call, from Rust
//! (`TaskPolicy::step`) and through the C ABI (`fg_policy_step`), side by side in one
//! criterion group (`capi_step/fixtures`): the goal is the C figure within 50 ns of
//! Rust's.
//!
//! The policy is fitted as `forcegen fit --method gwdl fixtures/demo{1,2,3}.csv` fits it
//! (recomputed derivatives, full DTW onto the medoid, the default options), saved with
//! `TaskPolicy::save`, and loaded twice: by `TaskPolicy::load` for the Rust path and by
//! `fg_policy_load` for the C path. Both step along the states `forcegen predict` reads
//! from `fixtures/demo2.csv` (7200 of them), one pass along them per criterion iteration
//! from a reset step state, so both do the same searches (and give the same forces, checked
//! first). Per call is the time of a pass divided by 7200 (the throughput criterion
//! prints). With `FORCEGEN_PAIRED_PASSES=N` in the environment the bench then times N
//! rounds of a Rust pass and a C pass back to back and prints the median difference, a
//! figure the host's drifting load moves far less than two separate criterion measurements.
//!
//! The crate builds only a cdylib and a staticlib, which a bench cannot link as a Rust
//! dependency (and linking `libforcegen.a` into a Rust binary would bring a second copy
//! of std). So the bench compiles the library's own source, `src/lib.rs`, as a module,
//! with the same profile as the built library: the same code, not a copy. So that the
//! compiler cannot inline the entry point into the loop, which a C caller of
//! `libforcegen` never gets, `fg_policy_step` is called through a function pointer hidden
//! by `black_box`, as a call into a shared library goes through its PLT. The C++ example
//! (`examples/control_loop.cpp`) measures the built library itself.
#![allow(missing_docs)]

// The bench uses a few of the entry points; the rest of the library (the status bits,
// the axis names, ...) is unused here, and `cargo bench` compiles the library's unit-test
// module (`cfg(test)`) without the test harness that would use its imports.
#[allow(dead_code, unused_imports)]
#[path = "../src/lib.rs"]
mod capi;

use std::ffi::{CString, c_char, c_int};
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use generalize::{Method, PolicyParams, StepState, TaskPolicy};
use motion::ReadOptions;

/// `fg_policy_step`'s signature.
type StepFn = unsafe extern "C" fn(
    *const capi::fg_policy,
    *mut capi::fg_step_state,
    *const f64,
    *const f64,
    *const f64,
    *mut f64,
    *mut u32,
    *mut c_char,
    usize,
) -> c_int;

/// The states of every step, one row of `na` values per step for each of x, v, a.
struct States {
    na: usize,
    rows: usize,
    x: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

impl States {
    fn row(&self, k: usize) -> [&[f64]; 3] {
        let r = k * self.na..(k + 1) * self.na;
        [&self.x[r.clone()], &self.v[r.clone()], &self.a[r]]
    }
}

/// The fixtures' GWDL policy, as `forcegen fit --method gwdl` fits it, and the states
/// `forcegen predict` steps it on along `fixtures/demo2.csv`.
fn fit() -> (TaskPolicy, States) {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let demos: Vec<_> = (1..=3)
        .map(|k| {
            let path = fixtures.join(format!("demo{k}.csv"));
            motion::read_demonstration(&path, &ReadOptions::default())
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        })
        .collect();
    let policy = PolicyParams::new(Method::Gwdl).check().unwrap().fit(&demos).unwrap().policy;
    let opts = ReadOptions { derivatives: policy.derivatives(), ..ReadOptions::default() };
    let d = motion::read_trajectory(&fixtures.join("demo2.csv"), &opts).unwrap();
    let na = policy.axes().len();
    let rows = d.len();
    let d = &d;
    let flat = |channel: fn(&motion::Trajectory, usize) -> &[f64]| -> Vec<f64> {
        (0..rows).flat_map(|k| (0..na).map(move |i| channel(d, i)[k])).collect()
    };
    let states = States {
        na,
        rows,
        x: flat(motion::Trajectory::position),
        v: flat(motion::Trajectory::velocity),
        a: flat(motion::Trajectory::acceleration),
    };
    (policy, states)
}

/// Loads `path` through the C ABI.
fn load_c(path: &Path) -> *mut capi::fg_policy {
    let c_path = CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    let mut p = std::ptr::null_mut();
    let mut err = [0 as c_char; 256];
    // SAFETY: a NUL-terminated path, a pointer valid for one write, a 256-byte buffer.
    let code = unsafe { capi::fg_policy_load(c_path.as_ptr(), &mut p, err.as_mut_ptr(), 256) };
    assert_eq!(code, capi::FG_OK, "fg_policy_load: code {code}");
    p
}

/// The C side: a policy and step state loaded through the C ABI, the caller's arrays, and
/// `fg_policy_step` behind a function pointer the compiler cannot see through.
struct CLoop {
    p: *mut capi::fg_policy,
    s: *mut capi::fg_step_state,
    step: StepFn,
    force: [f64; 2],
    status: [u32; 2],
    err: [c_char; 256],
}

impl CLoop {
    /// One step; the return code.
    fn step(&mut self, [x, v, a]: [&[f64]; 3]) -> c_int {
        // SAFETY: a live policy and step state (freed only by `drop`), used by this thread
        // only; x, v, a hold the policy's 2 axes, force and status room for 2 values, err
        // its length.
        unsafe {
            (self.step)(
                self.p,
                self.s,
                x.as_ptr(),
                v.as_ptr(),
                a.as_ptr(),
                self.force.as_mut_ptr(),
                self.status.as_mut_ptr(),
                self.err.as_mut_ptr(),
                self.err.len(),
            )
        }
    }

    /// One pass along the states from a reset step state.
    fn pass(&mut self, states: &States) {
        // SAFETY: a live step state, used by this thread only.
        unsafe { capi::fg_step_state_reset(self.s) };
        for k in 0..states.rows {
            let [x, v, a] = states.row(k);
            let code = self.step([black_box(x), black_box(v), black_box(a)]);
            black_box((code, &self.force, &self.status));
        }
    }
}

impl Drop for CLoop {
    fn drop(&mut self) {
        // SAFETY: the state and policy of this loop, freed once, used no more.
        unsafe {
            capi::fg_step_state_free(self.s);
            capi::fg_policy_free(self.p);
        }
    }
}

/// One pass along the states from a reset step state, from Rust.
fn rust_pass(policy: &TaskPolicy, state: &mut StepState, states: &States) {
    state.reset();
    for k in 0..states.rows {
        let [x, v, a] = states.row(k);
        let out = policy.step(black_box(x), black_box(v), black_box(a), state);
        black_box(out.unwrap());
    }
}

/// With `FORCEGEN_PAIRED_PASSES=N`, after the criterion group: N rounds of one Rust pass
/// and one C pass back to back (the order alternating), each timed, and the median of the
/// per-round differences. Both passes of a round share the host's load of that moment,
/// which on a busy host drifts more between two criterion measurements than the C ABI
/// costs.
fn paired(policy: &TaskPolicy, c_loop: &mut CLoop, states: &States, rounds: usize) {
    let mut state = policy.step_state();
    let per_call = |t: Instant| t.elapsed().as_nanos() as f64 / states.rows as f64;
    let (mut rust, mut c, mut diff) = (vec![], vec![], vec![]);
    for round in 0..rounds {
        let mut time_rust = || {
            let t = Instant::now();
            rust_pass(policy, &mut state, states);
            per_call(t)
        };
        let mut time_c = || {
            let t = Instant::now();
            c_loop.pass(states);
            per_call(t)
        };
        let (r, cc) = if round % 2 == 0 {
            let r = time_rust();
            (r, time_c())
        } else {
            let cc = time_c();
            (time_rust(), cc)
        };
        rust.push(r);
        c.push(cc);
        diff.push(cc - r);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    println!(
        "capi_step/fixtures paired, {rounds} rounds: per call, Rust median {:.1} ns, C median \
         {:.1} ns, median of (C - Rust) {:.1} ns",
        median(&mut rust),
        median(&mut c),
        median(&mut diff)
    );
}

fn benches(c: &mut Criterion) {
    let (fitted, states) = fit();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("gwdl.fgp");
    fitted.save(&path).unwrap();
    let policy = TaskPolicy::load(&path).unwrap();
    let p = load_c(&path);
    assert_eq!(states.na, 2, "the fixtures have two axes");
    // SAFETY: a live policy.
    assert_eq!(unsafe { capi::fg_policy_axes(p) }, states.na);
    // SAFETY: a live policy.
    let s = unsafe { capi::fg_step_state_new(p) };
    assert!(!s.is_null());
    let mut c_loop = CLoop {
        p,
        s,
        step: black_box(capi::fg_policy_step),
        force: [0.0; 2],
        status: [0; 2],
        err: [0; 256],
    };

    // Both paths give the same forces and status along the whole trajectory: the same work.
    let mut state = policy.step_state();
    for k in 0..states.rows {
        let [x, v, a] = states.row(k);
        let out = policy.step(x, v, a, &mut state).unwrap();
        assert_eq!(c_loop.step([x, v, a]), capi::FG_OK, "step {k}");
        for (i, o) in out.iter().enumerate() {
            assert_eq!(o.force.to_bits(), c_loop.force[i].to_bits(), "step {k}, axis {i}");
            assert_eq!(u32::from(o.status.bits()), c_loop.status[i], "step {k}, axis {i}");
        }
    }

    // One iteration is one pass along the whole trajectory, from a reset state: every
    // sample then holds the same mix of steps (a per-step iteration would let each sample
    // cover another stretch of the trajectory, with other search lengths). The time per
    // call is the time per iteration divided by the number of states (the throughput).
    let mut g = c.benchmark_group("capi_step/fixtures");
    g.throughput(Throughput::Elements(states.rows as u64));
    g.sampling_mode(SamplingMode::Flat);
    g.sample_size(50);
    g.measurement_time(Duration::from_secs(10));
    g.bench_function("rust", |b| b.iter(|| rust_pass(&policy, &mut state, &states)));
    g.bench_function("c", |b| b.iter(|| c_loop.pass(&states)));
    g.finish();

    let rounds = std::env::var("FORCEGEN_PAIRED_PASSES").ok().and_then(|n| n.parse().ok());
    if let Some(rounds) = rounds {
        paired(&policy, &mut c_loop, &states, rounds);
    }
}

criterion_group!(benches_group, benches);
criterion_main!(benches_group);
