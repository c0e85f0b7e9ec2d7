//! Every statement the paper makes about Table 1 and the movements M1–M4, as a predicate
//! over a table of scores.
//!
//! Each claim carries its section and a short quotation. Where the paper says "almost the
//! same" or "similar", the predicate compares the largest to the smallest error with a
//! tolerance fixed from the paper's own Table 1 ([`ALMOST_SAME`], [`SIMILAR`]); "in
//! overall" is the geometric mean of a method's two errors in a case ([`overall`]). A
//! claim evaluates to `Some(holds)` when the table has every value it needs and `None`
//! otherwise (the paper's Table 1 has no M1–M4 values and no trajectories); the values it
//! read come back with it, so a reader can check the verdict. Claims are judged on the
//! paper's four methods only.

use serde::{Deserialize, Serialize};

use crate::paper::PAPER_METHODS;

/// "Almost the same performance": largest / smallest error ≤ 1.2. The paper says so of
/// TC1's E_p (0.1398 / 0.1244 = 1.124) and TC3's E_p (0.0374 / 0.0332 = 1.127); the
/// tolerance is the larger of the two rounded up to one decimal, fixed before any of our
/// figures were compared with it.
pub const ALMOST_SAME: f64 = 1.2;

/// "Similar performance": larger / smaller error ≤ 2. The paper says so of DLWR and GWDL
/// in TC2's E_n (0.0059 / 0.0033 = 1.79); rounded up to the next whole number. Every pair
/// the paper calls different in E_n (TC1: GWDL against the others) is 3.5 or more apart.
pub const SIMILAR: f64 = 2.0;

/// What a claim reads from a table cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ClaimQuantity {
    /// Eq. 16 on axis n (m²).
    En,
    /// Eq. 16 on axis p (m²).
    Ep,
    /// Eq. 16 on axis n against demonstration 3's depth `x_n^(3)` instead of the desired
    /// one (m²): how closely the executed depth follows the reference demonstration.
    EnToDemo3,
    /// Eq. 16 between the case's desired depth and `x_n^(3)` (m²; the same for every
    /// method): the gap a "close approximation" of `x_n^(3)` is measured against.
    DesiredToDemo3,
}

impl ClaimQuantity {
    /// Every quantity.
    pub const ALL: [ClaimQuantity; 4] = [
        ClaimQuantity::En,
        ClaimQuantity::Ep,
        ClaimQuantity::EnToDemo3,
        ClaimQuantity::DesiredToDemo3,
    ];

    /// Its name in the evidence of a verdict.
    pub fn name(self) -> &'static str {
        match self {
            ClaimQuantity::En => "E_n",
            ClaimQuantity::Ep => "E_p",
            ClaimQuantity::EnToDemo3 => "E_n to x_n^(3)",
            ClaimQuantity::DesiredToDemo3 => "E of x_n desired to x_n^(3)",
        }
    }
}

/// A table the claims can be judged on.
pub trait ClaimTable {
    /// The value of `quantity` for `method` in `case`, if the table has it.
    fn value(&self, case: &str, method: &str, quantity: ClaimQuantity) -> Option<f64>;
}

/// A table given as `lookup(case, method) -> (E_n, E_p)`, without trajectories.
pub struct ErrorTable<F: Fn(&str, &str) -> Option<(f64, f64)>>(pub F);

impl<F: Fn(&str, &str) -> Option<(f64, f64)>> ClaimTable for ErrorTable<F> {
    fn value(&self, case: &str, method: &str, quantity: ClaimQuantity) -> Option<f64> {
        let (e_n, e_p) = (self.0)(case, method)?;
        match quantity {
            ClaimQuantity::En => Some(e_n),
            ClaimQuantity::Ep => Some(e_p),
            ClaimQuantity::EnToDemo3 | ClaimQuantity::DesiredToDemo3 => None,
        }
    }
}

/// One claim of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Claim {
    /// Short identifier.
    pub id: &'static str,
    /// Where the paper says it.
    pub section: &'static str,
    /// The paper's words (shortened).
    pub quote: &'static str,
    /// The predicate that encodes it.
    pub predicate: &'static str,
}

/// One table cell a claim read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evidence {
    /// Test case.
    pub case: String,
    /// Method.
    pub method: String,
    /// What was read.
    #[serde(deserialize_with = "crate::map_tasks::known_name")]
    pub quantity: crate::map_tasks::SuiteName,
    /// The value (m²).
    pub value: f64,
}

/// A claim's verdict on one table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimResult {
    /// Claim identifier.
    #[serde(deserialize_with = "crate::map_tasks::known_name")]
    pub id: crate::map_tasks::SuiteName,
    /// Whether it holds; `None` when the table lacks a value it needs.
    pub holds: Option<bool>,
    /// The values it read.
    pub evidence: Vec<Evidence>,
}

