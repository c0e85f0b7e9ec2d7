//! The parameter values that are choices rather than numbers: the row order of an
//! incremental fit and LWR's centre placement (below the parameter tables, which give them
//! as [`crate::ParamValue`]s).

use serde::{Deserialize, Serialize};

/// How the front ends name the seed of a fit's randomness (a shuffled order's, k-means++'s
/// centres'): a part of a choice, so no key type names it.
pub const SEED_PARAM: &str = "seed";

/// The order in which a fit presents the rows in each epoch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FitOrder {
    /// Rows 0, 1, …, n − 1 in every epoch.
    File,
    /// Every epoch a fresh uniformly random permutation, drawn from ChaCha8 seeded with
    /// `seed` on stream `stream` (one generator for the whole fit).
    Shuffled {
        /// The ChaCha8 seed (`seed_from_u64`).
        seed: u64,
        /// The ChaCha8 stream (`set_stream`), e.g. an axis index.
        stream: u64,
    },
}

/// Where the receptive-field centres go.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Centres {
    /// Seeded k-means++ on the standardized training inputs (ChaCha8 stream of `seed`),
    /// refined by Lloyd iterations; the default for plain data sets. With fewer distinct
    /// input rows than `fields`, one centre per distinct row.
    KMeansPlusPlus {
        /// Seed of the ChaCha8 generator.
        seed: u64,
    },
    /// Equal arc-length spacing along one or more sequences of raw-unit input rows, measured
    /// in z-units; arc length accumulates within each sequence (no jumps between sequences);
    /// both ends of the whole length included; centres closer than 1e-9 merged.
    ArcLength {
        /// Sequences of rows, each row one raw input vector (p values).
        sequences: Vec<Vec<Vec<f64>>>,
    },
    /// These centres, in raw units, standardized by the model's standardizer (`fields` is
    /// ignored: one receptive field per row).
    Explicit {
        /// Rows of p raw input values.
        raw: Vec<Vec<f64>>,
    },
}

impl Default for Centres {
    fn default() -> Self {
        Centres::KMeansPlusPlus { seed: 0 }
    }
}
