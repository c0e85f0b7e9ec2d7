//! SVG figures: force and position against time per test case (the analogues of the
//! paper's Figs. 4–6) and the (x_p, x_n) paths of M1–M4 (Fig. 7b).

use plotters::prelude::*;

use crate::cases::CASES;
use crate::error::{Error, Result};
use crate::rows::Row;
use crate::run::SetResult;

/// Every `STRIDE`-th sample is drawn: 1 kHz data are far denser than a figure's pixels.
const STRIDE: usize = 10;

fn colour(row: Row) -> RGBColor {
    match row {
        Row::Lwr => RGBColor(0, 170, 170),
        Row::Dlwr => RGBColor(240, 140, 0),
        Row::Lwpr => RGBColor(210, 30, 30),
        Row::Gwdl => RGBColor(200, 0, 200),
        Row::Lr => RGBColor(120, 120, 120),
        Row::Oracle => RGBColor(0, 140, 0),
        Row::Replay => RGBColor(40, 80, 220),
        Row::LwprOtherCutoff => RGBColor(250, 150, 150),
        Row::DlwrOtherEq12 => RGBColor(250, 200, 120),
        Row::Rfwr => RGBColor(120, 40, 40),
        Row::DlwrStandardizedEq9 => RGBColor(200, 120, 40),
        Row::GwdlStandardizedEq9 => RGBColor(230, 140, 230),
    }
}

fn plot_err<E: std::fmt::Debug>(path: &str) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Drawing { figure: path.to_string(), message: format!("{e:?}") }
}

fn range(series: &[&[f64]]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in series {
        for &v in *s {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// The legend's mark of a curve: a short line in its colour.
fn legend_line(colour: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
}

/// Draws the legend of `chart` at `position` (figure `name`).
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    name: &str,
) -> Result<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 11))
        .position(position)
        .draw()
        .map_err(plot_err(name))
}

/// One curve against time: its legend label, colour, stroke width and values.
struct Curve {
    label: String,
    colour: RGBColor,
    width: u32,
    values: Vec<f64>,
}

/// A panel of `curves` against the times `t` (every [`STRIDE`]-th sample) with its legend
/// at the upper left, in figure `name`.
fn time_panel<DB: DrawingBackend>(
    panel: &DrawingArea<DB, plotters::coord::Shift>,
    name: &str,
    caption: String,
    y_desc: &str,
    t: &[f64],
    curves: &[Curve],
) -> Result<()> {
    let err = plot_err(name);
    let refs: Vec<&[f64]> = curves.iter().map(|c| c.values.as_slice()).collect();
    let (lo, hi) = range(&refs);
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let mut chart = ChartBuilder::on(panel)
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .caption(caption, ("sans-serif", 15))
        .build_cartesian_2d(t0..t1, lo..hi)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_desc)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(&err)?;
    for c in curves {
        let points = t.iter().zip(&c.values).step_by(STRIDE).map(|(a, b)| (*a, *b));
        chart
            .draw_series(LineSeries::new(points, c.colour.stroke_width(c.width)))
            .map_err(&err)?
            .label(c.label.as_str())
            .legend(legend_line(c.colour));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, name)
}

