//! The claims map as text and figures: `results/map/map.{json,md}`, `map.svg` (claims ×
//! configurations) and `methods.svg` (which method to pick per configuration and axis).
//! The SVG is written directly (rectangles and text), in a fixed order, so two runs give
//! the same bytes.

use std::fmt::Write as _;

use crate::claims::CLAIMS;
use crate::map::{ClaimsMap, MapCell, PICKABLE, paper_score};
use crate::report::Summary;
use crate::text::sci;

/// The opening of a `w` × `h` SVG figure on a white ground.
fn svg_open(w: f64, h: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
         font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>"
    );
    s
}

/// A configuration's name over its column (centred at `x`, above `top`), rotated.
fn column_label(s: &mut String, x: f64, top: f64, name: &str) {
    let _ = writeln!(
        s,
        "<text x=\"{x}\" y=\"{}\" transform=\"rotate(-40 {x} {})\">{}</text>",
        top - 8.0,
        top - 8.0,
        escape(name)
    );
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// White (share 0) to green (share 1) through pale yellow; grey when nothing was
/// evaluated.
fn share_colour(held: u32, of: u32) -> String {
    if of == 0 {
        return "#d0d0d0".into();
    }
    let s = f64::from(held) / f64::from(of);
    let mix = |a: f64, b: f64| (a + (b - a) * s).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(250.0, 30.0), mix(235.0, 150.0), mix(225.0, 60.0))
}

fn method_colour(method: &str) -> &'static str {
    match method {
        "LWR" => "#00aaaa",
        "DLWR" => "#f08c00",
        "LWPR" => "#d21e1e",
        "GWDL" => "#c800c8",
        "LR" => "#787878",
        _ => "#d0d0d0",
    }
}

impl ClaimsMap {
    /// The JSON form (pretty, one trailing newline).
    pub fn to_json(&self) -> String {
        crate::text::pretty_json(self)
    }

    fn held(&self, id: &str, configuration: &str) -> (u32, u32) {
        self.claims
            .iter()
            .find(|c| c.id == id && c.configuration == configuration)
            .map_or((0, 0), |c| (c.held, c.of))
    }

    /// The median over the sets of one configuration's cell.
    fn median(&self, configuration: &str, case: &str, row: &str, pick: fn(&MapCell) -> f64) -> f64 {
        let v: Vec<f64> = self
            .cells
            .iter()
            .filter(|c| c.configuration == configuration && c.case == case && c.row == row)
            .map(pick)
            .collect();
        Summary::of(&v).map_or(f64::NAN, |s| s.median)
    }

