//! The rows of the table: the paper's four methods, three reference rows, four
//! sensitivity rows that vary one recorded choice of a paper method, and one that swaps
//! LWPR's learner for its predecessor RFWR.

use generalize::Method;
use serde::{Deserialize, Serialize};

/// One row of Table 1: a way of producing a force profile for a desired trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Row {
    /// LWR on the demonstrations (paper column).
    Lwr,
    /// DLWR, Section 4.2 (paper column), Eq. 12 read as recorded in decision 0021.
    Dlwr,
    /// LWPR on the demonstrations (paper column), with the prediction cutoff of decision
    /// 0020.
    Lwpr,
    /// GWDL, Section 4.1 (paper column).
    Gwdl,
    /// Linear regression on the demonstrations (reference row).
    Lr,
    /// Discrete-exact inverse dynamics of the plant along x_d (reference row; the floor).
    Oracle,
    /// Demonstration 3's logged actor force, sample for sample (reference row).
    Replay,
    /// LWPR with the other prediction cutoff (sensitivity row of [`Row::Lwpr`]).
    LwprOtherCutoff,
    /// DLWR with the other reading of Eq. 12 (sensitivity row of [`Row::Dlwr`]).
    DlwrOtherEq12,
    /// RFWR (its metric adapted) in place of LWPR, everything else of the LWPR column kept
    /// (sensitivity row of [`Row::Lwpr`]; fitted by `rfwr_row`, not by a
    /// `generalize::Method`).
    Rfwr,
    /// DLWR with Eq. 9's distance in z-units of the training inputs instead of raw units
    /// (sensitivity row of [`Row::Dlwr`], decision 0076).
    DlwrStandardizedEq9,
    /// GWDL with Eq. 9's distance in z-units (sensitivity row of [`Row::Gwdl`], decision
    /// 0076).
    GwdlStandardizedEq9,
}

/// Every row, in table order.
pub const ROWS: [Row; 12] = [
    Row::Lwr,
    Row::Dlwr,
    Row::Lwpr,
    Row::Gwdl,
    Row::Lr,
    Row::Oracle,
    Row::Replay,
    Row::LwprOtherCutoff,
    Row::DlwrOtherEq12,
    Row::Rfwr,
    Row::DlwrStandardizedEq9,
    Row::GwdlStandardizedEq9,
];

impl Row {
    /// The name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            Row::Lwr => "LWR",
            Row::Dlwr => "DLWR",
            Row::Lwpr => "LWPR",
            Row::Gwdl => "GWDL",
            Row::Lr => "LR",
            Row::Oracle => "ORACLE",
            Row::Replay => "REPLAY",
            Row::LwprOtherCutoff => "LWPR-cutoff-0.001",
            Row::DlwrOtherEq12 => "DLWR-Eq12-at-query",
            Row::Rfwr => "RFWR",
            Row::DlwrStandardizedEq9 => "DLWR-Eq9-standardized",
            Row::GwdlStandardizedEq9 => "GWDL-Eq9-standardized",
        }
    }

    /// The learning method of `generalize` behind the row, if it is one (RFWR is not).
    pub fn method(self) -> Option<Method> {
        match self {
            Row::Lwr => Some(Method::Lwr),
            Row::Dlwr | Row::DlwrOtherEq12 | Row::DlwrStandardizedEq9 => Some(Method::Dlwr),
            Row::Lwpr | Row::LwprOtherCutoff => Some(Method::Lwpr),
            Row::Gwdl | Row::GwdlStandardizedEq9 => Some(Method::Gwdl),
            Row::Lr => Some(Method::Lr),
            Row::Oracle | Row::Replay | Row::Rfwr => None,
        }
    }

    /// Whether the row is one of the paper's four columns (the rows claims are judged on).
    pub fn is_paper_method(self) -> bool {
        matches!(self, Row::Lwr | Row::Dlwr | Row::Lwpr | Row::Gwdl)
    }

    /// For a sensitivity row, the paper column whose recorded choice it varies.
    pub fn sensitivity_of(self) -> Option<Row> {
        match self {
            Row::LwprOtherCutoff | Row::Rfwr => Some(Row::Lwpr),
            Row::DlwrOtherEq12 | Row::DlwrStandardizedEq9 => Some(Row::Dlwr),
            Row::GwdlStandardizedEq9 => Some(Row::Gwdl),
            _ => None,
        }
    }

    /// Whether the row has a fit of its own (the Eq. 12 row reuses DLWR's; the Eq. 9 rows
    /// search their own average paths, so they are fitted with their metric).
    pub fn has_own_fit(self) -> bool {
        self.method().is_some() && self != Row::DlwrOtherEq12
    }
}

impl Row {
    /// Eq. 9's distance units in the row's fit: z-units in the Eq. 9 sensitivity rows,
    /// raw units (the paper's reading, decision 0076) everywhere else.
    pub fn nearest_metric(self) -> generalize::NearestMetric {
        match self {
            Row::DlwrStandardizedEq9 | Row::GwdlStandardizedEq9 => {
                generalize::NearestMetric::Standardized
            }
            _ => generalize::NearestMetric::Raw,
        }
    }

    /// Whether the figures draw the row. The rows added after the figures (RFWR, the Eq. 9
    /// rows) are in the tables only, so that a figure keeps a readable number of curves.
    pub fn in_figures(self) -> bool {
        !matches!(self, Row::Rfwr | Row::DlwrStandardizedEq9 | Row::GwdlStandardizedEq9)
    }
}
