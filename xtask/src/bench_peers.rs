//! `cargo xtask bench-peers`: our DTW and LWPR beside their reference implementations on
//! the same arrays, in one run, rounds interleaved (ours, then the peer), medians printed.
//!
//! - DTW: dtaidistance (PyPI) in a virtual environment under `--venv` (created and
//!   installed with `python3 -m venv` and `pip install dtaidistance==…` when missing); the
//!   arrays are the DTW bench's (`crates/align/benches/dtw.rs`), written to raw f64 files.
//! - LWPR: the rows of the LWPR bench (`crates/regress/benches/lwpr.rs`) in presentation
//!   order (20 shuffled epochs) are written to text files; `--lwpr-peer PROGRAM` runs
//!   `PROGRAM FILE DIM 1` each round, which must train a fresh model on the file's rows and
//!   print a line containing `median <seconds> s`. Without it only our side is timed.
//! - Policy step: `TaskPolicy::step` of GWDL, DLWR and LR fitted on the three fixtures
//!   (aligned onto the third) along the criterion bench's trajectory (`step/fixtures` in
//!   `crates/generalize/benches/generalize.rs`: the third demonstration's normal motion
//!   scaled by 0.8), against the 1 ms budget of a 1 kHz loop; there is no peer library.
//! - One claims-map cell: `map::map_cell` of the near-newtonian preset, set 1 (its
//!   demonstrations, alignment, every Table 1 row's fit, profiles, executions with ideal
//!   sensors, and the claims), the criterion bench `one map cell` in
//!   `crates/bench-suite/benches/table.rs`, against the goal of 1 s; no peer either.
//!
//! The comparisons with a peer (DTW, LWPR), single-threaded on both sides, run with this
//! process and the peers it starts pinned to one CPU, the last it may run on (CPU 0 takes
//! more of the system's interrupts; Linux; `--no-pin` leaves them to the scheduler). Unpinned on the 2-core machine, a run's LWPR rates moved with
//! the cores the two sides happened to get: the library between 0.57 and 0.97 M updates/s
//! and ours between 1.0 and 1.6 from one run to the next, where pinned runs agree to 4 %.
//! The cell uses both cores and is never pinned
//! (docs/decisions/0093-peer-comparisons-on-one-cpu.md).

use std::fs;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use align::{DtwOptions, dtw, dtw_distance};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use regress::faer::Mat;
use regress::{Dataset, Fit, FitOrder, LwprParams, ParamGuard};

/// The dtaidistance release measured against.
const DTAIDISTANCE: &str = "dtaidistance==2.5.1";

/// Arguments of `bench-peers`.
#[derive(clap::Args)]
pub struct Args {
    /// Rounds of each side (medians are printed).
    #[arg(long, default_value_t = 5)]
    pub rounds: usize,
    /// Virtual environment for dtaidistance (created when missing).
    #[arg(long, default_value = "target/peers-venv")]
    pub venv: PathBuf,
    /// Folder for the shared input files.
    #[arg(long, default_value = "target/peers-data")]
    pub data: PathBuf,
    /// Program that trains the reference LWPR library on a data file (see the module doc).
    #[arg(long)]
    pub lwpr_peer: Option<PathBuf>,
    /// Only DTW, only LWPR, only the policy step or only the claims-map cell.
    #[arg(long, value_parser = ["dtw", "lwpr", "step", "cell"])]
    pub only: Option<String>,
    /// Leave the comparisons with a peer to the scheduler instead of one CPU.
    #[arg(long)]
    pub no_pin: bool,
}

/// Runs `f` with this thread, and the processes it starts, on one CPU: the last in the
/// thread's affinity mask, restored afterwards. Where that is not possible (not Linux, or
/// the calls refused), `f` runs unpinned and the output says so.
fn on_one_cpu<T>(pin: bool, f: impl FnOnce() -> T) -> T {
    #[cfg(target_os = "linux")]
    if pin {
        use rustix::thread::{CpuSet, sched_getaffinity, sched_setaffinity};
        // Threads inherit the mask of the thread that starts them: the worker pool is
        // started first, so that the parallel work after this (the cell) keeps every CPU.
        rayon::current_num_threads();
        if let Ok(mask) = sched_getaffinity(None)
            && let Some(cpu) = (0..CpuSet::MAX_CPU).rev().find(|&c| mask.is_set(c))
        {
            let mut one = CpuSet::new();
            one.set(cpu);
            if sched_setaffinity(None, &one).is_ok() {
                println!("(both sides pinned to CPU {cpu})");
                let out = f();
                // Restoring the mask this thread had cannot fail where setting one did.
                let _ = sched_setaffinity(None, &mask);
                return out;
            }
        }
    }
    if pin {
        println!("(not pinned: this system refused a CPU affinity)");
    }
    f()
}

