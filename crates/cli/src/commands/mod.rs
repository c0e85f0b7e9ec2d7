//! One module per subcommand: its clap `Args` and a `run` that does the work.

pub mod align;
pub mod dtw;
pub mod fit;
pub mod plant;
pub mod predict;
pub mod regress;
pub mod regress_lwpr;
pub mod relevance;
pub mod score;

/// What a subcommand returns; the message is printed on one line to stderr.
pub type CmdResult = Result<(), Box<dyn std::error::Error + Send + Sync>>;

/// Writes `text` to `out` atomically, or to stdout when `out` is `None`.
pub fn emit(out: Option<&std::path::Path>, text: &str) -> CmdResult {
    match out {
        Some(path) => motion::write_atomic(path, text.as_bytes())?,
        None => {
            use std::io::Write;
            std::io::stdout().write_all(text.as_bytes())?;
        }
    }
    Ok(())
}

/// An error message with "demonstration k" (counted from 1, as the library's messages
/// count) replaced by the k-th file's path, so the user sees which file is meant.
pub fn name_files(message: &str, paths: &[std::path::PathBuf]) -> String {
    let mut msg = message.to_string();
    // From the last so that "demonstration 12" is not read as "demonstration 1".
    for (k, p) in paths.iter().enumerate().rev() {
        msg = msg.replace(&format!("demonstration {}", k + 1), &p.display().to_string());
    }
    msg
}

/// Reads demonstration CSVs, velocities and accelerations per `derivatives`.
pub fn read_demonstrations(
    paths: &[std::path::PathBuf],
    derivatives: motion::DerivativeMode,
) -> Result<Vec<motion::Demonstration>, motion::Error> {
    let read = motion::ReadOptions { derivatives, ..Default::default() };
    paths.iter().map(|p| motion::read_demonstration(p, &read)).collect()
}
