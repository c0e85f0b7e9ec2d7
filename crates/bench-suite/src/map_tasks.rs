//! The claims map as independent tasks, so that another engine (Python's Ray backend, a
//! cluster scheduler) can run them in other processes and merge them into exactly the map a
//! local run writes.
//!
//! A map is two rounds of tasks. First every point of the paper-nearest search and the
//! default plant's score ([`MapPlan::score_point`]); their results choose the paper-nearest
//! configuration. Then every configuration × demonstration set ([`MapPlan::run_cell`]). Each
//! task is a pure function of the plan and its index, and its result crosses a process
//! boundary as bytes ([`PointScore::to_bytes`], [`SetOutcome::to_bytes`]: postcard, so
//! every `f64` comes back bit for bit). [`MapPlan::assemble`] merges results given in task
//! order; [`crate::map::claims_map`] is the same plan run on this process's threads.
//!
//! ```
//! use forcegen_bench_suite::map::{MapConfig, MapPlan, SetOutcome};
//! use forcegen_bench_suite::SuiteConfig;
//! use forcegen::plant::PlantConfig;
//!
//! let map = MapConfig {
//!     configurations: vec![PlantConfig::preset("near-newtonian")?],
//!     sets: 1,
//!     suite: SuiteConfig::new(""),
//!     search: None,
//! };
//! let plan = MapPlan::new(map)?;
//! // No search: the second round is the whole map. Each cell could run anywhere.
//! let configurations = plan.configurations(&[])?;
//! let outcomes: Vec<SetOutcome> = plan
//!     .cell_tasks(configurations.len())
//!     .into_iter()
//!     .map(|(c, set)| plan.run_cell(&configurations[c], set))
//!     .map(|o| SetOutcome::from_bytes(&o?.to_bytes()))
//!     .collect::<Result<_, _>>()?;
//! let map = plan.assemble(&[], outcomes, "commit".into(), "rustc".into())?;
//! assert_eq!(map.configurations.len(), 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use plant::PlantConfig;
use serde::{Deserialize, Deserializer, Serialize};

use crate::cases::CASES;
use crate::claims::{CLAIMS, ClaimQuantity};
use crate::error::{Error, Result};
use crate::map::{
    ClaimsMap, MapConfig, NearestCell, PaperNearest, SearchConfig, SearchPoint, SetOutcome,
    assemble_map, map_cell, score_point,
};
use crate::rows::ROWS;

/// The first bytes of every task result: the format and its version.
const TASK_MAGIC: &[u8] = b"forcegen-map-task/1\n";

/// A checked map: configurations named uniquely, at least one set.
#[derive(Debug, Clone)]
pub struct MapPlan {
    map: MapConfig,
}

/// One search point's result: its score and the paper's 24 cells of ours, or why the point
/// could not be scored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointScore(pub std::result::Result<(f64, Vec<NearestCell>), String>);

impl MapPlan {
    /// Checks `map` as [`crate::map::claims_map`] does.
    pub fn new(map: MapConfig) -> Result<Self> {
        let mut names = std::collections::BTreeSet::new();
        for c in &map.configurations {
            c.check().map_err(|source| Error::Configuration { name: c.name.clone(), source })?;
            if !names.insert(c.name.clone()) || (map.search.is_some() && c.name == "paper-nearest")
            {
                return Err(Error::DuplicateConfiguration { name: c.name.clone() });
            }
        }
        if map.sets == 0 {
            return Err(Error::NoSets);
        }
        Ok(Self { map })
    }

    /// What is mapped.
    pub fn config(&self) -> &MapConfig {
        &self.map
    }

    /// How many first-round tasks there are: every search point and the default plant's
    /// score, or none without a search.
    pub fn point_tasks(&self) -> usize {
        self.map.search.as_ref().map_or(0, |s| s.points().len() + 1)
    }

    /// First-round task `i`: search point `i`, or the default plant's score for the last.
    pub fn score_point(&self, i: usize) -> PointScore {
        let Some(search) = &self.map.search else {
            return PointScore(Err("this map has no search".into()));
        };
        let points = search.points();
        let config = match points.get(i) {
            Some(p) => SearchConfig::configuration(*p),
            None => PlantConfig::default(),
        };
        PointScore(score_point(&self.map.suite, &config, search.set).map_err(|e| e.to_string()))
    }

