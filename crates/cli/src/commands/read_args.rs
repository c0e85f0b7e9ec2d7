//! How every command that reads demonstration or trajectory CSVs reads them: named axes,
//! column mappings, units and resampling, as one set of flags.

use std::path::{Path, PathBuf};

use motion::{ColumnMap, DerivativeMode, ReadOptions, ResampleReport, Resampling, Schema, Units};

/// The flags that say how a logged CSV is read.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ReadArgs {
    /// The axes to read, comma-separated, in this order (default: every `x_<axis>`
    /// column, which must then each have an `f_<axis>` column where forces are read);
    /// every other column is ignored, whatever its name.
    #[arg(long, value_name = "n,p", value_delimiter = ',')]
    pub axes: Option<Vec<String>>,
    /// Read a column of the file as a column of the schema, `ROLE=COLUMN` (repeatable):
    /// `t=stamp`, `x_y=tool_py`, `v_y=…`, `a_y=…`, `f_y=ft_fy`.
    #[arg(long = "column", value_name = "ROLE=COLUMN")]
    pub columns: Vec<ColumnMap>,
    /// The unit a role was logged in, `ROLE=UNIT` (repeatable or comma-separated):
    /// t=s|ms|us|ns, x=m|cm|mm|um, v=m/s|cm/s|mm/s, a=m/s^2|cm/s^2|mm/s^2, f=N|mN|kN.
    /// Values are converted to SI on reading.
    #[arg(long = "unit", value_name = "ROLE=UNIT", value_delimiter = ',')]
    pub units: Vec<String>,
    /// Resample onto a uniform grid at HZ (linear interpolation; derivatives recomputed
    /// afterwards): for logs at another rate, or with jittered time stamps.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// With --rate: the longest gap between samples that is bridged, in median steps.
    #[arg(long, value_name = "STEPS", default_value_t = motion::DEFAULT_MAX_GAP_STEPS)]
    pub max_gap: f64,
}

impl ReadArgs {
    /// The library's read options, with velocities and accelerations per `derivatives`.
    pub fn options(&self, derivatives: DerivativeMode) -> Result<ReadOptions, String> {
        Ok(ReadOptions {
            derivatives,
            axes: self.axes.clone(),
            schema: self.schema()?,
            resample: self.rate.map(|rate| Resampling { rate, max_gap_steps: self.max_gap }),
            ..Default::default()
        })
    }

    /// The column mappings and units.
    pub fn schema(&self) -> Result<Schema, String> {
        let mut units = Units::default();
        for u in &self.units {
            units.set(u).map_err(|e| format!("--unit {u}: {e}"))?;
        }
        Ok(Schema { columns: self.columns.clone(), units })
    }
}

/// Prints what a resampling of `path` did when its largest gap is suspicious.
pub fn warn_gap(path: &Path, report: Option<&ResampleReport>) {
    if let Some(r) = report.filter(|r| r.gap_is_suspicious()) {
        super::print_stderr(&format!(
            "forcegen: warning: {}: no sample for {} s after t = {} s ({:.1} median steps of \
             {} s), bridged by linear interpolation",
            path.display(),
            r.largest_gap,
            r.gap_start,
            r.gap_steps(),
            r.median_step
        ));
    }
}

/// Reads demonstration CSVs as `args` say, warning about suspicious gaps.
pub fn read_demonstrations(
    paths: &[PathBuf],
    derivatives: DerivativeMode,
    args: &ReadArgs,
) -> Result<Vec<motion::Demonstration>, String> {
    let opts = args.options(derivatives)?;
    paths
        .iter()
        .map(|p| {
            let (d, report) =
                motion::read_demonstration_with_report(p, &opts).map_err(|e| e.to_string())?;
            warn_gap(p, report.as_ref());
            Ok(d)
        })
        .collect()
}