    /// The Markdown form: the configurations, the claims × configurations counts, the
    /// method to pick, the paper-nearest plant and each configuration's Table 1 (medians
    /// over its sets).
    pub fn to_markdown(&self) -> String {
        let mut s = String::from("# The paper's claims over a family of plants\n\n");
        let k = self.provenance.sets;
        let _ = writeln!(
            s,
            "{} configurations × {k} demonstration sets (set j: seeds 20150 + 100·j + 1…3, the \
             same in every configuration; set 0 of `default` is `fixtures/`). Ideal sensors.\n",
            self.configurations.len()
        );
        s.push_str("## Configurations\n\n| configuration | differs from the default plant | sets failing the acceptance checks |\n|---|---|---|\n");
        for c in &self.configurations {
            let differs = if c.differs.is_empty() { "—".into() } else { c.differs.join(", ") };
            let failed: Vec<String> =
                c.sets.iter().filter(|s| !s.accepted).map(|s| s.set.to_string()).collect();
            let failed = if failed.is_empty() { "none".to_string() } else { failed.join(", ") };
            let _ = writeln!(
                s,
                "| {} | {} | {} of {}: {} |",
                c.name,
                escape(&differs),
                c.rejected,
                c.sets.len(),
                failed
            );
        }
        s.push_str("\n## Claims: sets in which each holds (primary rows)\n\n| claim |");
        for c in &self.configurations {
            let _ = write!(s, " {} |", c.name);
        }
        s.push_str("\n|---|");
        for _ in &self.configurations {
            s.push_str("---|");
        }
        s.push('\n');
        for claim in &CLAIMS {
            let _ = write!(s, "| {} |", claim.id);
            for c in &self.configurations {
                let (held, of) = self.held(claim.id, &c.name);
                if of == 0 {
                    s.push_str(" – |");
                } else {
                    let _ = write!(s, " {held}/{of} |");
                }
            }
            s.push('\n');
        }
        s.push_str("\n## Which method to pick: lowest median E over the sets and TC1–TC3, M2–M4\n\n| configuration | axis | pick |");
        for r in PICKABLE {
            let _ = write!(s, " {} |", r.name());
        }
        s.push_str("\n|---|---|---|");
        for _ in PICKABLE {
            s.push_str("---|");
        }
        s.push('\n');
        for m in &self.methods {
            let _ = write!(s, "| {} | {} | {} |", m.configuration, m.axis, m.method);
            for (_, v) in &m.medians {
                let _ = write!(s, " {} |", sci(*v));
            }
            s.push('\n');
        }
        if let Some(n) = &self.paper_nearest {
            let _ = writeln!(
                s,
                "\n## The paper-nearest plant\n\nSearch: {} over {} configurations, each scored on \
                 set {}'s TC1–TC3 by the mean |log10(ours/paper)| over the paper's 24 cells; the \
                 methods keep their defaults. Found: {} — score {:.4} against the default plant's \
                 {:.4}.\n",
                n.method,
                n.budget,
                n.set,
                escape(&crate::map::differences(&n.params).join(", ")),
                n.score,
                n.default_score
            );
            s.push_str("| case | method | E_n nearest | E_n default | E_n paper | E_p nearest | E_p default | E_p paper |\n|---|---|---|---|---|---|---|---|\n");
            for (a, b) in n.table1.iter().zip(&n.default_table1) {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} | {} |",
                    a.case,
                    a.method,
                    sci(a.e_n),
                    sci(b.e_n),
                    a.paper_e_n,
                    sci(a.e_p),
                    sci(b.e_p),
                    a.paper_e_p
                );
            }
            let _ = writeln!(
                s,
                "\n(check: the scores recomputed from these cells are {:.4} and {:.4})",
                paper_score(&n.table1),
                paper_score(&n.default_table1)
            );
        }
        s.push_str("\n## Table 1 per configuration (median over the sets; E in m²)\n");
        let rows: Vec<&str> = crate::rows::ROWS.iter().map(|r| r.name()).collect();
        for c in &self.configurations {
            let _ = writeln!(s, "\n### {}\n", c.name);
            s.push_str("| row | TC1 E_n | TC1 E_p | TC2 E_n | TC2 E_p | TC3 E_n | TC3 E_p |\n|---|---|---|---|---|---|---|\n");
            for row in &rows {
                let _ = write!(s, "| {row} |");
                for case in ["TC1", "TC2", "TC3"] {
                    let _ = write!(
                        s,
                        " {} | {} |",
                        sci(self.median(&c.name, case, row, |c| c.e_n)),
                        sci(self.median(&c.name, case, row, |c| c.e_p))
                    );
                }
                s.push('\n');
            }
        }
        s
    }

    /// `map.svg`: claims (rows) × configurations (columns), each cell coloured by the share
    /// of sets in which the claim holds and labelled held/of.
    pub fn map_svg(&self) -> String {
        let (left, top, cw, ch) = (300.0, 150.0, 90.0, 24.0);
        let ncol = self.configurations.len() as f64;
        let (w, h) = (left + cw * ncol + 20.0, top + ch * CLAIMS.len() as f64 + 40.0);
        let mut s = svg_open(w, h);
        let _ = writeln!(
            s,
            "<text x=\"10\" y=\"20\" font-size=\"14\">Share of {} demonstration sets in which each \
             claim holds (primary rows)</text>",
            self.provenance.sets
        );
        for (j, c) in self.configurations.iter().enumerate() {
            let x = left + cw * j as f64 + cw / 2.0;
            column_label(&mut s, x, top, &c.name);
        }
        for (i, claim) in CLAIMS.iter().enumerate() {
            let y = top + ch * i as f64;
            let _ = writeln!(
                s,
                "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>",
                left - 6.0,
                y + 16.0,
                claim.id
            );
            for (j, c) in self.configurations.iter().enumerate() {
                let x = left + cw * j as f64;
                let (held, of) = self.held(claim.id, &c.name);
                let label = if of == 0 { "–".to_string() } else { format!("{held}/{of}") };
                let _ = writeln!(
                    s,
                    "<rect x=\"{x}\" y=\"{y}\" width=\"{cw}\" height=\"{ch}\" fill=\"{}\" stroke=\"white\"/>\
                     <text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{label}</text>",
                    share_colour(held, of),
                    x + cw / 2.0,
                    y + 16.0
                );
            }
        }
        s.push_str("</svg>\n");
        s
    }

    /// `methods.svg`: per configuration (columns) and axis (rows), the learned row with the
    /// lowest median E, coloured by method and labelled with its median.
    pub fn methods_svg(&self) -> String {
        let (left, top, cw, ch) = (60.0, 150.0, 110.0, 40.0);
        let ncol = self.configurations.len() as f64;
        let (w, h) = (left + cw * ncol + 20.0, top + 2.0 * ch + 60.0);
        let mut s = svg_open(w, h);
        let _ = writeln!(
            s,
            "<text x=\"10\" y=\"20\" font-size=\"14\">Lowest median E (m², over the sets and TC1–TC3, \
             M2–M4) among LWR, DLWR, LWPR, GWDL, LR</text>"
        );
        for (j, c) in self.configurations.iter().enumerate() {
            let x = left + cw * j as f64 + cw / 2.0;
            column_label(&mut s, x, top, &c.name);
            for (i, axis) in ["n", "p"].iter().enumerate() {
                let y = top + ch * i as f64;
                if j == 0 {
                    let _ = writeln!(
                        s,
                        "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">E_{axis}</text>",
                        left - 6.0,
                        y + 24.0
                    );
                }
                let pick =
                    self.methods.iter().find(|m| m.configuration == c.name && m.axis == *axis);
                let (method, median) = pick.map_or(("", f64::NAN), |m| {
                    (
                        m.method,
                        m.medians.iter().find(|(r, _)| *r == m.method).map_or(f64::NAN, |v| v.1),
                    )
                });
                let x0 = left + cw * j as f64;
                let _ = writeln!(
                    s,
                    "<rect x=\"{x0}\" y=\"{y}\" width=\"{cw}\" height=\"{ch}\" fill=\"{}\" stroke=\"white\"/>\
                     <text x=\"{x}\" y=\"{}\" text-anchor=\"middle\" fill=\"white\">{method}</text>\
                     <text x=\"{x}\" y=\"{}\" text-anchor=\"middle\" fill=\"white\" font-size=\"10\">{}</text>",
                    method_colour(method),
                    y + 17.0,
                    y + 32.0,
                    sci(median)
                );
            }
        }
        s.push_str("</svg>\n");
        s
    }
}
