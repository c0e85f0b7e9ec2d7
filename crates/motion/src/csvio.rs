//! Demonstrations and trajectories as CSV [`Table`]s: the schema `t, x_<axis>…,
//! v_<axis>…, [a_<axis>…,] f_<axis>…` (axes are the names of the `x_` columns in header
//! order), read with [`ReadOptions`] and written with [`WriteOptions`].

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::resampling::{ResampleReport, Resampling, resample_table};
use crate::savgol::SavitzkyGolay;
use crate::schema::Schema;
use crate::table::Table;
use crate::trajectory::{Demonstration, DerivativeMode, Trajectory, check_uniform_time};

/// How a demonstration CSV is read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    /// Where velocities and accelerations come from.
    pub derivatives: DerivativeMode,
    /// The Savitzky–Golay filter for recomputed or missing derivatives.
    pub savgol: SavitzkyGolay,
    /// The axes to read, in this order (`x_<axis>`, `v_<axis>`, `a_<axis>`, `f_<axis>`
    /// for each); every other column is ignored, whatever its name. `None`: every
    /// `x_<axis>` column is an axis, which a demonstration accepts only when each of them
    /// has its `f_<axis>` column (a log with, say, `x_cmd` and no `f_cmd` is ambiguous and
    /// an error that lists the candidates).
    pub axes: Option<Vec<String>>,
    /// Columns of the file read as roles of the schema, and the units they were logged
    /// in (applied first; by default none and SI).
    pub schema: Schema,
    /// Resample onto a uniform grid before anything else (after the schema): for logs at
    /// another rate than wanted, or with jittered stamps. `None`: the file's time must be
    /// uniform.
    pub resample: Option<Resampling>,
}

impl ReadOptions {
    /// These options reading exactly `axes`.
    pub fn with_axes(mut self, axes: Vec<String>) -> Self {
        self.axes = Some(axes);
        self
    }
}

/// The axis names of a demonstration table: the `x_<axis>` columns in header order.
pub fn axes_of(table: &Table) -> Result<Vec<String>> {
    let axes: Vec<String> =
        table.headers().iter().filter_map(|h| h.strip_prefix("x_")).map(str::to_string).collect();
    if axes.is_empty() {
        return Err(Error::Csv {
            file: table.source().to_path_buf(),
            line: Some(1),
            column: None,
            message: "no position columns `x_<axis>` in the header".into(),
        });
    }
    Ok(axes)
}

fn time_of(table: &Table) -> Result<(Vec<f64>, f64)> {
    let t = table.column("t")?.to_vec();
    let dt = check_uniform_time(&t).map_err(|e| Error::Csv {
        file: table.source().to_path_buf(),
        line: match &e {
            Error::TimeNotIncreasing { index, .. } => Some(*index as u64 + 2),
            Error::NonUniformTime { index, .. } => Some(*index as u64 + 3),
            _ => None,
        },
        column: Some("t".into()),
        message: e.to_string(),
    })?;
    Ok((t, dt))
}

/// A trajectory from a table in the demonstration schema (force columns not needed).
///
/// `Recompute`: velocities and accelerations are Savitzky–Golay derivatives of the
/// positions (`v_`/`a_` columns ignored). `Logged`: `v_<axis>` is required; `a_<axis>`
/// is used when present, otherwise it is the Savitzky–Golay derivative of `v_<axis>`.
/// The schema's mappings and units, then the resampling of `opts`, apply first.
pub fn trajectory_from_table(table: &Table, opts: &ReadOptions) -> Result<Trajectory> {
    trajectory_from_table_with_report(table, opts).map(|(t, _)| t)
}

/// [`trajectory_from_table`], with what the resampling did (when `opts` resample).
pub fn trajectory_from_table_with_report(
    table: &Table,
    opts: &ReadOptions,
) -> Result<(Trajectory, Option<ResampleReport>)> {
    let (table, report) = prepare(table, opts)?;
    let traj = trajectory_of(&table, opts).map_err(|e| in_file(&table, e))?;
    Ok((traj, report))
}

/// The table in the schema's names and units, resampled when `opts` say so (borrowed
/// as it is when they change nothing).
fn prepare<'a>(
    table: &'a Table,
    opts: &ReadOptions,
) -> Result<(Cow<'a, Table>, Option<ResampleReport>)> {
    let table = if opts.schema.is_identity() {
        Cow::Borrowed(table)
    } else {
        Cow::Owned(opts.schema.apply(table)?)
    };
    match &opts.resample {
        None => Ok((table, None)),
        Some(r) => {
            if opts.derivatives == DerivativeMode::Recompute {
                check_filter_cost(&table, r, &opts.savgol)?;
            }
            resample_table(&table, r).map(|(t, rep)| (Cow::Owned(t), Some(rep)))
        }
    }
}

