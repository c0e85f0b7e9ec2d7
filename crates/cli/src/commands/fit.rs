//! `forcegen fit`: learn a task policy from demonstrations and save it as a model file.

use std::path::PathBuf;

use super::CmdResult;

/// Arguments of `forcegen fit`.
///
/// Reads each demonstration CSV (`t, x_<axis>…, v_<axis>…, [a_<axis>…,] f_<axis>…`),
/// computes velocities and accelerations on its own time base (Savitzky–Golay, 0.051 s,
/// order 3) unless `--derivatives logged`, aligns the demonstrations onto the
/// reference's timeline with multidimensional DTW (unless `--aligned`), fits one policy
/// per axis on the Eq. 14 inputs and writes the model file.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    recipe: super::recipe_args::RecipeArgs,
    /// The model file to write (replaced atomically).
    #[arg(long, value_name = "policy.fgp")]
    out: PathBuf,
    /// The demonstrations (at least two).
    #[arg(value_name = "demo.csv", required = true, num_args = 2..)]
    demos: Vec<PathBuf>,
}

/// What to do about input `column` of `axis`'s policy being constant over every
/// demonstration: its name, and when it is a channel of an axis that never moves (a planar
/// task logged with a third axis), the `--axes` that leaves that axis out.
fn constant_input_hint(
    demos: &[motion::Demonstration],
    training: &generalize::TrainingParams,
    axis: &str,
    column: usize,
    value: f64,
    read: &super::read_args::ReadArgs,
) -> String {
    let Some(first) = demos.first() else { return String::new() };
    let Ok(layout) = generalize::InputLayout::new(first.axes(), &training.coupling) else {
        return String::new();
    };
    let Some(i) = layout.axes().iter().position(|a| a == axis) else { return String::new() };
    let (Some(name), Some(slot)) =
        (layout.input_names(i).get(column).cloned(), layout.slots(i).get(column).copied())
    else {
        return String::new();
    };
    let still = &layout.axes()[slot.axis];
    let moving = |k: usize| {
        demos.iter().any(|d| {
            let x = d.trajectory().position(k);
            x.iter().any(|v| *v != x[0])
        })
    };
    let mut text = format!(
        " (input {} of axis `{axis}` is `{name}`, {value} in every demonstration",
        column + 1
    );
    if !moving(slot.axis) {
        let keep: Vec<&str> =
            layout.axes().iter().filter(|a| *a != still).map(String::as_str).collect();
        text.push_str(&format!(
            "; axis `{still}` does not move in any demonstration: leave it out with --axes {}{}",
            keep.join(","),
            if read.axes.is_some() { " (in place of the --axes given)" } else { "" }
        ));
    }
    text.push(')');
    text
}

/// Runs `forcegen fit`.
pub fn run(args: Args) -> CmdResult {
    super::refuse_overwriting_inputs("--out", &args.out, args.demos.iter().map(PathBuf::as_path))?;
    let recipe = &args.recipe;
    let params = recipe.params(args.demos.len())?;
    let demos = recipe.read(&args.demos)?;
    let fitted = generalize::fit_policy(&params, &demos, recipe.screening(), |w| {
        recipe.warn(w, &args.demos)
    })
    .map(|f| f.policy);
    let constant_hint = |e: &generalize::Error| -> String {
        let generalize::Error::Regress {
            axis,
            source: regress::Error::ConstantColumn { column, value, .. },
            ..
        } = e
        else {
            return String::new();
        };
        constant_input_hint(&demos, params.training(), axis, *column, *value, &recipe.read)
    };
    let policy = fitted.map_err(|e| {
        if let Some(refusal) = recipe.refusal(&e) {
            return refusal;
        }
        let constant = constant_hint(&e);
        let hint = match e {
            generalize::Error::UnequalLengths { .. } if recipe.aligned => {
                "; without --aligned, fit aligns them"
            }
            _ => constant.as_str(),
        };
        // Errors that compare a demonstration with the first one name both files.
        let first = match e {
            generalize::Error::UnequalLengths { .. }
            | generalize::Error::AxesMismatch { .. }
            | generalize::Error::DtMismatch { index: Some(_), .. } => args.demos.first(),
            _ => None,
        };
        let first =
            first.map_or(String::new(), |p| format!(" (demonstration 1 is {})", p.display()));
        match e.demonstration().and_then(|k| args.demos.get(k)) {
            Some(path) => format!("{}: {e}{hint}{first}", path.display()),
            None => format!("{e}{hint}{first}"),
        }
    })?;
    policy.save(&args.out)?;
    // `save` decoded the bytes before writing them; reading the file back checks what
    // reached the disk. A device or FIFO cannot be read back.
    if std::fs::metadata(&args.out).is_ok_and(|m| m.is_file()) {
        let loaded = generalize::TaskPolicy::load(&args.out)?;
        if loaded.to_bytes() != policy.to_bytes() {
            return Err(format!(
                "{}: the saved policy reads back different from the one fitted",
                args.out.display()
            )
            .into());
        }
    }
    let (k, n) = policy.training_size();
    super::print_stdout(&format!(
        "{}: {} on axes [{}], {k} demonstrations × {n} aligned points, Δt = {} s, derivatives {}\n",
        args.out.display(),
        policy.method(),
        policy.axes().join(", "),
        policy.dt(),
        policy.derivatives()
    ))
}
