//! The report as text: JSON, CSV and Markdown, each in a fixed order and without
//! timestamps, so two runs give the same bytes.

use crate::diagnostics::{AxisDiagnostics, PHASES, Span};
use crate::paper::{PAPER_METHODS, paper_value};
use crate::report::{Record, Report, Summary};
use crate::text::{csv_number as num, sci};

fn fixed(v: f64, digits: usize) -> String {
    if v.is_nan() { "–".into() } else { format!("{v:.digits$}") }
}

/// A Markdown row `| case | row | E_n median [min, max] | E_p median [min, max] |`.
fn summary_row(case: &str, row: &str, e_n: &Summary, e_p: &Summary) -> String {
    let cell = |s: &Summary| format!("{} [{}, {}]", sci(s.median), sci(s.min), sci(s.max));
    format!("| {case} | {row} | {} | {} |\n", cell(e_n), cell(e_p))
}

fn verdict(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "holds",
        Some(false) => "does not hold",
        None => "not evaluable",
    }
}

/// `n spans, s samples: [t0–t1 s from d mm], …` (at most three spans listed).
fn spans_text(spans: &[Span]) -> String {
    if spans.is_empty() {
        return "none".into();
    }
    let samples: usize = spans.iter().map(|s| s.samples).sum();
    let listed: Vec<String> = spans
        .iter()
        .take(3)
        .map(|s| format!("{:.3}–{:.3} s from {:.2} mm", s.start_s, s.end_s, s.depth_mm))
        .collect();
    let more =
        if spans.len() > 3 { format!(", … ({} more)", spans.len() - 3) } else { String::new() };
    format!("{samples} samples in {} span(s): {}{more}", spans.len(), listed.join(", "))
}