const N: usize = 5000;
const C: usize = 6;
const W: usize = 500;

/// The DTW bench's series: a random walk of N steps in C channels.
fn walk(rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut x = vec![0.0; C];
    (0..N)
        .flat_map(|_| {
            x.iter_mut().for_each(|v| *v += rng.random_range(-1.0..1.0));
            x.clone()
        })
        .collect()
}

const DTAI_SCRIPT: &str = r#"
import sys, time
import numpy as np
from dtaidistance import dtw_ndim
n, c = int(sys.argv[3]), int(sys.argv[4])
a = np.fromfile(sys.argv[1], dtype='<f8').reshape(n, c)
b = np.fromfile(sys.argv[2], dtype='<f8').reshape(n, c)
w = int(sys.argv[5])
cases = [
    ("full_distance", lambda: dtw_ndim.distance(a, b, use_c=True)),
    ("full_path", lambda: dtw_ndim.warping_path(a, b, use_c=True, include_distance=True)[1]),
    ("band_distance", lambda: dtw_ndim.distance(a, b, use_c=True, window=w)),
    ("band_path", lambda: dtw_ndim.warping_path(a, b, use_c=True, window=w, include_distance=True)[1]),
]
for name, f in cases:
    t = time.perf_counter(); d = f(); t = time.perf_counter() - t
    print(name, t, d)
"#;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn write_f64(path: &Path, v: &[f64]) -> std::io::Result<()> {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    fs::write(path, bytes)
}