/// One test case as SVG text: forces (top) and positions (bottom) of every row against
/// time, with the desired positions in black.
pub fn case_figure(set: &SetResult, case_index: usize) -> Result<String> {
    let case = &CASES[case_index];
    let name = format!("{}.svg", case.name);
    let err = plot_err(&name);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 800)).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let title = format!(
            "{}: x_n = {}·x_n(3), x_p = {}·x_p(3) — {} (ideal sensors)",
            case.name, case.scale_n, case.scale_p, case.purpose
        );
        let root = root.titled(&title, ("sans-serif", 20)).map_err(&err)?;
        let panels = root.split_evenly((2, 2));
        let desired = &set.desired[case_index];
        let t: Vec<f64> = desired.t().to_vec();
        let cells: Vec<_> = set.cells[case_index].iter().filter(|c| c.row.in_figures()).collect();
        for (k, panel) in panels.iter().enumerate() {
            let axis = k % 2;
            let is_force = k < 2;
            let axis_name = if axis == 0 { "n (depth)" } else { "p (stroke)" };
            let curve = |label: &str, colour, width, values| Curve {
                label: label.into(),
                colour,
                width,
                values,
            };
            let mut curves = Vec::new();
            if is_force {
                curves.push(curve(
                    "continuous oracle",
                    BLACK,
                    2,
                    set.reference_force[case_index][axis].clone(),
                ));
                for cell in &cells {
                    curves.push(curve(
                        cell.row.name(),
                        colour(cell.row),
                        1,
                        cell.profile.force[axis].clone(),
                    ));
                }
            } else {
                curves.push(curve(
                    "desired",
                    BLACK,
                    2,
                    desired.position(axis).iter().map(|x| 1e3 * x).collect(),
                ));
                for cell in &cells {
                    curves.push(curve(
                        cell.row.name(),
                        colour(cell.row),
                        1,
                        cell.ideal_positions[axis].iter().map(|x| 1e3 * x).collect(),
                    ));
                }
            }
            let caption =
                format!("{} on axis {axis_name}", if is_force { "force" } else { "position" });
            let y_desc = if is_force { "f (N)" } else { "x (mm)" };
            time_panel(panel, &name, caption, y_desc, &t, &curves)?;
        }
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

/// One path in the (x_p, x_n) plane, in mm.
struct PlanePath {
    name: String,
    colour: RGBColor,
    width: u32,
    x: Vec<f64>,
    y: Vec<f64>,
}

/// M1–M4 in the (x_p, x_n) plane: desired (black) and the GWDL execution (magenta), as
/// the paper's Fig. 7b, with the other paper methods in thin lines.
pub fn movements_figure(set: &SetResult) -> Result<String> {
    let name = "movements.svg";
    let err = plot_err(name);
    let movements = ["TC1", "M2", "M3", "M4"];
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let root = root
            .titled(
                "M1–M4: desired (black) and generalized paths, ideal sensors",
                ("sans-serif", 20),
            )
            .map_err(&err)?;
        let panels = root.split_evenly((2, 2));
        for (panel, case_name) in panels.iter().zip(movements) {
            let c = set.case_index(case_name)?;
            let case = &set.cases[c];
            let label =
                if case_name == "TC1" { "M1 (= TC1)".to_string() } else { case_name.to_string() };
            let d = &set.desired[c];
            let mut paths: Vec<PlanePath> = vec![PlanePath {
                name: "desired".into(),
                colour: BLACK,
                width: 2,
                x: d.position(1).iter().map(|x| 1e3 * x).collect(),
                y: d.position(0).iter().map(|x| 1e3 * x).collect(),
            }];
            for cell in set.cells[c].iter().filter(|c| c.row.is_paper_method()) {
                let w = if cell.row == Row::Gwdl { 2 } else { 1 };
                paths.push(PlanePath {
                    name: cell.row.name().into(),
                    colour: colour(cell.row),
                    width: w,
                    x: cell.ideal_positions[1].iter().map(|x| 1e3 * x).collect(),
                    y: cell.ideal_positions[0].iter().map(|x| 1e3 * x).collect(),
                });
            }
            let xs: Vec<&[f64]> = paths.iter().map(|p| p.x.as_slice()).collect();
            let ys: Vec<&[f64]> = paths.iter().map(|p| p.y.as_slice()).collect();
            let (x0, x1) = range(&xs);
            let (y0, y1) = range(&ys);
            // Depth grows downwards, as a groove seen in section.
            let mut chart = ChartBuilder::on(panel)
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(50)
                .caption(format!("{label}: x_n = {}·x_n(3)", case.scale_n), ("sans-serif", 15))
                .build_cartesian_2d(x0..x1, y1..y0)
                .map_err(&err)?;
            chart
                .configure_mesh()
                .x_desc("x_p (mm)")
                .y_desc("x_n (mm, depth)")
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(&err)?;
            for path in &paths {
                let colour = path.colour;
                let points = path.x.iter().zip(&path.y).step_by(STRIDE).map(|(a, b)| (*a, *b));
                chart
                    .draw_series(LineSeries::new(points, colour.stroke_width(path.width)))
                    .map_err(&err)?
                    .label(path.name.as_str())
                    .legend(legend_line(colour));
            }
            draw_legend(&mut chart, SeriesLabelPosition::LowerRight, name)?;
        }
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

/// Eq. 16 by phase (rest, plunge, dwell, stroke, hold) of the paper's methods and the
/// sensitivity rows in TC1–TC3, E_n left and E_p right, on a log scale.
pub fn phases_figure(set: &SetResult) -> Result<String> {
    let name = "phases.svg";
    let err = plot_err(name);
    let phase_colours = [
        RGBColor(150, 150, 150),
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
    ];
    let rows: Vec<Row> = crate::rows::ROWS
        .iter()
        .copied()
        .filter(|r| r.is_paper_method() || r.sensitivity_of().is_some())
        .filter(|r| r.in_figures())
        .collect();
    let floor = 1e-10;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1300, 1000)).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let root = root
            .titled(
                "Eq. 16 by phase of the desired motion, ideal sensors (m², log scale)",
                ("sans-serif", 20),
            )
            .map_err(&err)?;
        let panels = root.split_evenly((3, 2));
        for (k, panel) in panels.iter().enumerate() {
            let case_name = ["TC1", "TC2", "TC3"][k / 2];
            let axis = k % 2;
            let c = set.case_index(case_name)?;
            let width = (rows.len() * 6) as f64;
            let mut chart = ChartBuilder::on(panel)
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(60)
                .caption(
                    format!("{case_name}: E_{}", if axis == 0 { "n" } else { "p" }),
                    ("sans-serif", 15),
                )
                .build_cartesian_2d(0.0..width, (floor..1e3).log_scale())
                .map_err(&err)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(0)
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .label_style(("sans-serif", 10))
                .draw()
                .map_err(&err)?;
            chart
                .draw_series(rows.iter().enumerate().map(|(i, row)| {
                    Text::new(row.name(), ((i * 6) as f64 + 0.5, 1e2), ("sans-serif", 10))
                }))
                .map_err(&err)?;
            for (p, colour) in phase_colours.iter().enumerate() {
                let bars: Vec<Rectangle<(f64, f64)>> = rows
                    .iter()
                    .enumerate()
                    .filter_map(|(i, row)| {
                        let cell = set.cells[c].iter().find(|cell| cell.row == *row)?;
                        let e = cell.diagnostics.axes[axis].phase_errors[p].max(floor);
                        let x0 = (i * 6 + p) as f64 + 0.5;
                        Some(Rectangle::new([(x0, floor), (x0 + 0.9, e)], colour.filled()))
                    })
                    .collect();
                let colour = *colour;
                chart.draw_series(bars).map_err(&err)?.label(crate::diagnostics::PHASES[p]).legend(
                    move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled()),
                );
            }
            if k == 0 {
                draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, name)?;
            }
        }
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