const fn claim(
    id: &'static str,
    section: &'static str,
    quote: &'static str,
    predicate: &'static str,
) -> Claim {
    Claim { id, section, quote, predicate }
}

/// Every claim, in the paper's order.
pub const CLAIMS: [Claim; 17] = [
    claim(
        "tc1-gwdl-best-n",
        "5.3.1",
        "GWDL achieves accurate execution of the desired normal trajectory x_(n) while LWR, DLWR and LWPR exhibit lower performance",
        "TC1: E_n(GWDL) < E_n of each other method",
    ),
    claim(
        "tc1-p-almost-same",
        "5.3.1",
        "all the methods exhibit almost the same performance in the parallel direction",
        "TC1: max E_p / min E_p ≤ 1.2",
    ),
    claim(
        "tc1-p-above-n",
        "5.3.1",
        "the tracking error [in the parallel direction] is observed to be higher than that of the normal direction",
        "TC1: E_p > E_n for each method",
    ),
    claim(
        "tc2-dlwr-gwdl-similar-n",
        "5.3.2",
        "DLWR and GWDL have similar performance in the normal direction",
        "TC2: max / min of E_n(DLWR), E_n(GWDL) ≤ 2",
    ),
    claim(
        "tc2-dlwr-gwdl-beat-n",
        "5.3.2",
        "[DLWR and GWDL] outperform LWR and LWPR",
        "TC2: E_n of DLWR and of GWDL < E_n of LWR and of LWPR",
    ),
    claim(
        "tc2-lwr-lwpr-worse-both",
        "5.3.2",
        "LWPR and LWR exhibit lower performance in both directions of movement",
        "TC2: E_n and E_p of LWR and of LWPR > those of DLWR and of GWDL",
    ),
    claim(
        "tc2-lwpr-follows-demo3",
        "5.3.2",
        "the generalized position by LWPR closely approximates the demonstrated trajectory x_(n)^(3)",
        "TC2: LWPR's executed depth is within half the desired depth's RMS distance of x_n^(3): 4·E(x_n,LWPR to x_n^(3)) < E(x_n desired to x_n^(3))",
    ),
    claim(
        "interpolation-easier-n",
        "5.3.2, 6",
        "extrapolation is harder than interpolation; Interpolation is observed to be an easier task than extrapolation for all the tested methods",
        "E_n(TC1) < E_n(TC2) for each method (TC2 extrapolates the normal motion)",
    ),
    claim(
        "interpolation-easier-p",
        "6",
        "Interpolation is observed to be an easier task than extrapolation for all the tested methods",
        "E_p(TC1) < E_p(TC3) for each method (TC3 extrapolates the parallel motion)",
    ),
    claim(
        "tc3-gwdl-best-n",
        "5.3.3",
        "GWDL outperforms the other methods in the normal direction of movement",
        "TC3: E_n(GWDL) < E_n of each other method",
    ),
    claim(
        "tc3-lwr-worst-n",
        "5.3.3",
        "LWR exhibits the lowest performance in the normal direction",
        "TC3: E_n(LWR) > E_n of each other method",
    ),
    claim(
        "tc3-p-almost-same",
        "5.3.3",
        "In the parallel direction, we observe that all the methods exhibit almost the same performance",
        "TC3: max E_p / min E_p ≤ 1.2",
    ),
    claim(
        "tc3-n-above-tc1",
        "5.3.3",
        "all the methods exhibit higher normal tracking error compared to the error of the test case 1",
        "E_n(TC3) > E_n(TC1) for each method",
    ),
    claim(
        "gwdl-overall-best",
        "5.3.4, 6",
        "the GWDL approach performs in overall most successfully; GWDL in overall outperforms DLWR, LWR and LWPR both in interpolation and extrapolation cases",
        "in TC1, TC2 and TC3: √(E_n·E_p) of GWDL < that of each other method",
    ),
    claim(
        "dlwr-overall-below-gwdl",
        "5.3.4",
        "DLWR exhibits in overall lower performance than GWDL",
        "in TC1, TC2 and TC3: √(E_n·E_p) of DLWR > that of GWDL",
    ),
    claim(
        "m-gwdl-p-less-efficient",
        "5.3.5",
        "GWDL efficiently generalizes to new normal movements while its generalization in the parallel direction exhibits lower efficiency",
        "M1–M4: E_p(GWDL) > E_n(GWDL) in each",
    ),
    claim(
        "m-interpolation-exceeds-extrapolation",
        "5.3.5",
        "We also observe that interpolation exceeds extrapolation performance",
        "GWDL: E_n of M1 and of M2 < E_n of M3 and of M4",
    ),
];

