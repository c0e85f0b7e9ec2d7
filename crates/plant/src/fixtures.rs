//! The committed demonstrations under `fixtures/`: generated here so that
//! `cargo xtask fixtures` and the fixture test produce the same bytes.

use crate::demonstrator::{demo_seed, standard_demonstrations};
use crate::error::Result;
use crate::plant::{Plant, PlantParams};

/// A length in m as mm, rounded to 1 nm for display.
fn mm(v: f64) -> f64 {
    (v * 1e6).round() / 1e3
}

/// The files of `fixtures/` as (file name, contents): `demo1.csv`, `demo2.csv`,
/// `demo3.csv` (columns `t,x_n,x_p,v_n,v_p,f_n,f_p`, measured values) and `README.md`.
pub fn fixture_files() -> Result<Vec<(String, String)>> {
    let plant = Plant::new(PlantParams::default())?;
    let specs = standard_demonstrations();
    let mut files = Vec::new();
    let mut readme = String::from(
        "# Fixtures\n\n\
         The three simulated demonstrations every result of forcegen is learned from, written \
         by `cargo xtask fixtures` (checked byte for byte by `cargo xtask fixtures --check` and \
         by the test `crates/plant/tests/fixtures.rs`). The plant is specified in \
         `docs/plant.md`; all parameters are the defaults of `plant::PlantParams` and \
         `plant::DemonstratorParams`, sensors in the loop.\n\n\
         Columns: `t` (s), `x_n`, `x_p` (m, encoder, 1 µm), `v_n`, `v_p` (m/s, encoder \
         difference low-passed at 20 Hz), `f_n`, `f_p` (N, the actor force as read by the JR3). \
         Numbers use Rust's shortest round-trip formatting.\n\n\
         | file | depth d (mm) | length L (mm) | hold t₀ (s) | plunge T₁ (s) | dwell T_w (s) | \
         stroke T₂ (s) | hold T_h (s) | samples | seed |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for spec in &specs {
        let seed = demo_seed(spec.index, 0);
        let rec = plant.demonstrate(spec, seed)?;
        let name = format!("demo{}.csv", spec.index);
        readme.push_str(&format!(
            "| `{name}` | {} | {} | {} | {} | {} | {} | {} | {} | {seed} |\n",
            mm(spec.depth),
            mm(spec.length),
            spec.t_start,
            spec.t_plunge,
            spec.t_dwell,
            spec.t_stroke,
            spec.t_hold,
            rec.len(),
        ));
        files.push((name, rec.to_csv_table().to_csv_string()?));
    }
    readme.push_str(
        "\nSeeds: `ChaCha8Rng::seed_from_u64(seed)` with `set_stream(s)`; streams 0 internal \
         model, 1–2 motor noise n/p, 3–4 sensor noise n/p, 5 sensor biases. The values depend \
         on the versions of rand, rand_chacha and rand_distr pinned in `Cargo.lock`.\n",
    );
    files.push(("README.md".into(), readme));
    Ok(files)
}