    /// The paper-nearest result from every first-round result, in task order.
    pub fn paper_nearest(&self, scores: &[PointScore]) -> Result<Option<PaperNearest>> {
        let Some(search) = &self.map.search else { return Ok(None) };
        let points = search.points();
        if scores.len() != points.len() + 1 {
            return Err(Error::TaskCount {
                what: "search",
                expected: points.len() + 1,
                found: scores.len(),
            });
        }
        let mut best: Option<(f64, PlantConfig, Vec<NearestCell>)> = None;
        let mut evaluated = Vec::with_capacity(points.len());
        for (p, PointScore(result)) in points.iter().zip(scores) {
            let (score, refused) = match result {
                Ok((score, cells)) => {
                    if score.is_finite() && best.as_ref().is_none_or(|b| *score < b.0) {
                        best = Some((*score, SearchConfig::configuration(*p), cells.clone()));
                    }
                    (score.is_finite().then_some(*score), None)
                }
                Err(e) => (None, Some(e.clone())),
            };
            evaluated.push(SearchPoint {
                cutting_exponent: p[0],
                bearing_exponent: p[1],
                coupling_gain: p[2],
                damping: p[3],
                score,
                refused,
            });
        }
        let (score, mut params, table1) = best.ok_or(Error::NoScoredPoint)?;
        params.name = "paper-nearest".into();
        let (default_score, default_table1) =
            scores[points.len()].0.clone().map_err(Error::DefaultNotScored)?;
        Ok(Some(PaperNearest {
            method: "grid",
            budget: points.len(),
            set: search.set,
            params,
            score,
            default_score,
            table1,
            default_table1,
            evaluated,
        }))
    }

    /// The configurations the second round maps: the given ones, then the paper-nearest
    /// one when there is a search.
    pub fn configurations(&self, scores: &[PointScore]) -> Result<Vec<PlantConfig>> {
        let mut out = self.map.configurations.clone();
        if let Some(n) = self.paper_nearest(scores)? {
            out.push(n.params);
        }
        Ok(out)
    }

    /// Second-round tasks over that many configurations, in merge order: (index into the
    /// second round's configurations, set).
    pub fn cell_tasks(&self, configurations: usize) -> Vec<(usize, u32)> {
        let sets = self.map.sets;
        (0..configurations).flat_map(|c| (0..sets).map(move |s| (c, s))).collect()
    }

    /// Second-round task: Table 1 and its claims on set `set` of `config`.
    pub fn run_cell(&self, config: &PlantConfig, set: u32) -> Result<SetOutcome> {
        map_cell(&self.map.suite, config, set)
    }

    /// The map from every first-round result and every second-round outcome, each in task
    /// order.
    pub fn assemble(
        &self,
        scores: &[PointScore],
        outcomes: Vec<SetOutcome>,
        git_commit: String,
        rustc: String,
    ) -> Result<ClaimsMap> {
        let paper_nearest = self.paper_nearest(scores)?;
        let mut configurations = self.map.configurations.clone();
        if let Some(n) = &paper_nearest {
            configurations.push(n.params.clone());
        }
        let expected = configurations.len() * self.map.sets as usize;
        if outcomes.len() != expected {
            return Err(Error::TaskCount { what: "map", expected, found: outcomes.len() });
        }
        Ok(assemble_map(&self.map, &configurations, outcomes, paper_nearest, git_commit, rustc))
    }
}

fn to_bytes(value: &impl Serialize) -> Vec<u8> {
    let mut out = TASK_MAGIC.to_vec();
    // Serializing plain data into a growing Vec cannot fail.
    out.extend(postcard::to_stdvec(value).expect("map task results serialize"));
    out
}

fn from_bytes<T: for<'de> Deserialize<'de>>(bytes: &[u8], what: &'static str) -> Result<T> {
    let body = bytes.strip_prefix(TASK_MAGIC).ok_or(Error::NotATaskResult { what })?;
    postcard::from_bytes(body).map_err(|source| Error::TaskResult { what, source })
}

impl PointScore {
    /// The result as versioned bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        to_bytes(self)
    }

    /// A result from [`PointScore::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        from_bytes(bytes, "search point result")
    }
}

impl SetOutcome {
    /// The outcome as versioned bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        to_bytes(self)
    }

    /// An outcome from [`SetOutcome::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        from_bytes(bytes, "map cell result")
    }
}

/// A name the suite defines: a case, a row, a claim, a quantity.
///
/// Spelled through an alias on purpose: serde's derive borrows every field it sees written
/// as `&str` from the input, which would tie a result to its bytes' lifetime; through the
/// alias, `known_name` maps the name back to the suite's own `&'static str`.
pub type SuiteName = &'static str;

/// The `&'static str` of a name the suite defines (a case, a row, a claim, a quantity, a
/// paper column), for the fields of task results that hold one.
pub(crate) fn known_name<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<SuiteName, D::Error> {
    let s = String::deserialize(d)?;
    CASES
        .iter()
        .map(|c| c.name)
        .chain(ROWS.iter().map(|r| r.name()))
        .chain(CLAIMS.iter().map(|c| c.id))
        .chain(ClaimQuantity::ALL.iter().map(|q| q.name()))
        .find(|n| *n == s)
        .ok_or_else(|| serde::de::Error::custom(format!("unknown name `{s}`")))
}