/// Refuses, before the grid is built, a resampling whose Savitzky–Golay derivatives
/// would exceed [`crate::MAX_FILTER_WORK`]; every other problem is left to the
/// resampling and the filter, which report it as they always have.
fn check_filter_cost(table: &Table, r: &Resampling, savgol: &SavitzkyGolay) -> Result<()> {
    let Some(t) = table.get("t") else { return Ok(()) };
    let (Some(&first), Some(&last)) = (t.first(), t.last()) else { return Ok(()) };
    let samples = ((last - first) * r.rate).floor() + 1.0;
    if !(samples.is_finite() && samples >= 1.0 && r.rate.is_finite() && r.rate > 0.0) {
        return Ok(());
    }
    match savgol.check_cost(1.0 / r.rate, samples.min(usize::MAX as f64) as usize) {
        Err(e @ Error::FilterTooCostly { .. }) => Err(in_file(table, e)),
        _ => Ok(()),
    }
}

/// An error about a table's contents, with the table's file in front when the error
/// does not already name it.
fn in_file(table: &Table, e: Error) -> Error {
    match e {
        Error::Csv { .. } | Error::Io { .. } | Error::NonFiniteOutput { .. } => e,
        other => Error::Csv {
            file: table.source().to_path_buf(),
            line: None,
            column: None,
            message: other.to_string(),
        },
    }
}

/// The axes to read: the explicit ones (each must have its `x_` column), or every
/// `x_<axis>` column; with `forces`, auto-detection must find an `f_<axis>` column for
/// every candidate, otherwise the choice is left to the caller.
fn chosen_axes(table: &Table, opts: &ReadOptions, forces: bool) -> Result<Vec<String>> {
    let csv = |message: String| Error::Csv {
        file: table.source().to_path_buf(),
        line: Some(1),
        column: None,
        message,
    };
    match &opts.axes {
        Some(axes) => {
            if axes.is_empty() {
                return Err(csv("no axes named (an empty axis list)".into()));
            }
            for (k, a) in axes.iter().enumerate() {
                if axes[..k].contains(a) {
                    return Err(csv(format!("axis `{a}` is named twice")));
                }
                if table.get(&format!("x_{a}")).is_none() {
                    return Err(csv(format!(
                        "no column `x_{a}` for the named axis `{a}` (position columns present: {})",
                        axes_of(table).map(|c| c.join(", ")).unwrap_or_else(|_| "none".into())
                    )));
                }
            }
            Ok(axes.clone())
        }
        None => {
            let axes = axes_of(table)?;
            if forces {
                let lacking: Vec<&String> =
                    axes.iter().filter(|a| table.get(&format!("f_{a}")).is_none()).collect();
                if !lacking.is_empty() && lacking.len() < axes.len() {
                    return Err(csv(format!(
                        "which columns are axes is ambiguous: the position columns name axes \
                         [{}], but [{}] have no force column ({}); name the axes explicitly \
                         (`--axes {}` on the command line, `ReadOptions::axes` in the \
                         library) and every other column is ignored",
                        axes.join(", "),
                        lacking.iter().map(|a| a.as_str()).collect::<Vec<_>>().join(", "),
                        lacking
                            .iter()
                            .map(|a| format!("f_{a} missing"))
                            .collect::<Vec<_>>()
                            .join(", "),
                        axes.iter()
                            .filter(|a| !lacking.contains(a))
                            .map(String::as_str)
                            .collect::<Vec<_>>()
                            .join(",")
                    )));
                }
            }
            Ok(axes)
        }
    }
}

fn trajectory_of(table: &Table, opts: &ReadOptions) -> Result<Trajectory> {
    trajectory_with_axes(table, opts, chosen_axes(table, opts, false)?)
}