/// The "in overall" figure of a method in a case: `√(E_n·E_p)`, which weighs a factor in
/// either error the same whatever the axes' scales (the paper's E_p are 10–300 times its
/// E_n).
pub fn overall(e_n: f64, e_p: f64) -> f64 {
    (e_n * e_p).sqrt()
}

struct Reader<'a, T: ClaimTable + ?Sized> {
    table: &'a T,
    evidence: Vec<Evidence>,
    missing: bool,
}

impl<T: ClaimTable + ?Sized> Reader<'_, T> {
    fn get(&mut self, case: &str, method: &str, q: ClaimQuantity) -> f64 {
        match self.table.value(case, method, q) {
            Some(value) => {
                self.evidence.push(Evidence {
                    case: case.into(),
                    method: method.into(),
                    quantity: q.name(),
                    value,
                });
                value
            }
            None => {
                self.missing = true;
                f64::NAN
            }
        }
    }

    /// Every method's value, read in the paper's column order.
    fn all(&mut self, case: &str, q: ClaimQuantity) -> Vec<(&'static str, f64)> {
        PAPER_METHODS.iter().map(|m| (*m, self.get(case, m, q))).collect()
    }

    fn overall(&mut self, case: &str, method: &str) -> f64 {
        overall(
            self.get(case, method, ClaimQuantity::En),
            self.get(case, method, ClaimQuantity::Ep),
        )
    }
}

fn ratio(values: &[f64]) -> f64 {
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    hi / lo
}

fn lowest(values: &[(&str, f64)], who: &str) -> bool {
    let own = values.iter().find(|(m, _)| *m == who).map_or(f64::NAN, |v| v.1);
    values.iter().filter(|(m, _)| *m != who).all(|(_, v)| own < *v)
}

fn highest(values: &[(&str, f64)], who: &str) -> bool {
    let own = values.iter().find(|(m, _)| *m == who).map_or(f64::NAN, |v| v.1);
    values.iter().filter(|(m, _)| *m != who).all(|(_, v)| own > *v)
}

fn verdict<T: ClaimTable + ?Sized>(id: &str, r: &mut Reader<'_, T>) -> bool {
    use ClaimQuantity::{DesiredToDemo3, En, EnToDemo3, Ep};
    let each = |r: &mut Reader<'_, T>, f: &dyn Fn(&mut Reader<'_, T>, &str) -> bool| {
        // Every method is read before the verdict, so the evidence is complete.
        let v: Vec<bool> = PAPER_METHODS.iter().map(|m| f(r, m)).collect();
        v.into_iter().all(|b| b)
    };
    match id {
        "tc1-gwdl-best-n" => lowest(&r.all("TC1", En), "GWDL"),
        "tc1-p-almost-same" => {
            ratio(&r.all("TC1", Ep).iter().map(|v| v.1).collect::<Vec<_>>()) <= ALMOST_SAME
        }
        "tc1-p-above-n" => each(r, &|r, m| r.get("TC1", m, Ep) > r.get("TC1", m, En)),
        "tc2-dlwr-gwdl-similar-n" => {
            ratio(&[r.get("TC2", "DLWR", En), r.get("TC2", "GWDL", En)]) <= SIMILAR
        }
        "tc2-dlwr-gwdl-beat-n" => {
            let better = [r.get("TC2", "DLWR", En), r.get("TC2", "GWDL", En)];
            let worse = [r.get("TC2", "LWR", En), r.get("TC2", "LWPR", En)];
            better.iter().all(|b| worse.iter().all(|w| b < w))
        }
        "tc2-lwr-lwpr-worse-both" => [En, Ep]
            .map(|q| {
                let worse = [r.get("TC2", "LWR", q), r.get("TC2", "LWPR", q)];
                let better = [r.get("TC2", "DLWR", q), r.get("TC2", "GWDL", q)];
                worse.iter().all(|w| better.iter().all(|b| w > b))
            })
            .iter()
            .all(|b| *b),
        "tc2-lwpr-follows-demo3" => {
            4.0 * r.get("TC2", "LWPR", EnToDemo3) < r.get("TC2", "LWPR", DesiredToDemo3)
        }
        "interpolation-easier-n" => each(r, &|r, m| r.get("TC1", m, En) < r.get("TC2", m, En)),
        "interpolation-easier-p" => each(r, &|r, m| r.get("TC1", m, Ep) < r.get("TC3", m, Ep)),
        "tc3-gwdl-best-n" => lowest(&r.all("TC3", En), "GWDL"),
        "tc3-lwr-worst-n" => highest(&r.all("TC3", En), "LWR"),
        "tc3-p-almost-same" => {
            ratio(&r.all("TC3", Ep).iter().map(|v| v.1).collect::<Vec<_>>()) <= ALMOST_SAME
        }
        "tc3-n-above-tc1" => each(r, &|r, m| r.get("TC3", m, En) > r.get("TC1", m, En)),
        "gwdl-overall-best" => ["TC1", "TC2", "TC3"]
            .map(|case| {
                let v: Vec<(&str, f64)> =
                    PAPER_METHODS.iter().map(|m| (*m, r.overall(case, m))).collect();
                lowest(&v, "GWDL")
            })
            .iter()
            .all(|b| *b),
        "dlwr-overall-below-gwdl" => ["TC1", "TC2", "TC3"]
            .map(|case| r.overall(case, "DLWR") > r.overall(case, "GWDL"))
            .iter()
            .all(|b| *b),
        "m-gwdl-p-less-efficient" => ["M1", "M2", "M3", "M4"]
            .map(|case| r.get(case, "GWDL", Ep) > r.get(case, "GWDL", En))
            .iter()
            .all(|b| *b),
        "m-interpolation-exceeds-extrapolation" => {
            let inter = [r.get("M1", "GWDL", En), r.get("M2", "GWDL", En)];
            let extra = [r.get("M3", "GWDL", En), r.get("M4", "GWDL", En)];
            inter.iter().all(|i| extra.iter().all(|e| i < e))
        }
        _ => false,
    }
}