fn closed_loop_colour(row: crate::closed_loop::ClosedLoopRow) -> RGBColor {
    match row {
        crate::closed_loop::ClosedLoopRow::PdOnly => RGBColor(140, 90, 30),
        crate::closed_loop::ClosedLoopRow::WithPd(r) => colour(r),
    }
}

/// One test case of the closed-loop table as SVG text: measured positions (top, the
/// desired ones in black) and feedback forces (bottom) of every row against time, ideal
/// sensors.
pub fn closed_loop_figure(tr: &crate::closed_loop::CaseTraces) -> Result<String> {
    let case = &tr.case;
    let name = format!("closed-loop-{}.svg", case.name);
    let err = plot_err(&name);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 800)).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let title = format!(
            "{}: feedforward + PD on the measured state (x_n = {}·x_n(3), x_p = {}·x_p(3), ideal sensors)",
            case.name, case.scale_n, case.scale_p
        );
        let root = root.titled(&title, ("sans-serif", 20)).map_err(&err)?;
        let panels = root.split_evenly((2, 2));
        let t = &tr.t;
        for (k, panel) in panels.iter().enumerate() {
            let axis = k % 2;
            let is_position = k < 2;
            let axis_name = if axis == 0 { "n (depth)" } else { "p (stroke)" };
            let mut curves: Vec<Curve> = Vec::new();
            if is_position {
                curves.push(Curve {
                    label: "desired".into(),
                    colour: BLACK,
                    width: 2,
                    values: tr.desired[axis].iter().map(|x| 1e3 * x).collect(),
                });
            }
            for (row, x, fb) in &tr.rows {
                let values = if is_position {
                    x[axis].iter().map(|x| 1e3 * x).collect()
                } else {
                    fb[axis].clone()
                };
                curves.push(Curve {
                    label: row.name(),
                    colour: closed_loop_colour(*row),
                    width: 1,
                    values,
                });
            }
            let caption = format!(
                "{} on axis {axis_name}",
                if is_position { "position" } else { "feedback force" }
            );
            let y_desc = if is_position { "x (mm)" } else { "f_fb (N)" };
            time_panel(panel, &name, caption, y_desc, t, &curves)?;
        }
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