fn trajectory_with_axes(
    table: &Table,
    opts: &ReadOptions,
    axes: Vec<String>,
) -> Result<Trajectory> {
    let (t, dt) = time_of(table)?;
    let x: Vec<Vec<f64>> = axes
        .iter()
        .map(|a| table.column(&format!("x_{a}")).map(<[f64]>::to_vec))
        .collect::<Result<_>>()?;
    match opts.derivatives {
        DerivativeMode::Recompute => Trajectory::from_positions(axes, t, x, &opts.savgol),
        DerivativeMode::Logged => {
            let v: Vec<Vec<f64>> = axes
                .iter()
                .map(|a| table.column(&format!("v_{a}")).map(<[f64]>::to_vec))
                .collect::<Result<_>>()?;
            let acc: Vec<Vec<f64>> = axes
                .iter()
                .zip(&v)
                .map(|(a, vi)| match table.get(&format!("a_{a}")) {
                    Some(col) => Ok(col.to_vec()),
                    None => opts.savgol.derivative(vi, dt, 1),
                })
                .collect::<Result<_>>()?;
            Trajectory::new(axes, t, x, v, acc)
        }
    }
}

/// A demonstration from a table in the demonstration schema (`f_<axis>` required).
/// The schema's mappings and units, then the resampling of `opts`, apply first.
pub fn demonstration_from_table(table: &Table, opts: &ReadOptions) -> Result<Demonstration> {
    demonstration_from_table_with_report(table, opts).map(|(d, _)| d)
}

/// [`demonstration_from_table`], with what the resampling did (when `opts` resample).
pub fn demonstration_from_table_with_report(
    table: &Table,
    opts: &ReadOptions,
) -> Result<(Demonstration, Option<ResampleReport>)> {
    let (table, report) = prepare(table, opts)?;
    let table: &Table = &table;
    let traj = chosen_axes(table, opts, true)
        .and_then(|axes| trajectory_with_axes(table, opts, axes))
        .map_err(|e| in_file(table, e))?;
    let f: Vec<Vec<f64>> = traj
        .axes()
        .iter()
        .map(|a| table.column(&format!("f_{a}")).map(<[f64]>::to_vec))
        .collect::<Result<_>>()?;
    Ok((Demonstration::new(traj, f).map_err(|e| in_file(table, e))?, report))
}

/// Reads a demonstration CSV file.
///
/// ```no_run
/// let demo = forcegen::motion::read_demonstration("fixtures/demo1.csv".as_ref(), &Default::default())?;
/// assert_eq!(demo.axes(), ["n", "p"]);
/// # Ok::<(), forcegen::motion::Error>(())
/// ```
pub fn read_demonstration(path: &Path, opts: &ReadOptions) -> Result<Demonstration> {
    demonstration_from_table(&Table::read(path, true)?, opts)
}

/// Reads a desired-trajectory CSV file (the demonstration schema without forces).
pub fn read_trajectory(path: &Path, opts: &ReadOptions) -> Result<Trajectory> {
    trajectory_from_table(&Table::read(path, true)?, opts)
}

/// [`read_demonstration`], with what the resampling did (when `opts` resample).
pub fn read_demonstration_with_report(
    path: &Path,
    opts: &ReadOptions,
) -> Result<(Demonstration, Option<ResampleReport>)> {
    demonstration_from_table_with_report(&Table::read(path, true)?, opts)
}

/// [`read_trajectory`], with what the resampling did (when `opts` resample).
pub fn read_trajectory_with_report(
    path: &Path,
    opts: &ReadOptions,
) -> Result<(Trajectory, Option<ResampleReport>)> {
    trajectory_from_table_with_report(&Table::read(path, true)?, opts)
}

/// Which channels [`trajectory_table`] and [`demonstration_table`] write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriteOptions {
    /// Write the `v_<axis>` columns.
    pub velocities: bool,
    /// Write the `a_<axis>` columns.
    pub accelerations: bool,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self { velocities: true, accelerations: true }
    }
}

/// The trajectory as a table `t, x_…, [v_…,] [a_…]`.
pub fn trajectory_table(traj: &Trajectory, opts: &WriteOptions) -> Table {
    let mut headers = vec!["t".to_string()];
    let mut columns = vec![traj.t().to_vec()];
    let axes = traj.axes();
    let mut add = |prefix: &str, get: &dyn Fn(usize) -> Vec<f64>| {
        for (i, a) in axes.iter().enumerate() {
            headers.push(format!("{prefix}_{a}"));
            columns.push(get(i));
        }
    };
    add("x", &|i| traj.position(i).to_vec());
    if opts.velocities {
        add("v", &|i| traj.velocity(i).to_vec());
    }
    if opts.accelerations {
        add("a", &|i| traj.acceleration(i).to_vec());
    }
    Table { source: PathBuf::from("<memory>"), headers, columns }
}

