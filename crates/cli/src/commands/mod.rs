//! One module per subcommand: its clap `Args` and a `run` that does the work.

pub mod align;
pub mod dtw;
pub mod fit;
pub mod import;
pub mod mi;
pub mod plant;
pub mod predict;
pub mod read_args;
pub mod recipe_args;
pub mod regress;
pub mod regress_incremental;
pub mod relevance;
pub mod resample;
pub mod score;
pub mod tune;

/// What a subcommand returns; the message is printed on one line to stderr.
pub type CmdResult = Result<(), Box<dyn std::error::Error + Send + Sync>>;

/// The error of a command whose standard output was closed before everything was
/// written (`forcegen … | head`). `main` ends quietly with [`STDOUT_CLOSED_EXIT`].
#[derive(Debug)]
pub struct StdoutClosed;

impl std::fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("standard output was closed")
    }
}

impl std::error::Error for StdoutClosed {}

/// The exit code when standard output was closed early: 141 = 128 + SIGPIPE, the code a
/// shell reports for a program ended by a closed pipe, so `set -o pipefail` scripts see
/// the same status as with other Unix tools.
pub const STDOUT_CLOSED_EXIT: u8 = 141;

/// Writes `text` to standard output; a closed pipe is [`StdoutClosed`], never a panic.
pub fn print_stdout(text: &str) -> CmdResult {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(Box::new(StdoutClosed)),
        Err(e) => Err(format!("<stdout>: {e}").into()),
    }
}

/// Writes one line to standard error. A closed standard error loses the line but never
/// stops the command (there is nowhere left to report anything).
pub fn print_stderr(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// Writes `text` to `out` atomically, or to stdout when `out` is `None`.
pub fn emit(out: Option<&std::path::Path>, text: &str) -> CmdResult {
    match out {
        Some(path) => motion::write_atomic(path, text.as_bytes())?,
        None => print_stdout(text)?,
    }
    Ok(())
}

/// Writes `table` as CSV to `out` atomically, or to stdout when `out` is `None`. A
/// non-finite cell is an error naming the output, the column and the row, and nothing
/// is written.
pub fn emit_table(out: Option<&std::path::Path>, table: &motion::Table) -> CmdResult {
    match out {
        Some(path) => table.write(path)?,
        None => {
            let text = table.to_csv_string().map_err(|e| match e {
                motion::Error::NonFiniteOutput { column, row, value, .. } => {
                    motion::Error::NonFiniteOutput { file: "<stdout>".into(), column, row, value }
                }
                other => other,
            })?;
            print_stdout(&text)?;
        }
    }
    Ok(())
}

/// The file `path` names, as far as it can be known: its canonical path, and on unix its
/// (device, inode), which also identifies hard links. `None` when it does not exist.
fn identity(path: &std::path::Path) -> Option<(std::path::PathBuf, Option<(u64, u64)>)> {
    let canonical = std::fs::canonicalize(path).ok()?;
    #[cfg(unix)]
    let inode = {
        use std::os::unix::fs::MetadataExt;
        std::fs::metadata(&canonical).ok().map(|m| (m.dev(), m.ino()))
    };
    #[cfg(not(unix))]
    let inode = None;
    Some((canonical, inode))
}

/// Refuses an output that is one of the inputs, before any work is done: the same
/// path, the same file through a symbolic link, or (on unix) a hard link to it. An
/// output that does not exist yet is compared through its canonical directory, so
/// a path through `..` that ends at an input is recognized too.
pub fn refuse_overwriting_inputs<'a>(
    flag: &str,
    out: &std::path::Path,
    inputs: impl IntoIterator<Item = &'a std::path::Path>,
) -> CmdResult {
    let out_id = identity(out).or_else(|| {
        let name = out.file_name()?;
        let dir = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(".".as_ref());
        Some((std::fs::canonicalize(dir).ok()?.join(name), None))
    });
    let Some((out_path, out_inode)) = out_id else { return Ok(()) };
    for input in inputs {
        let Some((in_path, in_inode)) = identity(input) else { continue };
        let same_inode = out_inode.is_some() && out_inode == in_inode;
        if in_path == out_path || same_inode {
            return Err(format!(
                "{flag} {} is the input {}: writing it would destroy that input; choose \
                 another output file",
                out.display(),
                input.display()
            )
            .into());
        }
    }
    Ok(())
}

/// `message` prefixed with the path of the demonstration it is about (`index`, 0-based,
/// as the library's errors report it), so the user sees which file is meant.
pub fn in_file(
    message: impl std::fmt::Display,
    index: Option<usize>,
    paths: &[std::path::PathBuf],
) -> String {
    match index.and_then(|k| paths.get(k)) {
        Some(path) => format!("{}: {message}", path.display()),
        None => message.to_string(),
    }
}

/// Prints a warning for everything suspicious about `demos` (copies, a robot that never
/// moves, constant forces, mixed sample rates, outliers), each naming its file, for
/// demonstrations read with `read`: velocities and accelerations
/// are checked for outliers too when they are the file's own (`derivatives` logged), and
/// an outlier names the file's line and column (its sample and time when `--rate`
/// resampled the file, so that no line holds it). Returns every warning.
pub fn warn_suspicious_read(
    demos: &[motion::Demonstration],
    paths: &[std::path::PathBuf],
    read: &read_args::ReadArgs,
    derivatives: motion::DerivativeMode,
) -> Vec<motion::DataWarning> {
    let warnings = generalize::inspect(demos, derivatives);
    print_warnings(&warnings, paths, read);
    warnings
}

