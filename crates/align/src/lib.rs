//! Dependent multidimensional dynamic time warping (DTW), LB_Keogh, and the alignment of
//! K demonstrations onto one common timeline (the paper's Section 5.2.1, after Keogh &
//! Ratanamahatana 2005).
//!
//! The DTW core knows time series, not robots: a series is a row-major n × c slice
//! (`s[i * c + k]` is channel k at step i).
//!
//! # Convention
//!
//! Local cost `cost(i, j) = Σ_k w_k (a[i,k] − b[j,k])²` (all channels together: the
//! *dependent* multidimensional DTW); recursion
//! `D(i,j) = cost(i,j) + min(D(i−1,j−1), D(i−1,j), D(i,j−1))` (symmetric1) with
//! `D(0,0) = cost(0,0)`; [`Alignment::cost`] is `D(n−1,m−1)` and the distance is its
//! square root. This is what dtaidistance (`dtw_ndim.distance`) and tslearn (`dtw`)
//! compute. dtw-python's defaults differ: Euclidean (not squared) local distance, the
//! symmetric2 step pattern (diagonal steps count twice) and no square root; to get our
//! number from it, call `dtw(x, y, dist_method="sqeuclidean", step_pattern=symmetric1)`
//! and take the square root of `.distance`.
//!
//! Sakoe–Chiba band of half-width w ([`DtwOptions::band`]), widened by |n − m| on the
//! longer side so a path always exists: `−w − max(0, n−m) ≤ j − i ≤ w + max(0, m−n)`.
//! Only band cells are visited and stored. Ties on the way back: diagonal first, then
//! (i−1, j), then (i, j−1).
//!
//! ```
//! use forcegen::align::{DtwOptions, Normalization};
//! // Two channels; b is a with its second sample repeated.
//! let a = [0.0, 10.0, 1.0, 20.0, 2.0, 30.0];
//! let b = [0.0, 10.0, 1.0, 20.0, 1.0, 20.0, 2.0, 30.0];
//! let al = forcegen::align::dtw(&a, &b, 2, &DtwOptions::default())?;
//! assert_eq!(al.distance, 0.0);
//! assert_eq!(al.path, [(0, 0), (1, 1), (1, 2), (2, 3)]);
//! let opts = DtwOptions { band: Some(0), normalization: Normalization::PerSeries, ..Default::default() };
//! assert!(forcegen::align::dtw_distance(&a, &b, 2, &opts)?.is_some());
//! # Ok::<(), forcegen::align::Error>(())
//! ```

mod demos;
mod dtw;
mod error;
mod kernel;
mod lb;
mod pipeline;
mod series;

pub use demos::{
    AlignChannels, AlignOptions, Aligned, AlignedReference, AlignmentProgress, Reference,
    align_demonstrations, align_demonstrations_with_progress, estimate_alignment,
    warp_to_reference,
};
pub use dtw::{
    Alignment, Cost, DEFAULT_MAX_CELLS, DEFAULT_MAX_PATH_BYTES, DtwOptions, ResourceLimits,
    band_cells, dtw, dtw_distance, dtw_distance_parallel, dtw_parallel,
};
pub use error::{Error, Result};
pub use lb::lb_keogh;
pub use series::{CONSTANT_REL, Normalization};