fn axis_line(name: &str, a: &AxisDiagnostics) -> String {
    let parts: Vec<String> =
        PHASES.iter().zip(a.phase_errors).map(|(p, e)| format!("{p} {}", sci(e))).collect();
    let oor = if a.out_of_range.is_empty() {
        "none".to_string()
    } else {
        a.out_of_range
            .iter()
            .map(|o| {
                format!(
                    "{} from {:.3} s ({:.2} mm deep), {} samples, extreme {:.4e} against [{:.4e}, {:.4e}]",
                    o.input, o.first_s, o.depth_mm, o.samples, o.extreme, o.range.0, o.range.1
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    let span = a.difference_span.as_ref().map_or(String::new(), |d| {
        let ranks: Vec<String> = d
            .rank_counts
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .map(|(r, n)| format!("rank {r} at {n}"))
            .collect();
        format!(
            "; Δπ: differences at s_min's index of {} over p = {} inputs, median share of the \
             offset outside their span {}, {} of {} queries mostly outside, {} without Δπ support",
            ranks.join(", "),
            d.inputs,
            fixed(d.median_share_outside, 3),
            d.mostly_outside,
            d.queries,
            d.dpi_no_support
        )
    });
    format!(
        "  - {name}: E by phase {}; error at stroke start {} mm; no support: {}; clamped: {}; \
         inputs outside the demonstrated range: {oor}{span}\n",
        parts.join(", "),
        fixed(a.error_at_stroke_start_mm, 3),
        spans_text(&a.no_support),
        spans_text(&a.clamped),
    )
}

impl Report {
    /// The JSON form (pretty-printed, fixed field order).
    pub fn to_json(&self) -> String {
        crate::text::pretty_json(self)
    }

    /// The CSV form: one line per case × row with every figure.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "case,row,paper_method,sensitivity_of,e_n,e_p,force_rmse_n,force_rmse_p,\
             final_depth_error_mm,final_stroke_error_mm,noisy_runs,noisy_e_n_median,\
             noisy_e_n_min,noisy_e_n_max,noisy_e_p_median,noisy_e_p_min,noisy_e_p_max,\
             flagged_n,flagged_p,clamped_n,clamped_p,no_support_n,no_support_p,\
             depth_error_at_stroke_start_mm,stroke_error_at_stroke_start_mm,\
             oracle_until_stroke_e_n,oracle_until_stroke_e_p,paper_e_n,paper_e_p\n",
        );
        for r in &self.records {
            let (runs, ns) = match &r.noisy {
                Some(n) => (
                    n.runs,
                    [n.e_n.median, n.e_n.min, n.e_n.max, n.e_p.median, n.e_p.min, n.e_p.max],
                ),
                None => (0, [f64::NAN; 6]),
            };
            let (pn, pp) = r.paper.map_or((f64::NAN, f64::NAN), |p| (p.e_n, p.e_p));
            let d = &r.diagnostics;
            let unsupported =
                |a: usize| d.axes[a].no_support.iter().map(|s| s.samples).sum::<usize>();
            let fields: Vec<String> = [
                r.case.to_string(),
                r.row.to_string(),
                r.paper_method.to_string(),
                r.sensitivity_of.unwrap_or("").to_string(),
                num(r.ideal.e_n),
                num(r.ideal.e_p),
                num(r.ideal.force_rmse_n),
                num(r.ideal.force_rmse_p),
                num(r.ideal.final_depth_error_mm),
                num(r.ideal.final_stroke_error_mm),
                runs.to_string(),
            ]
            .into_iter()
            .chain(ns.iter().map(|v| num(*v)))
            .chain(
                [
                    r.flagged[0],
                    r.flagged[1],
                    r.clamped[0],
                    r.clamped[1],
                    unsupported(0),
                    unsupported(1),
                ]
                .iter()
                .map(|v| v.to_string()),
            )
            .chain([
                num(d.axes[0].error_at_stroke_start_mm),
                num(d.axes[1].error_at_stroke_start_mm),
                num(d.oracle_until_stroke[0]),
                num(d.oracle_until_stroke[1]),
                num(pn),
                num(pp),
            ])
            .collect();
            out.push_str(&fields.join(","));
            out.push('\n');
        }
        out
    }

    fn record(&self, case: &str, row: &str) -> Option<&Record> {
        self.records.iter().find(|r| r.case == case && r.row == row)
    }

    fn sensitivity_rows(&self) -> Vec<(&'static str, &'static str)> {
        let mut rows: Vec<(&'static str, &'static str)> = Vec::new();
        for r in &self.records {
            if let Some(of) = r.sensitivity_of
                && !rows.iter().any(|(row, _)| *row == r.row)
            {
                rows.push((r.row, of));
            }
        }
        rows
    }

    /// The choices behind the LWPR and DLWR columns, one line each.
    pub fn choices_markdown(&self) -> String {
        let c = &self.choices;
        format!(
            "- LWPR prediction cutoff: {} in the LWPR column (the reference library's Matlab and \
             Python interfaces; docs/decisions/0020-lwpr-cutoff.md), {} in the sensitivity row \
             (its C interface)\n\
             - Eq. 12, DLWR's first term: LWR weights at {} in the DLWR column \
             (docs/decisions/0021-eq12-weights.md), at {} in the sensitivity row; GWDL's Eq. 10 \
             has no weights and one reading\n\
             - Eq. 9, the nearest point s_min: distance in {} units in the DLWR and GWDL \
             columns (docs/decisions/0076-eq9-distance-units.md), in {} units in their \
             sensitivity rows\n\
             - RFWR row: receptive field weighted regression (its metric adapted) in place \
             of LWPR, everything else of the LWPR column kept (docs/methods.md, RFWR)\n",
            c.lwpr_cutoff,
            c.lwpr_sensitivity_cutoff,
            c.eq12_weights,
            c.eq12_sensitivity_weights,
            c.eq9_distance,
            c.eq9_sensitivity_distance
        )
    }

    /// Table 1 beside the paper's: cases TC1–TC3, the paper's four methods, then the
    /// sensitivity rows.
    pub fn table1_markdown(&self) -> String {
        let sens = self.sensitivity_rows();
        let mut s = String::from(
            "| Case | Error | LWR ours | LWR paper | DLWR ours | DLWR paper | LWPR ours | LWPR paper | GWDL ours | GWDL paper |",
        );
        for (row, _) in &sens {
            s.push_str(&format!(" {row} |"));
        }
        s.push_str("\n|---|---|---|---|---|---|---|---|---|---|");
        s.push_str(&"---|".repeat(sens.len()));
        s.push('\n');
        for case in ["TC1", "TC2", "TC3"] {
            for (q, name) in [(0, "E_n"), (1, "E_p")] {
                let pick = |r: &Record| if q == 0 { r.ideal.e_n } else { r.ideal.e_p };
                s.push_str(&format!("| {case} | {name} |"));
                for m in PAPER_METHODS {
                    let ours = self.record(case, m).map(pick);
                    let paper = paper_value(case, m).map(|(n, p)| if q == 0 { n } else { p });
                    s.push_str(&format!(
                        " {} | {} |",
                        ours.map_or("–".into(), sci),
                        paper.map_or("–".into(), |v| format!("{v}"))
                    ));
                }
                for (row, _) in &sens {
                    s.push_str(&format!(
                        " {} |",
                        self.record(case, row).map(pick).map_or("–".into(), sci)
                    ));
                }
                s.push('\n');
            }
        }
        s
    }

    /// Samples without support (n/p) of LWPR at each cutoff, per case.
    pub fn no_support_markdown(&self) -> String {
        let mut s =
            String::from("| Case | Row | no support n | no support p |\n|---|---|---|---|\n");
        for r in self.records.iter().filter(|r| r.row.starts_with("LWPR")) {
            let d = &r.diagnostics;
            s.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                r.case,
                r.row,
                spans_text(&d.axes[0].no_support),
                spans_text(&d.axes[1].no_support)
            ));
        }
        s
    }

    /// Every claim with its verdict on the paper's table, on ours, and what the
    /// sensitivity rows change.
    pub fn claims_markdown(&self) -> String {
        let held: Vec<Option<(u32, u32)>> = self
            .claims
            .iter()
            .map(|c| {
                self.sweep
                    .as_ref()
                    .and_then(|sw| sw.claims.iter().find(|k| k.id == c.id).map(|k| (k.held, k.of)))
            })
            .collect();
        let mut s = String::from(
            "| Claim | § | The paper | Predicate | on the paper's Table 1 | on ours | sensitivity rows |",
        );
        let sweeping = held.iter().any(Option::is_some);
        s.push_str(if sweeping {
            " over the sweep |\n|---|---|---|---|---|---|---|---|\n"
        } else {
            "\n|---|---|---|---|---|---|---|\n"
        });
        for (c, h) in self.claims.iter().zip(&held) {
            let flips: Vec<String> = c
                .sensitivity
                .iter()
                .filter(|v| v.flips)
                .map(|v| format!("{}: {}", v.row, verdict(v.holds)))
                .collect();
            let flips = if flips.is_empty() {
                "no flip".to_string()
            } else {
                format!("flips with {}", flips.join("; "))
            };
            s.push_str(&format!(
                "| {} | {} | \"{}\" | {} | {} | **{}** | {} |",
                c.id,
                c.section,
                c.quote,
                c.predicate,
                verdict(c.on_paper),
                verdict(c.ours),
                flips
            ));
            if sweeping {
                s.push_str(&format!(
                    " {} |",
                    h.map_or("–".to_string(), |(held, of)| format!("{held} of {of}"))
                ));
            }
            s.push('\n');
        }
        s
    }

    /// The claims as plain lines, with the values each read on our table.
    pub fn claims_text(&self) -> String {
        let mut s = String::new();
        for c in &self.claims {
            let numbers: Vec<String> = c
                .evidence
                .iter()
                .map(|e| format!("{} {} {} = {}", e.case, e.method, e.quantity, sci(e.value)))
                .collect();
            let flips: Vec<String> = c
                .sensitivity
                .iter()
                .filter(|v| v.flips)
                .map(|v| format!("{} → {}", v.row, verdict(v.holds)))
                .collect();
            s.push_str(&format!(
                "- {} (§{}): paper's table: {}; ours: {}{} — {}\n",
                c.id,
                c.section,
                verdict(c.on_paper),
                verdict(c.ours),
                if flips.is_empty() {
                    String::new()
                } else {
                    format!(" (flips: {})", flips.join(", "))
                },
                numbers.join("; ")
            ));
        }
        s
    }

    /// Eq. 15 in both orientations beside the paper's coefficients.
    pub fn relevance_markdown(&self) -> String {
        let mut s = String::from(
            "| X₁ | X₂ | ours (n into the material) | ours, n out of the material | paper |\n|---|---|---|---|---|\n",
        );
        for r in &self.relevance {
            s.push_str(&format!(
                "| {} | {} | {:+.4} | {:+.4} | {} |\n",
                r.input,
                r.force,
                r.ours,
                r.n_out_of_material,
                r.paper.map_or("–".into(), |p| format!("{p:+.4}"))
            ));
        }
        s
    }

    /// The diagnostics of every case and learned or reference row (ideal sensors).
    pub fn diagnostics_markdown(&self) -> String {
        let mut s = String::new();
        for p in &self.phases {
            let starts: Vec<String> =
                PHASES.iter().zip(p.start_s).map(|(n, t)| format!("{n} {t:.3} s")).collect();
            s.push_str(&format!("\n### {}: phases start at {}\n\n", p.case, starts.join(", ")));
            for r in self.records.iter().filter(|r| r.case == p.case) {
                let d = &r.diagnostics;
                s.push_str(&format!(
                    "- **{}**: E_n {}, E_p {}; with the ORACLE's force until the stroke starts: E_n {}, E_p {}\n",
                    r.row,
                    sci(r.ideal.e_n),
                    sci(r.ideal.e_p),
                    sci(d.oracle_until_stroke[0]),
                    sci(d.oracle_until_stroke[1])
                ));
                s.push_str(&axis_line("n", &d.axes[0]));
                s.push_str(&axis_line("p", &d.axes[1]));
            }
        }
        s
    }

    /// The full Markdown report.
    pub fn to_markdown(&self) -> String {
        let mut s = String::from("# Table 1, reproduced on the simulated plant\n\n");
        s.push_str(
            "Ideal sensors (the primary, deterministic figures). E in m² (Eq. 16 is a sum of \
             squares; the paper prints \"[m]\"). The paper's values are quoted as published.\n\n",
        );
        s.push_str(&self.choices_markdown());
        s.push('\n');
        s.push_str(&self.table1_markdown());
        s.push_str(
            "\nLWPR's queries without an activated receptive field (it answers 0 N there):\n\n",
        );
        s.push_str(&self.no_support_markdown());
        s.push_str("\n## The paper's claims\n\nJudged on the primary rows; the sensitivity column says which verdicts change when a sensitivity row takes its column's place.\n\n");
        s.push_str(&self.claims_markdown());
        s.push_str("\nThe values each claim read on our table:\n\n");
        s.push_str(&self.claims_text());
        s.push_str("\n## Eq. 15 on the fixtures, in both orientations of n\n\n");
        s.push_str(&self.relevance_markdown());
        s.push_str("\n## Every case and row (ideal sensors)\n\n");
        s.push_str(
            "| Case | Row | E_n (m²) | E_p (m²) | RMSE f_n (N) | RMSE f_p (N) | final depth err (mm) | final stroke err (mm) | flagged n/p | clamped n/p |\n\
             |---|---|---|---|---|---|---|---|---|---|\n",
        );
        for r in &self.records {
            let name = if r.aliases.is_empty() {
                r.case.to_string()
            } else {
                format!("{} (= {})", r.case, r.aliases.join(", "))
            };
            s.push_str(&format!(
                "| {name} | {} | {} | {} | {} | {} | {} | {} | {}/{} | {}/{} |\n",
                r.row,
                sci(r.ideal.e_n),
                sci(r.ideal.e_p),
                fixed(r.ideal.force_rmse_n, 3),
                fixed(r.ideal.force_rmse_p, 3),
                fixed(r.ideal.final_depth_error_mm, 2),
                fixed(r.ideal.final_stroke_error_mm, 2),
                r.flagged[0],
                r.flagged[1],
                r.clamped[0],
                r.clamped[1],
            ));
        }
        s.push_str("\n## Diagnostics (ideal sensors)\n\nEq. 16 by phase of the desired motion (the parts sum to E), the measured minus desired position when the stroke starts, spans without receptive-field support and clamped spans, and E with the ORACLE's force until the stroke starts and the row's force after it.\n");
        s.push_str(&self.diagnostics_markdown());
        if self.records.iter().any(|r| r.noisy.is_some()) {
            let runs =
                self.records.iter().find_map(|r| r.noisy.as_ref().map(|n| n.runs)).unwrap_or(0);
            s.push_str(&format!(
                "\n## Sensors in the loop ({runs} runs, seeds {}–{}): median [min, max]\n\n",
                plant::EXECUTION_SEED_BASE,
                plant::EXECUTION_SEED_BASE + runs.saturating_sub(1) as u64
            ));
            s.push_str("| Case | Row | E_n (m²) | E_p (m²) |\n|---|---|---|---|\n");
            for r in &self.records {
                if let Some(n) = &r.noisy {
                    s.push_str(&summary_row(r.case, r.row, &n.e_n, &n.e_p));
                }
            }
            s.push_str("\nThe ORACLE rows are the noise floor: what exact inverse dynamics achieves with these sensors in the loop.\n");
        }
        if let Some(sw) = &self.sweep {
            s.push_str(&format!(
                "\n## Demonstration-set sweep ({} generated sets plus the fixtures; ideal sensors): median [min, max]\n\n",
                sw.sets
            ));
            if !sw.rejected.is_empty() {
                s.push_str(&format!(
                    "Sets failing the plant's acceptance checks (scored anyway): {:?}\n\n",
                    sw.rejected
                ));
            }
            s.push_str("| Claim | held in |\n|---|---|\n");
            for c in &sw.claims {
                s.push_str(&format!("| {} | {}/{} |\n", c.id, c.held, c.of));
            }
            s.push_str("\n| Case | Row | E_n (m²) | E_p (m²) |\n|---|---|---|---|\n");
            for c in &sw.cells {
                s.push_str(&summary_row(c.case, c.row, &c.e_n, &c.e_p));
            }
        }
        s.push_str("\n## Provenance\n\n");
        let p = &self.provenance;
        s.push_str(&format!(
            "- bench-suite {}; commit {}; {}; target {}\n",
            p.crate_version, p.git_commit, p.rustc, p.target
        ));
        for (name, sha) in &p.fixtures {
            s.push_str(&format!("- fixture {name}: sha256 {sha}\n"));
        }
        s.push_str(&format!(
            "- LWPR prediction cutoff {} (sensitivity row {}); Eq. 12 weights at {} (sensitivity row {}); Eq. 9 distance in {} units (sensitivity rows {})\n",
            self.choices.lwpr_cutoff,
            self.choices.lwpr_sensitivity_cutoff,
            self.choices.eq12_weights,
            self.choices.eq12_sensitivity_weights,
            self.choices.eq9_distance,
            self.choices.eq9_sensitivity_distance
        ));
        s.push_str(&format!(
            "- seeds: demonstrations {:?}; executions {:?}\n- every hyperparameter and plant parameter: see `table1.json` (`provenance.config`)\n",
            p.seeds.demonstrations, p.seeds.executions
        ));
        s
    }
}
