//! `cargo xtask claims-map`: Table 1 and every claim of the paper over a family of plants,
//! and the plant whose Table 1 is nearest the paper's.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use bench_suite::SuiteConfig;
use bench_suite::map::{MapConfig, SearchConfig, claims_map};
use plant::PlantConfig;

/// Arguments of `claims-map`.
#[derive(clap::Args)]
pub struct Args {
    /// Output folder for the map as JSON, Markdown and two SVG figures (nothing else is written).
    #[arg(long, default_value = "results/map")]
    pub out: PathBuf,
    /// Demonstration sets per configuration, K (set j uses seeds 20150 + 100·j + index).
    #[arg(long, default_value_t = 5)]
    pub sets: u32,
    /// Configurations: preset names, comma-separated (default: every preset of
    /// plant::PRESETS).
    #[arg(long, value_delimiter = ',')]
    pub presets: Vec<String>,
    /// A JSON file with an array of configurations (partial objects: unnamed fields are the
    /// defaults), mapped after the presets.
    #[arg(long)]
    pub configs: Option<PathBuf>,
    /// Skip the paper-nearest search.
    #[arg(long)]
    pub no_search: bool,
}

/// Runs the map and writes its outputs under `args.out` only.
pub fn run(args: Args) -> crate::TaskResult {
    let mut configurations = if args.presets.is_empty() {
        PlantConfig::presets()
    } else {
        args.presets.iter().map(|n| PlantConfig::preset(n)).collect::<Result<Vec<_>, _>>()?
    };
    if let Some(path) = &args.configs {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let more: Vec<PlantConfig> =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        configurations.extend(more);
    }
    let map = MapConfig {
        configurations,
        sets: args.sets,
        suite: SuiteConfig::new(crate::root().join("fixtures")),
        search: (!args.no_search).then(SearchConfig::default),
    };
    let (commit, rustc) = crate::reproduce::commit_and_rustc();
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ({elapsed})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_message("search, then configurations × sets");
        b
    });
    let started = Instant::now();
    let result = claims_map(&map, commit, rustc, |p| {
        if let Some(b) = &bar {
            b.set_length(p.total as u64);
            b.set_position(p.done as u64);
        } else {
            eprintln!("claims-map: {}/{}", p.done, p.total);
        }
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    std::fs::create_dir_all(&args.out)?;
    for (name, text) in [
        ("map.json", result.to_json()),
        ("map.md", result.to_markdown()),
        ("map.svg", result.map_svg()),
        ("methods.svg", result.methods_svg()),
    ] {
        motion::write_atomic(&args.out.join(name), text.as_bytes())?;
    }
    print!("{}", result.to_markdown());
    println!(
        "\nWrote {0}/map.json, {0}/map.md, {0}/map.svg and {0}/methods.svg",
        args.out.display()
    );
    eprintln!("wall time: {:.2} s", started.elapsed().as_secs_f64());
    Ok(())
}
