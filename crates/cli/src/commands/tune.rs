//! `forcegen tune`: a method's hyperparameters by leave-one-demonstration-out validation.

use std::path::PathBuf;

use generalize::{Method, MethodParams, OptionKey, TuneGrid};
use serde::{Deserialize, Serialize};

use super::CmdResult;

/// Arguments of `forcegen tune`.
///
/// Holds each demonstration out in turn, fits the method on the others (aligned by DTW
/// onto `--reference`; a held-out reference becomes the medoid of the rest) for every
/// candidate of the grid, and scores the force predicted along the held-out
/// demonstration's motion against its recorded force (RMSE per axis). Prints every
/// candidate's scores, the chosen options (lowest mean RMSE over folds and axes) and the
/// `forcegen fit` options that use them. With K demonstrations every fit sees K − 1.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    recipe: super::recipe_args::RecipeArgs,
    /// A grid in place of the documented one, `key=v1,v2,…` (repeatable; `--help` lists
    /// each method's keys).
    #[arg(long = "grid", value_name = "key=v1,v2,…", long_help = grid_help())]
    grid: Vec<String>,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Write the chosen options as a JSON file that `forcegen fit --options` reads.
    #[arg(long, value_name = "opts.json")]
    write_options: Option<PathBuf>,
    /// The demonstrations (at least three: each fit needs two).
    #[arg(value_name = "demo.csv", required = true, num_args = 3..)]
    demos: Vec<PathBuf>,
}

/// The file `--write-options` writes and `forcegen fit --options` reads.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptionsFile {
    /// The method the options belong to (`lwr`, …).
    pub method: String,
    /// `key=value` pairs, applied as `--set` in order.
    pub set: Vec<(String, String)>,
}

/// The long help of `--grid`: each method's keys, as `tune` varies them.
fn grid_help() -> String {
    let mut out =
        String::from("A grid in place of the documented one, `key=v1,v2,…` (repeatable):");
    for m in Method::ALL {
        let keys: Vec<&str> = MethodParams::defaults(m).keys().iter().map(|k| k.name()).collect();
        if !keys.is_empty() {
            out.push_str(&format!("\n  {m}: {}", keys.join(", ")));
        }
    }
    out
}

/// Reads one `--grid key=v1,v2,…` for `method` into `grid`; returns the key.
fn parse_grid(grid: &mut TuneGrid, method: Method, spec: &str) -> Result<OptionKey, String> {
    let (key, values) =
        spec.split_once('=').ok_or_else(|| format!("--grid {spec}: expected key=v1,v2,…"))?;
    grid.vary(method, key.trim(), values).map_err(|e| format!("--grid {spec}: {e}"))
}

fn describe(m: &generalize::MethodParams) -> String {
    generalize::method_options(m)
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs `forcegen tune`.
pub fn run(args: Args) -> CmdResult {
    if let Some(o) = &args.write_options {
        super::refuse_overwriting_inputs(
            "--write-options",
            o,
            args.demos.iter().map(PathBuf::as_path),
        )?;
    }
    if matches!(args.recipe.method, Method::Lr | Method::Gwdl) {
        return Err(format!("{} has no hyperparameters to tune", args.recipe.method).into());
    }
    let recipe = &args.recipe;
    let params = recipe.params(args.demos.len())?;
    let mut grid = TuneGrid::default_for(args.recipe.method);
    let mut gridded = Vec::new();
    for g in &args.grid {
        gridded.push(parse_grid(&mut grid, args.recipe.method, g)?);
    }
    for (name, given) in recipe.fixed_keys()? {
        let Some(key) = OptionKey::parse(&name) else { continue };
        if gridded.contains(&key) {
            return Err(match given {
                Some(kv) => {
                    format!("--set {kv} fixes `{key}`, which --grid also varies: give one of them")
                }
                None => {
                    format!("--options sets `{key}`, which --grid also varies: give one of them")
                }
            }
            .into());
        }
        grid.fix(key);
    }
    let demos = recipe.read(&args.demos)?;
    let warnings = generalize::inspect(&demos, recipe.derivatives);
    recipe.warn(&warnings, &args.demos);
    recipe
        .screening()
        .check(args.recipe.method, demos.len(), &warnings)
        .map_err(|e| recipe.refusal(&e).unwrap_or_else(|| e.to_string()))?;
    let report = generalize::tune(&params, &demos, &grid, generalize::Limits::default()).map_err(
        |e| match e.demonstration().and_then(|k| args.demos.get(k)) {
            Some(path) => format!("{}: {e}", path.display()),
            None => e.to_string(),
        },
    )?;
    let chosen = report.chosen();
    let set = generalize::method_options(&chosen.method);
    if let Some(path) = &args.write_options {
        let file = OptionsFile { method: args.recipe.method.to_string(), set: set.clone() };
        let mut text = serde_json::to_string_pretty(&file)?;
        text.push('\n');
        motion::write_atomic(path, text.as_bytes())?;
    }
    if args.json {
        let mut s = serde_json::to_string_pretty(&report)?;
        s.push('\n');
        return super::print_stdout(&s);
    }
    let mut out = format!(
        "{}: leave-one-demonstration-out over {} demonstrations (each fit sees {}), {} candidates\n",
        args.recipe.method,
        report.demonstrations,
        report.demonstrations - 1,
        report.candidates.len()
    );
    let mut head = String::from("options");
    for a in &report.axes {
        head.push_str(&format!("\trmse_{a}"));
    }
    head.push_str("\tscore\n");
    out.push_str(&head);
    for (i, c) in report.candidates.iter().enumerate() {
        let mut line = describe(&c.method);
        if let Some(why) = &c.failure {
            line.push_str(&format!("\tnot scored: {why}\n"));
            out.push_str(&line);
            continue;
        }
        for v in &c.mean_rmse {
            line.push_str(&format!("\t{v:.4}"));
        }
        line.push_str(&format!("\t{:.4}{}\n", c.score, if i == report.best { "\t*" } else { "" }));
        out.push_str(&line);
    }
    let flags: Vec<String> = set.iter().map(|(k, v)| format!("--set {k}={v}")).collect();
    out.push_str(&format!(
        "chosen: {} (score {:.4} N)\nfit with: forcegen fit --method {} {}\n",
        describe(&chosen.method),
        chosen.score,
        args.recipe.method,
        flags.join(" ")
    ));
    super::print_stdout(&out)
}