/// Prints each of `warnings` about the demonstrations read from `paths` with `read`,
/// naming its file (and an outlier's line and column), as [`warn_suspicious_read`] does.
pub fn print_warnings(
    warnings: &[motion::DataWarning],
    paths: &[std::path::PathBuf],
    read: &read_args::ReadArgs,
) {
    use motion::DataWarning;
    let name = |k: usize| {
        paths.get(k).map_or(format!("demonstration {}", k + 1), |p| p.display().to_string())
    };
    for w in warnings {
        let text = match w {
            DataWarning::Outlier {
                demonstration,
                axis,
                quantity,
                sample,
                value,
                count,
                fence,
                ..
            } if read.rate.is_none() => {
                let role = format!("{}_{axis}", quantity.role());
                let column = read
                    .columns
                    .iter()
                    .rev()
                    .find(|c| c.role == role)
                    .map_or(role.clone(), |c| c.source.clone());
                let line = paths
                    .get(*demonstration)
                    .and_then(|p| data_line(p, *sample))
                    .map_or(format!("data row {}", sample + 1), |l| format!("line {l}"));
                let more = if *count > 1 {
                    format!("; {count} values of the column lie outside")
                } else {
                    String::new()
                };
                let unit = if read.units.is_empty() { "" } else { " (in SI units)" };
                format!(
                    "{}: {line}, column `{column}`: {value:?}{unit} is an outlier: outside [{}, {}], \
                     {} times the span of the {role} channel's 0.1 %–99.9 % quantiles beyond \
                     them{more}",
                    name(*demonstration),
                    fence.0,
                    fence.1,
                    motion::OUTLIER_FENCE_SPANS,
                )
            }
            w => w.describe(name),
        };
        print_stderr(&format!("forcegen: warning: {text}"));
    }
}

/// The 1-based line of data row `row` (0-based) of the CSV at `path`, counting the lines
/// the reader skips (blank ones) and the header; `None` when the file cannot be read again
/// or is shorter.
fn data_line(path: &std::path::Path, row: usize) -> Option<u64> {
    let bytes = std::fs::read(path).ok()?;
    let text = String::from_utf8_lossy(&bytes);
    let mut records = 0usize;
    // `\r\n` splits into a line and an empty piece, skipped as a blank line is.
    for line in text.split('\n').flat_map(|l| l.split('\r')) {
        if line.split(',').all(|c| c.trim().is_empty()) {
            continue;
        }
        if records == row + 1 {
            return Some(line_number(&text, line));
        }
        records += 1;
    }
    None
}

/// The 1-based line of `piece`, a slice of `text`.
fn line_number(text: &str, piece: &str) -> u64 {
    let start = piece.as_ptr() as usize - text.as_ptr() as usize;
    let before = &text.as_bytes()[..start];
    let breaks = before
        .iter()
        .enumerate()
        .filter(|&(i, &b)| b == b'\n' || (b == b'\r' && before.get(i + 1) != Some(&b'\n')))
        .count();
    1 + breaks as u64
}

/// The resource limits of a DTW computation or an alignment, as command-line flags.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct LimitArgs {
    /// Refuse to start above this many DTW cells (the time it takes: about 2 s per 10⁹
    /// cells on one core; default 2·10¹⁰). Narrow the band first.
    #[arg(long, value_name = "N", default_value_t = ::align::DEFAULT_MAX_CELLS)]
    max_cells: u64,
    /// Refuse to start above this much warping-path memory, in MiB (one byte per band cell
    /// of every path; default 2048).
    #[arg(long, value_name = "MIB", default_value_t = ::align::DEFAULT_MAX_PATH_BYTES >> 20)]
    max_path_mib: u64,
}

impl LimitArgs {
    /// The library's limits.
    pub fn limits(&self) -> ::align::ResourceLimits {
        ::align::ResourceLimits {
            max_cells: self.max_cells,
            max_path_bytes: self.max_path_mib.saturating_mul(1 << 20),
        }
    }
}

/// An alignment error in the words of the command line: the limit names become flags.
pub fn explain_align_error(e: &::align::Error) -> String {
    match e {
        ::align::Error::TooLarge { what, needed, limit, limit_name } => {
            let (flag, value) = if *limit_name == "max_cells" {
                ("--max-cells", needed.to_string())
            } else {
                ("--max-path-mib", needed.div_ceil(1 << 20).to_string())
            };
            format!(
                "this needs {needed} {what}, above the limit of {limit}: narrow the Sakoe-Chiba \
                 band (--band W), shorten or downsample the demonstrations, or raise the limit \
                 ({flag} {value})"
            )
        }
        other => other.to_string(),
    }
}

/// A progress bar on standard error when it is a terminal; nothing otherwise (pipes and
/// logs get no control characters).
pub fn progress_bar(message: &str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(0);
    let style = indicatif::ProgressStyle::with_template(
        "{msg} [{bar:40}] {percent:>3}% of {human_len} DTW cells, eta {eta}",
    )
    .map(|s| s.progress_chars("=> "))
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_message(message.to_string());
    Some(bar)
}