/// The validation curves of the tuned rows as SVG: the leave-one-demonstration-out score
/// (mean force RMSE, N) against the bandwidth σ (log scale), one line per number of
/// receptive fields M, one panel per tuned row.
pub fn tuning_figure(table: &crate::tuned::TunedTable) -> Result<String> {
    let name = "tuning.svg";
    let err = plot_err(name);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let title = format!(
            "Leave-one-demonstration-out validation on the fixtures (each fit sees {} demonstrations)",
            table.demonstrations_per_fit
        );
        let root = root.titled(&title, ("sans-serif", 18)).map_err(&err)?;
        let panels = root.split_evenly((1, table.rows.len().max(1)));
        let palette = [
            RGBColor(0, 110, 200),
            RGBColor(220, 120, 0),
            RGBColor(0, 150, 60),
            RGBColor(180, 0, 160),
            RGBColor(120, 120, 120),
        ];
        for (panel, row) in panels.iter().zip(&table.rows) {
            // (fields, bandwidth, score) of every LWR-shaped candidate that was scored.
            let points: Vec<(usize, f64, f64)> = row
                .validation
                .candidates
                .iter()
                .filter(|c| c.failure.is_none())
                .filter_map(|c| match &c.method {
                    generalize::MethodParams::Lwr(o) | generalize::MethodParams::Dlwr(o) => {
                        Some((o.fields, o.bandwidth, c.score))
                    }
                    _ => None,
                })
                .collect();
            let mut fields: Vec<usize> = points.iter().map(|p| p.0).collect();
            fields.sort_unstable();
            fields.dedup();
            let scores: Vec<f64> = points.iter().map(|p| p.2).collect();
            let (lo, hi) = range(&[&scores]);
            let (b0, b1) =
                points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
            let (b0, b1) =
                if b0.is_finite() && b1 > b0 { (b0 / 1.2, b1 * 1.2) } else { (0.1, 10.0) };
            let mut chart = ChartBuilder::on(panel)
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .caption(
                    format!("{} (chosen: {})", row.row, {
                        let c = generalize::method_options(&row.chosen);
                        c.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(", ")
                    }),
                    ("sans-serif", 15),
                )
                .build_cartesian_2d((b0..b1).log_scale(), lo..hi)
                .map_err(&err)?;
            chart
                .configure_mesh()
                .x_desc("bandwidth σ (z-units)")
                .y_desc("mean force RMSE (N)")
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(&err)?;
            for (k, m) in fields.iter().enumerate() {
                let c = palette[k % palette.len()];
                let mut line: Vec<(f64, f64)> =
                    points.iter().filter(|p| p.0 == *m).map(|p| (p.1, p.2)).collect();
                line.sort_by(|a, b| a.0.total_cmp(&b.0));
                chart
                    .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))
                    .map_err(&err)?
                    .label(format!("M = {m}"))
                    .legend(legend_line(c));
                chart
                    .draw_series(line.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                    .map_err(&err)?;
            }
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight, name)?;
        }
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

impl crate::closed_loop::ClosedLoopTable {
    /// The figure of case `case_index` (SVG): measured positions and feedback forces of
    /// every row with ideal sensors.
    pub fn case_figure(&self, case_index: usize) -> Result<String> {
        let tr = self
            .traces
            .get(case_index)
            .ok_or(Error::NoClosedLoopCase { index: case_index, cases: self.traces.len() })?;
        closed_loop_figure(tr)
    }
}

impl crate::tuned::TunedTable {
    /// The validation curves as SVG: score against σ, one line per M, per tuned row.
    pub fn figure(&self) -> Result<String> {
        tuning_figure(self)
    }
}