fn python_venv(venv: &Path) -> Result<PathBuf, Box<dyn std::error::Error>> {
    let python = venv.join("bin/python");
    let ready = Command::new(&python)
        .args(["-c", "import dtaidistance.dtw_cc"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ready {
        eprintln!("creating {} with {DTAIDISTANCE}", venv.display());
        let ok = Command::new("python3").arg("-m").arg("venv").arg(venv).status()?.success()
            && Command::new(venv.join("bin/pip"))
                .args(["install", "--quiet", DTAIDISTANCE, "numpy"])
                .status()?
                .success();
        if !ok {
            return Err("could not create the virtual environment with dtaidistance".into());
        }
    }
    Ok(python)
}

fn bench_dtw(args: &Args) -> crate::TaskResult {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (a, b) = (walk(&mut rng), walk(&mut rng));
    let (fa, fb) = (args.data.join("dtw_a.f64"), args.data.join("dtw_b.f64"));
    write_f64(&fa, &a)?;
    write_f64(&fb, &b)?;
    let script = args.data.join("dtai.py");
    fs::write(&script, DTAI_SCRIPT)?;
    let python = python_venv(&args.venv)?;
    let full = DtwOptions::default();
    let banded = DtwOptions { band: Some(W), ..Default::default() };
    let names = ["full_distance", "full_path", "band_distance", "band_path"];
    let mut ours = vec![Vec::new(); 4];
    let mut peer = vec![Vec::new(); 4];
    let mut values = [[0.0; 2]; 4];
    for round in 0..args.rounds {
        let cases: [&dyn Fn() -> f64; 4] = [
            &|| dtw_distance(&a, &b, C, &full).ok().flatten().unwrap_or(f64::NAN),
            &|| dtw(&a, &b, C, &full).map_or(f64::NAN, |al| al.distance),
            &|| dtw_distance(&a, &b, C, &banded).ok().flatten().unwrap_or(f64::NAN),
            &|| dtw(&a, &b, C, &banded).map_or(f64::NAN, |al| al.distance),
        ];
        for (k, f) in cases.iter().enumerate() {
            let t = Instant::now();
            values[k][0] = black_box(f());
            ours[k].push(t.elapsed().as_secs_f64());
        }
        let out = Command::new(&python)
            .arg(&script)
            .arg(&fa)
            .arg(&fb)
            .args([N.to_string(), C.to_string(), W.to_string()])
            .output()?;
        if !out.status.success() {
            return Err(
                format!("dtaidistance failed: {}", String::from_utf8_lossy(&out.stderr)).into()
            );
        }
        for line in String::from_utf8_lossy(&out.stdout).lines() {
            let f: Vec<&str> = line.split_whitespace().collect();
            if let [name, t, d] = f[..]
                && let Some(k) = names.iter().position(|n| *n == name)
            {
                peer[k].push(t.parse()?);
                values[k][1] = d.parse()?;
            }
        }
        eprintln!("dtw round {} of {}", round + 1, args.rounds);
    }
    println!("DTW {N} × {N} × {C}, band {W}, single thread, medians of {} rounds:", args.rounds);
    println!("| case | forcegen (s) | dtaidistance C (s) | ratio | distances (ours, theirs) |");
    println!("|---|---|---|---|---|");
    for k in 0..4 {
        if peer[k].is_empty() {
            return Err(format!("dtaidistance printed no time for {}", names[k]).into());
        }
        let (o, p) = (median(&mut ours[k]), median(&mut peer[k]));
        println!(
            "| {} | {o:.4} | {p:.4} | {:.2}× | {:.6}, {:.6} |",
            names[k],
            p / o,
            values[k][0],
            values[k][1]
        );
    }
    Ok(())
}

const LWPR_N: usize = 500;
const LWPR_EPOCHS: usize = 20;

fn cross(x1: f64, x2: f64) -> f64 {
    (-10.0 * x1 * x1)
        .exp()
        .max((-50.0 * x2 * x2).exp())
        .max(1.25 * (-5.0 * (x1 * x1 + x2 * x2)).exp())
}

/// The LWPR bench's data: 500 noisy cross samples seen through `dim` (2 or 5) inputs.
fn lwpr_data(dim: usize) -> (Mat<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut x = Mat::zeros(LWPR_N, dim);
    let mut y = Vec::with_capacity(LWPR_N);
    for i in 0..LWPR_N {
        let a: f64 = rng.random_range(-1.0..1.0);
        let b: f64 = rng.random_range(-1.0..1.0);
        let row = [a, b, 0.5 * (a + b), 0.5 * (a - b), 0.8 * a - 0.2 * b];
        for j in 0..dim {
            x[(i, j)] = row[j];
        }
        let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        let noise = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        y.push(cross(a, b) + 0.1 * noise);
    }
    (x, y)
}

fn bench_lwpr(args: &Args) -> crate::TaskResult {
    let (seed, stream) = (1, 0);
    let params = LwprParams::default()
        .epochs(LWPR_EPOCHS)
        .order(FitOrder::Shuffled { seed, stream })
        .check()?;
    println!(
        "LWPR, defaults, {LWPR_EPOCHS} shuffled epochs of {LWPR_N} rows from an empty model, \
         medians of {} rounds:",
        args.rounds
    );
    println!(
        "| data set | forcegen (M updates/s) | reference (M updates/s) | ratio | fields (ours) |"
    );
    println!("|---|---|---|---|---|");
    for (name, dim) in [("cross, 2-D", 2), ("cross through 5 redundant inputs", 5)] {
        let (x, y) = lwpr_data(dim);
        // The presentation order of a fit: one ChaCha8 generator, a fresh shuffle per epoch.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        let mut rows: Vec<usize> = (0..LWPR_N).collect();
        let mut text = String::new();
        for _ in 0..LWPR_EPOCHS {
            for (k, r) in rows.iter_mut().enumerate() {
                *r = k;
            }
            rows.shuffle(&mut rng);
            for &i in &rows {
                for j in 0..dim {
                    text.push_str(&format!("{:e} ", x[(i, j)]));
                }
                text.push_str(&format!("{:e}\n", y[i]));
            }
        }
        let file = args.data.join(format!("lwpr_cross{dim}d.txt"));
        fs::write(&file, text)?;
        let data = Dataset::new(x.as_ref(), &y)?;
        let updates = (LWPR_N * LWPR_EPOCHS) as f64;
        let (mut ours, mut peer) = (Vec::new(), Vec::new());
        let mut fields = 0;
        for _ in 0..args.rounds {
            let t = Instant::now();
            let model = black_box(params.fit(&data)?);
            ours.push(t.elapsed().as_secs_f64());
            fields = model.n_receptive_fields();
            if let Some(prog) = &args.lwpr_peer {
                let out = Command::new(prog).arg(&file).arg(dim.to_string()).arg("1").output()?;
                let text = String::from_utf8_lossy(&out.stdout).to_string();
                let secs = text
                    .split_whitespace()
                    .skip_while(|w| *w != "median")
                    .nth(1)
                    .and_then(|s| s.parse::<f64>().ok())
                    .ok_or_else(|| format!("{}: no `median <s>` in {text:?}", prog.display()))?;
                peer.push(secs);
            }
        }
        let o = updates / median(&mut ours) / 1e6;
        if peer.is_empty() {
            println!("| {name} | {o:.3} | (no --lwpr-peer) | | {fields} |");
        } else {
            let p = updates / median(&mut peer) / 1e6;
            println!("| {name} | {o:.3} | {p:.3} | {:.2}× | {fields} |", o / p);
        }
    }
    Ok(())
}

fn bench_step(args: &Args) -> crate::TaskResult {
    let files: Vec<_> =
        (1..=3).map(|k| crate::root().join(format!("fixtures/demo{k}.csv"))).collect();
    let raw = files
        .iter()
        .map(|f| motion::read_demonstration(f, &Default::default()))
        .collect::<Result<Vec<_>, _>>()?;
    let demos = align::align_demonstrations(&raw, align::Reference::Index(2), &Default::default())?
        .demonstrations;
    let set = generalize::TrainingSet::new(&demos, &Default::default())?;
    let (axes, t, mut x, _, _) = demos[2].trajectory().clone().into_parts();
    x[0].iter_mut().for_each(|v| *v *= 0.8);
    let d = motion::Trajectory::from_positions(axes, t, x, &Default::default())?;
    println!(
        "Policy step on the fixtures, {} steps per round, medians of {} rounds:",
        d.len(),
        args.rounds
    );
    println!("| method | µs per step (all axes) | µs per axis |");
    println!("|---|---|---|");
    for method in [generalize::Method::Gwdl, generalize::Method::Dlwr, generalize::Method::Lr] {
        let policy = generalize::PolicyParams::new(method).check()?.fit_set(&set)?;
        let na = policy.axes().len();
        let at = |k: usize| -> [Vec<f64>; 3] {
            [
                (0..na).map(|i| d.position(i)[k]).collect(),
                (0..na).map(|i| d.velocity(i)[k]).collect(),
                (0..na).map(|i| d.acceleration(i)[k]).collect(),
            ]
        };
        let states: Vec<_> = (0..d.len()).map(at).collect();
        let mut times = Vec::new();
        // One untimed round first, to warm the caches.
        for round in 0..=args.rounds {
            let mut state = policy.step_state();
            let t = Instant::now();
            for [x, v, a] in &states {
                black_box(policy.step(black_box(x), v, a, &mut state)?);
            }
            if round > 0 {
                times.push(t.elapsed().as_secs_f64() / d.len() as f64 * 1e6);
            }
        }
        let m = median(&mut times);
        println!("| {method} | {m:.3} | {:.3} |", m / na as f64);
    }
    Ok(())
}

/// Times one claims-map cell, wall clock on every core (as the map runs its cells).
fn bench_cell(args: &Args) -> crate::TaskResult {
    let config = bench_suite::SuiteConfig::new(crate::root().join("fixtures"));
    let preset = plant::PlantConfig::preset("near-newtonian")?;
    let mut times = Vec::new();
    // One untimed round first, as for the step.
    for round in 0..=args.rounds {
        let t = Instant::now();
        black_box(bench_suite::map::map_cell(&config, &preset, 1)?);
        if round > 0 {
            times.push(t.elapsed().as_secs_f64());
        }
    }
    let lo = times.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = times.iter().copied().fold(0.0, f64::max);
    let m = median(&mut times);
    println!(
        "One claims-map cell (near-newtonian, set 1), {} rounds: median {m:.2} s ({lo:.2}–{hi:.2} s), \
         goal 1 s",
        args.rounds
    );
    Ok(())
}

/// Runs the side-by-side measurements.
pub fn run(args: Args) -> crate::TaskResult {
    let root = crate::root();
    let args = Args {
        venv: root.join(&args.venv),
        data: root.join(&args.data),
        rounds: args.rounds.max(1),
        ..args
    };
    fs::create_dir_all(&args.data)?;
    let only = |what: &str| args.only.as_deref().is_none_or(|o| o == what);
    let pin = !args.no_pin;
    if only("dtw") {
        on_one_cpu(pin, || bench_dtw(&args))?;
    }
    if only("lwpr") {
        on_one_cpu(pin, || bench_lwpr(&args))?;
    }
    if only("step") {
        bench_step(&args)?;
    }
    if only("cell") {
        bench_cell(&args)?;
    }
    Ok(())
}