/// Evaluates every claim of [`CLAIMS`] on `table`.
pub fn evaluate_claims<T: ClaimTable + ?Sized>(table: &T) -> Vec<ClaimResult> {
    CLAIMS
        .iter()
        .map(|c| {
            let mut r = Reader { table, evidence: Vec::new(), missing: false };
            let holds = verdict(c.id, &mut r);
            ClaimResult {
                id: c.id,
                holds: if r.missing { None } else { Some(holds) },
                evidence: r.evidence,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::paper_value;

    /// What a careful reader of the paper's Table 1 finds for each statement.
    const ON_THE_PAPERS_TABLE: [(&str, Option<bool>); 17] = [
        ("tc1-gwdl-best-n", Some(true)),
        ("tc1-p-almost-same", Some(true)),
        ("tc1-p-above-n", Some(true)),
        ("tc2-dlwr-gwdl-similar-n", Some(true)),
        ("tc2-dlwr-gwdl-beat-n", Some(true)),
        ("tc2-lwr-lwpr-worse-both", Some(true)),
        // Table 1 holds no trajectories.
        ("tc2-lwpr-follows-demo3", None),
        ("interpolation-easier-n", Some(true)),
        // TC3 extrapolates p, yet every method's E_p there (0.033–0.037) is below TC1's
        // (0.124–0.140).
        ("interpolation-easier-p", Some(false)),
        ("tc3-gwdl-best-n", Some(true)),
        ("tc3-lwr-worst-n", Some(true)),
        ("tc3-p-almost-same", Some(true)),
        // DLWR: 0.0025 in TC3 against 0.0027 in TC1.
        ("tc3-n-above-tc1", Some(false)),
        ("gwdl-overall-best", Some(true)),
        ("dlwr-overall-below-gwdl", Some(true)),
        // Table 1 has no M1–M4 values.
        ("m-gwdl-p-less-efficient", None),
        ("m-interpolation-exceeds-extrapolation", None),
    ];

    #[test]
    fn verdicts_on_the_papers_own_table() {
        let results = evaluate_claims(&ErrorTable(paper_value));
        let got: Vec<(&str, Option<bool>)> = results.iter().map(|r| (r.id, r.holds)).collect();
        assert_eq!(got, ON_THE_PAPERS_TABLE);
    }

    #[test]
    fn the_tolerances_cover_the_papers_own_wording_and_no_more() {
        // The spreads the paper calls "almost the same" and "similar" pass; the TC1 E_n
        // spread it calls different (0.0027 against 0.0004) fails either tolerance.
        assert!(ratio(&[0.1244, 0.1310, 0.1283, 0.1398]) <= ALMOST_SAME);
        assert!(ratio(&[0.0332, 0.0356, 0.0361, 0.0374]) <= ALMOST_SAME);
        assert!(ratio(&[0.0059, 0.0033]) <= SIMILAR);
        assert!(ratio(&[0.0014, 0.0004]) > SIMILAR);
    }

    #[test]
    fn a_claim_fails_when_the_numbers_say_so() {
        // Swap GWDL and LWPR in TC1: GWDL is then no longer lowest in n.
        let swapped = |case: &str, method: &str| {
            let m = match (case, method) {
                ("TC1", "GWDL") => "LWPR",
                ("TC1", "LWPR") => "GWDL",
                _ => method,
            };
            paper_value(case, m)
        };
        let r = evaluate_claims(&ErrorTable(swapped));
        assert_eq!(r[0].holds, Some(false));
        assert_eq!(r[2].holds, Some(true));
        assert_eq!(r[0].evidence.len(), 4);
    }
}