/// The demonstration as a table `t, x_…, [v_…,] [a_…,] f_…`.
pub fn demonstration_table(demo: &Demonstration, opts: &WriteOptions) -> Table {
    let mut table = trajectory_table(demo.trajectory(), opts);
    for (i, a) in demo.axes().iter().enumerate() {
        table.headers.push(format!("f_{a}"));
        table.columns.push(demo.force(i).to_vec());
    }
    table
}

/// Writes a demonstration CSV atomically.
pub fn write_demonstration(path: &Path, demo: &Demonstration, opts: &WriteOptions) -> Result<()> {
    demonstration_table(demo, opts).write(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::{push_number, shown};

    #[test]
    fn long_plain_numbers_are_written_in_exponent_form_and_read_back() {
        let mut s = String::new();
        for v in [1e-300, -2.5e100, 1.2345678901234567e-150, f64::MIN_POSITIVE, f64::MAX] {
            s.clear();
            push_number(&mut s, v);
            assert!(s.len() <= 24 && s.contains('e'), "{s}");
            assert_eq!(s.parse::<f64>().unwrap(), v);
        }
        // Short plain forms stay as they are.
        for (v, text) in [
            (0.000044348965125191086, "0.000044348965125191086"),
            (4.1336206370317394e-7, "0.00000041336206370317394"),
            (0.001, "0.001"),
            (1e21, "1000000000000000000000"),
            (-0.5, "-0.5"),
        ] {
            s.clear();
            push_number(&mut s, v);
            assert_eq!(s, text);
        }
    }

    #[test]
    fn a_long_cell_is_shown_cut_with_its_length() {
        let cell = "x".repeat(10_000_000);
        let text = format!("t\n{cell}\n");
        let e = Table::from_reader(text.as_bytes(), Path::new("big.csv"), true).unwrap_err();
        let m = e.to_string();
        assert!(m.len() < 200 && m.contains("… (10000000 bytes)"), "{}", &m[..m.len().min(300)]);
        assert_eq!(shown("short"), "short");
    }

    fn parse(s: &str) -> Result<Table> {
        Table::from_reader(s.as_bytes(), Path::new("mem.csv"), true)
    }

    fn demo_csv(n: usize) -> String {
        let mut s = String::from("t,x_n,x_p,v_n,v_p,extra,f_n,f_p\n");
        for k in 0..n {
            let t = k as f64 * 1e-3;
            s.push_str(&format!("{t},{},{},{},{},7,{},{}\n", t * t, t, 2.0 * t, 1.0, 0.5, -0.5));
        }
        s
    }

    #[test]
    fn reads_by_name_ignores_extra_and_computes_accelerations() {
        let t = parse(&demo_csv(120)).unwrap();
        let d = demonstration_from_table(
            &t,
            &ReadOptions { derivatives: DerivativeMode::Logged, ..Default::default() },
        )
        .unwrap();
        assert_eq!(d.axes(), ["n", "p"]);
        assert_eq!(d.force(1)[3], -0.5);
        assert!((d.trajectory().acceleration(0)[60] - 2.0).abs() < 1e-6);
    }

    #[test]
    fn round_trips_exactly() {
        let t = parse(&demo_csv(120)).unwrap();
        let d = demonstration_from_table(&t, &ReadOptions::default()).unwrap();
        let text = demonstration_table(&d, &WriteOptions::default()).to_csv_string().unwrap();
        let back = demonstration_from_table(
            &parse(&text).unwrap(),
            &ReadOptions { derivatives: DerivativeMode::Logged, ..Default::default() },
        )
        .unwrap();
        assert_eq!(back, d);
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let e = parse("t,x_n\n0,1\n0.001,abc\n").unwrap_err().to_string();
        assert!(e.contains("mem.csv") && e.contains("line 3") && e.contains("x_n"), "{e}");
        let e = parse("t,x_n\n0,1\n0.001\n").unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("1 fields"), "{e}");
        // The same lines with Windows line endings, a blank line and old-Mac endings
        // (the csv crate's own count is off by one per record on `\r\n`).
        let e = parse("t,x_n\r\n0,1\r\n0.001,abc\r\n").unwrap_err().to_string();
        assert!(e.contains("line 3:"), "{e}");
        let e = parse("t,x_n\r\n0,1\r\n\r\n0.001,2\r\n0.002,abc\r\n").unwrap_err().to_string();
        assert!(e.contains("line 5:"), "{e}");
        let e = parse("t,x_n\r0,1\r0.001,abc\r").unwrap_err().to_string();
        assert!(e.contains("line 3:"), "{e}");
        let e = parse("t,x_n\n0,NaN\n").unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
        let t = parse(&demo_csv(120).replace("f_p", "g_p")).unwrap();
        let e = demonstration_from_table(&t, &ReadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("f_p missing") && e.contains("ambiguous"), "{e}");
        let named = ReadOptions::default().with_axes(vec!["n".into(), "p".into()]);
        let e = demonstration_from_table(&t, &named).unwrap_err().to_string();
        assert!(e.contains("f_p") && e.contains("missing column"), "{e}");
        // Only the named axis is read; the other columns are ignored.
        let only_n = ReadOptions::default().with_axes(vec!["n".into()]);
        assert_eq!(demonstration_from_table(&t, &only_n).unwrap().axes(), ["n"]);
    }

    #[test]
    fn atomic_write_keeps_old_file_on_failure() {
        let dir = std::env::temp_dir().join(format!("motion-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.csv");
        crate::write_atomic(&p, b"old contents").unwrap();
        // Writing fails after the old file exists, as a full disk would.
        let e = crate::output::with_failing_writes(|| crate::write_atomic(&p, b"new")).unwrap_err();
        assert!(matches!(&e, Error::Io { path, .. } if path == &p), "{e}");
        assert!(e.to_string().contains(&p.display().to_string()), "{e}");
        assert_eq!(std::fs::read(&p).unwrap(), b"old contents");
        // The same through the table writer, and a write succeeds once unblocked.
        let table = Table::new(vec!["t".into()], vec![vec![1.0]]).unwrap();
        assert!(crate::output::with_failing_writes(|| table.write(&p)).is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old contents");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "no temporary is left");
        table.write(&p).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"t\n1\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn writer_refuses_non_finite_cells_by_row_and_column() {
        let table = Table::new(
            vec!["t".into(), "dist_n".into()],
            vec![vec![0.0, 1.0], vec![2.0, f64::INFINITY]],
        )
        .unwrap();
        let e = table.to_csv_string().unwrap_err();
        assert!(
            matches!(&e, Error::NonFiniteOutput { column, row: 2, .. } if column == "dist_n"),
            "{e}"
        );
        let dir = std::env::temp_dir().join(format!("motion-nonfinite-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("out.csv");
        std::fs::write(&p, b"keep").unwrap();
        let e = table.write(&p).unwrap_err().to_string();
        assert!(e.contains("out.csv") && e.contains("dist_n") && e.contains("row 2"), "{e}");
        assert_eq!(std::fs::read(&p).unwrap(), b"keep");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A `t` column in ms, a file shorter than the derivative window and a wrong number
    /// of channels: each message names the file, the sizes and what to do.
    #[test]
    fn messages_name_the_file_the_step_and_the_remedy() {
        let ms = demo_csv(120).lines().enumerate().fold(String::new(), |mut s, (k, l)| {
            if k == 0 {
                s.push_str(l);
            } else {
                let (_, rest) = l.split_once(',').unwrap();
                s.push_str(&format!("{},{rest}", k - 1));
            }
            s.push('\n');
            s
        });
        let e = demonstration_from_table(&parse(&ms).unwrap(), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("mem.csv: ") && e.contains("Δt = 1 s"), "{e}");
        assert!(e.contains("time must be in seconds") && e.contains("0.051 s"), "{e}");
        let e = demonstration_from_table(&parse(&demo_csv(10)).unwrap(), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("mem.csv: ") && e.contains("10 samples"), "{e}");
        assert!(
            e.contains("51 samples at Δt = 0.001 s") && e.contains("--derivatives logged"),
            "{e}"
        );
        let e = Table::new(vec!["a".into(), "b".into()], vec![vec![1.0]]).unwrap_err().to_string();
        assert_eq!(e, "1 table columns (one per header) given, 2 expected");
    }

    #[test]
    fn headers_that_need_quotes_round_trip() {
        let table =
            Table::new(vec!["a,b".into(), "say \"x\"".into()], vec![vec![1.0], vec![2.0]]).unwrap();
        let back = parse(&table.to_csv_string().unwrap()).unwrap();
        assert_eq!(back.headers(), table.headers());
    }
}
