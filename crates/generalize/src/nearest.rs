//! The nearest point `s_min` of the average trajectory `s_av` to a query (Eq. 9), found
//! exactly by a branch-and-bound search over a k-d tree of bounding boxes (median splits
//! on the widest coordinate), optionally started from the previous answer ([`Cursor`]).
//!
//! Both searches return the index the exhaustive scan returns ([`AveragePath::nearest_exhaustive`]):
//! the smallest index among the points of least squared distance. Boxes are pruned only
//! when their lower bound is strictly greater than the best distance so far, and the
//! bound is computed with the same rounding direction as the distance (both are sums of
//! rounded squares of rounded differences, and rounding is monotone), so no point that
//! could tie or win is ever skipped.

use regress::Standardizer;
use serde::{Deserialize, Serialize};

use crate::inputs::MAX_INPUTS;

/// Points per leaf of the search tree.
const LEAF: usize = 8;
/// Half-width of the window around the cursor scanned before the tree search.
const HINT: usize = 2;
/// Depth bound of the traversal stack (median splits halve the point count, so the
/// depth is at most log2(N) < 64).
const STACK: usize = 64;

/// Which units Eq. 9's Euclidean distance is measured in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum NearestMetric {
    /// Raw input units, as the paper (the default).
    #[default]
    Raw,
    /// z-units of the training inputs `s_d` (each input divided by its standard deviation).
    Standardized,
}

impl std::str::FromStr for NearestMetric {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "raw" => Ok(Self::Raw),
            "standardized" => Ok(Self::Standardized),
            _ => Err(format!("unknown metric `{s}` (expected raw or standardized)")),
        }
    }
}

impl std::fmt::Display for NearestMetric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Raw => "raw",
            Self::Standardized => "standardized",
        })
    }
}

/// Where the previous nearest-point search along a trajectory ended. One cursor per
/// axis policy; start each trajectory with `Cursor::default()`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cursor {
    last: Option<usize>,
}

impl Cursor {
    /// The index of `s_av` found by the last search, if any.
    pub fn last(&self) -> Option<usize> {
        self.last
    }
    /// Forgets the previous answer.
    pub fn reset(&mut self) {
        self.last = None;
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    start: u32,
    end: u32,
    /// Index of the left child; `u32::MAX` for a leaf. The right child is `left + 1`.
    left: u32,
}

/// Serialized form: the tree is rebuilt on load, so a file cannot carry an inconsistent one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct AveragePathData {
    p: usize,
    raw: Vec<f64>,
    metric: NearestMetric,
    mean: Vec<f64>,
    scale: Vec<f64>,
}

/// `s_av` (N × p, raw units) with a search structure for Eq. 9 and the standardizer of
/// `s_d` (mean and standard deviation per input), which gives distances in z-units.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(into = "AveragePathData")]
pub struct AveragePath {
    p: usize,
    n: usize,
    raw: Vec<f64>,
    metric: NearestMetric,
    standardizer: Standardizer,
    /// Points in metric units (raw or z), N × p, in the order of `perm` (tree order).
    pts: Vec<f64>,
    /// `perm[j]`: the index in `s_av` of tree-order point j.
    perm: Vec<u32>,
    /// `rank[i]`: the tree-order position of `s_av` point i.
    rank: Vec<u32>,
    nodes: Vec<Node>,
    /// The root's bounding box: p lower bounds, then p upper bounds.
    root_box: Vec<f64>,
    /// Per pair of children (left = 2m + 1, right = 2m + 2): for each coordinate, the
    /// left and right lower bounds, then the left and right upper bounds, so that both
    /// children's bounds are computed side by side.
    pair_boxes: Vec<f64>,
}

regress::checked_deserialize!(AveragePath, AveragePathData);

impl From<AveragePath> for AveragePathData {
    fn from(a: AveragePath) -> Self {
        let (mean, scale) = (a.standardizer.mean().to_vec(), a.standardizer.scale().to_vec());
        Self { p: a.p, raw: a.raw, metric: a.metric, mean, scale }
    }
}

impl TryFrom<AveragePathData> for AveragePath {
    type Error = String;
    fn try_from(d: AveragePathData) -> Result<Self, String> {
        let standardizer =
            Standardizer::from_parts(d.mean, d.scale).map_err(|e| format!("average path: {e}"))?;
        AveragePath::new(d.raw, d.p, d.metric, standardizer)
    }
}

#[inline(always)]
fn d2(q: &[f64], p: &[f64]) -> f64 {
    let mut s = 0.0;
    for (a, b) in q.iter().zip(p) {
        let d = a - b;
        s += d * d;
    }
    s
}

/// How far `a` lies outside `[lo, hi]`: max(lo − a, a − hi, 0). For a value b in the
/// interval, fl(b − a) ≥ fl(lo − a) when a < lo (and symmetrically above), because
/// rounding is monotone; so the squared gaps, summed in coordinate order as [`d2`] sums,
/// never exceed `d2`'s value for any point of the box. Plain comparisons rather than
/// `f64::max`, whose NaN rules cost a fix-up per call.
#[inline(always)]
fn face_gap(a: f64, lo: f64, hi: f64) -> f64 {
    let (below, above) = (lo - a, a - hi);
    let d = if below > above { below } else { above };
    if d > 0.0 { d } else { 0.0 }
}

/// The lower bound of `d2` over a box.
#[inline(always)]
fn box_lb(q: &[f64], lo: &[f64], hi: &[f64]) -> f64 {
    let mut s = 0.0;
    for ((&a, &l), &h) in q.iter().zip(lo).zip(hi) {
        let d = face_gap(a, l, h);
        s += d * d;
    }
    s
}

/// [`box_lb`] of both children of a node at once, from their interleaved bounds (the
/// sums side by side, each in coordinate order).
#[inline(always)]
fn pair_lb(q: &[f64], b: &[f64]) -> (f64, f64) {
    let mut s = [0.0; 2];
    for (&a, b) in q.iter().zip(b.chunks_exact(4)) {
        for side in 0..2 {
            let d = face_gap(a, b[side], b[2 + side]);
            s[side] += d * d;
        }
    }
    (s[0], s[1])
}

impl AveragePath {
    /// `raw`: N × p row-major average trajectory; `standardizer`: the standardizer of `s_d`
    /// (p inputs).
    pub fn new(
        raw: Vec<f64>,
        p: usize,
        metric: NearestMetric,
        standardizer: Standardizer,
    ) -> Result<Self, String> {
        if p == 0 || p > MAX_INPUTS {
            return Err(format!("average path: {p} inputs (1 to {MAX_INPUTS} supported)"));
        }
        if raw.is_empty() || !raw.len().is_multiple_of(p) {
            return Err(format!(
                "average path: {} values is not a positive multiple of {p}",
                raw.len()
            ));
        }
        if standardizer.dim() != p {
            return Err("average path: standardizer length differs from the input count".into());
        }
        if raw.iter().any(|v| !v.is_finite()) {
            return Err("average path: non-finite point".into());
        }
        let (mean, scale) = (standardizer.mean(), standardizer.scale());
        let n = raw.len() / p;
        if n >= u32::MAX as usize / 2 {
            return Err(format!("average path: {n} points is too many"));
        }
        let pts = match metric {
            NearestMetric::Raw => raw.clone(),
            NearestMetric::Standardized => raw
                .chunks_exact(p)
                .flat_map(|r| r.iter().zip(mean).zip(scale).map(|((v, m), s)| (v - m) / s))
                .collect(),
        };
        if pts.iter().any(|v| !v.is_finite()) {
            // A scale so small that a point is infinite in z-units: distances would be
            // NaN or infinite and the search meaningless (found by fuzzing model files).
            return Err("average path: a point is not finite in z-units (a scale too small \
                        for the values)"
                .into());
        }
        let (perm, rank, nodes) = (Vec::new(), Vec::new(), Vec::new());
        let (root_box, pair_boxes) = (Vec::new(), Vec::new());
        let mut a =
            Self { p, n, raw, metric, standardizer, pts, perm, rank, nodes, root_box, pair_boxes };
        a.build();
        Ok(a)
    }

    fn build(&mut self) {
        // A k-d tree: each node splits its points at the median of the coordinate with
        // the widest spread. Children are allocated together (right = left + 1).
        let p = self.p;
        let metric_pts = std::mem::take(&mut self.pts);
        let coord = |i: u32, c: usize| metric_pts[i as usize * p + c];
        let mut perm: Vec<u32> = (0..self.n as u32).collect();
        self.nodes.push(Node { start: 0, end: self.n as u32, left: u32::MAX });
        let mut boxes: Vec<f64> = Vec::new();
        let mut k = 0;
        while k < self.nodes.len() {
            let Node { start, end, .. } = self.nodes[k];
            let (mut lo, mut hi) = (vec![f64::INFINITY; p], vec![f64::NEG_INFINITY; p]);
            for &i in &perm[start as usize..end as usize] {
                for c in 0..p {
                    lo[c] = lo[c].min(coord(i, c));
                    hi[c] = hi[c].max(coord(i, c));
                }
            }
            boxes.extend_from_slice(&lo);
            boxes.extend_from_slice(&hi);
            if (end - start) as usize > LEAF {
                let dim = (0..p)
                    .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                    .unwrap_or(0);
                let range = &mut perm[start as usize..end as usize];
                let mid = range.len() / 2;
                range.select_nth_unstable_by(mid, |&a, &b| {
                    coord(a, dim).total_cmp(&coord(b, dim)).then(a.cmp(&b))
                });
                let left = self.nodes.len() as u32;
                self.nodes[k].left = left;
                let m = start + mid as u32;
                self.nodes.push(Node { start, end: m, left: u32::MAX });
                self.nodes.push(Node { start: m, end, left: u32::MAX });
            }
            k += 1;
        }
        self.pts = perm
            .iter()
            .flat_map(|&i| (0..p).map(move |c| (i, c)))
            .map(|(i, c)| coord(i, c))
            .collect();
        self.rank = vec![0; self.n];
        for (j, &i) in perm.iter().enumerate() {
            self.rank[i as usize] = j as u32;
        }
        self.perm = perm;
        let node_box = |k: usize| &boxes[k * 2 * p..(k + 1) * 2 * p];
        self.root_box = node_box(0).to_vec();
        self.pair_boxes = vec![0.0; (self.nodes.len() - 1) * 2 * p];
        for node in &self.nodes {
            if node.left != u32::MAX {
                let l = node.left as usize;
                let (bl, br) = (node_box(l), node_box(l + 1));
                let out = &mut self.pair_boxes[(l - 1) * 2 * p..(l + 1) * 2 * p];
                for c in 0..p {
                    out[4 * c..4 * c + 4].copy_from_slice(&[bl[c], br[c], bl[p + c], br[p + c]]);
                }
            }
        }
    }

    /// Number of points N.
    pub fn len(&self) -> usize {
        self.n
    }
    /// Always false: the path has at least one point.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    /// Number of inputs p.
    pub fn n_inputs(&self) -> usize {
        self.p
    }
    /// The metric of Eq. 9.
    pub fn metric(&self) -> NearestMetric {
        self.metric
    }
    /// Point `i` of `s_av`, raw units.
    pub fn point(&self, i: usize) -> &[f64] {
        &self.raw[i * self.p..(i + 1) * self.p]
    }
    /// The standardizer of `s_d`: per-input mean.
    pub fn mean(&self) -> &[f64] {
        self.standardizer.mean()
    }
    /// The standardizer of `s_d`: per-input standard deviation.
    pub fn scale(&self) -> &[f64] {
        self.standardizer.scale()
    }

    /// Distance of `s` to point `i` of `s_av` in z-units of `s_d`.
    pub fn z_distance(&self, s: &[f64], i: usize) -> f64 {
        let mut acc = 0.0;
        for ((a, b), sc) in s.iter().zip(self.point(i)).zip(self.standardizer.scale()) {
            let d = (a - b) / sc;
            acc += d * d;
        }
        acc.sqrt()
    }

    #[inline]
    fn to_metric<'a>(&self, s: &'a [f64], buf: &'a mut [f64; MAX_INPUTS]) -> &'a [f64] {
        match self.metric {
            NearestMetric::Raw => s,
            NearestMetric::Standardized => {
                for (c, b) in buf.iter_mut().enumerate().take(self.p) {
                    *b = (s[c] - self.standardizer.mean()[c]) / self.standardizer.scale()[c];
                }
                &buf[..self.p]
            }
        }
    }

    /// Eq. 9 by scanning every point: the smallest index of least distance. The reference
    /// the faster searches are tested against. `s.len()` must be `n_inputs()`.
    pub fn nearest_exhaustive(&self, s: &[f64]) -> usize {
        let mut buf = [0.0; MAX_INPUTS];
        let q = self.to_metric(s, &mut buf);
        let mut best = f64::INFINITY;
        let mut best_i = 0;
        for j in 0..self.n {
            let r = self.rank[j] as usize;
            let d = d2(q, &self.pts[r * self.p..(r + 1) * self.p]);
            if d < best {
                best = d;
                best_i = j;
            }
        }
        best_i
    }

    /// Eq. 9 by the tree search; the same answer as [`Self::nearest_exhaustive`].
    /// Allocation-free.
    pub fn nearest(&self, s: &[f64]) -> usize {
        let mut buf = [0.0; MAX_INPUTS];
        let q = self.to_metric(s, &mut buf);
        self.search(q, None)
    }

    /// Eq. 9 started from the cursor's previous answer (a tight first bound along a
    /// trajectory); the same answer as [`Self::nearest_exhaustive`]. Updates the cursor.
    pub fn nearest_tracked(&self, s: &[f64], cursor: &mut Cursor) -> usize {
        let mut buf = [0.0; MAX_INPUTS];
        let q = self.to_metric(s, &mut buf);
        let i = self.search(q, cursor.last.filter(|&c| c < self.n));
        cursor.last = Some(i);
        i
    }

    fn search(&self, q: &[f64], hint: Option<usize>) -> usize {
        // Eq. 14 gives 3 + 2(A − 1) inputs for A coupled axes (3 when decoupled): a fixed
        // width lets the distance kernels unroll.
        match self.p {
            1 => self.search_width::<1>(q, hint),
            2 => self.search_width::<2>(q, hint),
            3 => self.search_width::<3>(q, hint),
            4 => self.search_width::<4>(q, hint),
            5 => self.search_width::<5>(q, hint),
            6 => self.search_width::<6>(q, hint),
            7 => self.search_width::<7>(q, hint),
            8 => self.search_width::<8>(q, hint),
            _ => self.search_width::<0>(q, hint),
        }
    }

    /// The branch-and-bound search for `P` inputs (`P = 0`: the width known only at run
    /// time). Every width runs the same arithmetic in the same order, so the answer does
    /// not depend on which instance runs.
    #[inline(always)]
    fn search_width<const P: usize>(&self, q: &[f64], hint: Option<usize>) -> usize {
        let p = if P == 0 { self.p } else { P };
        let q = &q[..p];
        let mut best = f64::INFINITY;
        let mut best_i = usize::MAX;
        // `r` is a tree-order position; ties are broken by the index in `s_av`.
        let consider = |r: usize, best: &mut f64, best_i: &mut usize| {
            let d = d2(q, &self.pts[r * p..r * p + p]);
            if d <= *best {
                let j = self.perm[r] as usize;
                if d < *best || j < *best_i {
                    *best = d;
                    *best_i = j;
                }
            }
        };
        if let Some(c) = hint {
            for j in c.saturating_sub(HINT)..(c + HINT + 1).min(self.n) {
                consider(self.rank[j] as usize, &mut best, &mut best_i);
            }
        }
        let mut stack = [(0u32, 0.0f64); STACK];
        stack[0] = (0, box_lb(q, &self.root_box[..p], &self.root_box[p..]));
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (k, lb) = stack[top];
            if lb > best {
                continue;
            }
            let node = self.nodes[k as usize];
            if node.left == u32::MAX {
                for j in node.start as usize..node.end as usize {
                    consider(j, &mut best, &mut best_i);
                }
                continue;
            }
            let (l, r) = (node.left as usize, node.left as usize + 1);
            let (ll, lr) = pair_lb(q, &self.pair_boxes[(l - 1) * 2 * p..(l + 1) * 2 * p]);
            // Push the farther child first so the nearer one is searched first.
            let (near, far) = if ll <= lr { ((l, ll), (r, lr)) } else { ((r, lr), (l, ll)) };
            for (c, b) in [far, near] {
                if b <= best && top < STACK {
                    stack[top] = (c as u32, b);
                    top += 1;
                }
            }
        }
        // A NaN query matches nothing; answer 0 so callers never index out of range.
        if best_i == usize::MAX { 0 } else { best_i }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn curve(n: usize, p: usize, seed: u64) -> Vec<f64> {
        // A wandering curve with repeats (ties) and a few jumps.
        let mut v = Vec::with_capacity(n * p);
        let mut x = vec![0.0; p];
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        for _ in 0..n {
            for xc in x.iter_mut() {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u = ((state >> 33) as f64 / (1u64 << 31) as f64) - 0.5;
                *xc += 0.1 * u;
            }
            v.extend_from_slice(&x);
        }
        v
    }

    proptest! {
        // p up to 10 reaches every fixed-width instance of the search and the run-time one.
        #[test]
        fn tracked_and_tree_equal_exhaustive(seed in 0u64..1000, n in 1usize..300, p in 1usize..11,
                                            std in proptest::bool::ANY) {
            let raw = curve(n, p, seed);
            let x = regress::faer::Mat::from_fn(n, p, |i, j| raw[i * p + j]);
            let standardizer = Standardizer::fit(x.as_ref()).unwrap();
            let metric = if std { NearestMetric::Standardized } else { NearestMetric::Raw };
            let path = AveragePath::new(raw.clone(), p, metric, standardizer).unwrap();
            // Queries along a perturbed random trajectory, plus exact points of the path.
            let qs = curve(120, p, seed + 7);
            let mut cursor = Cursor::default();
            for q in qs.chunks_exact(p) {
                let want = path.nearest_exhaustive(q);
                prop_assert_eq!(path.nearest(q), want);
                prop_assert_eq!(path.nearest_tracked(q, &mut cursor), want);
            }
            for j in (0..n).step_by(7) {
                let q = &raw[j * p..(j + 1) * p];
                prop_assert_eq!(path.nearest_tracked(q, &mut cursor), path.nearest_exhaustive(q));
            }
        }
    }

    #[test]
    fn ties_resolve_to_the_smallest_index() {
        let raw = vec![1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 5.0, 5.0];
        let path = AveragePath::new(raw, 1, NearestMetric::Raw, Standardizer::identity(1)).unwrap();
        let mut c = Cursor::default();
        assert_eq!(path.nearest_exhaustive(&[0.0]), 1);
        assert_eq!(path.nearest_tracked(&[5.0], &mut c), 6);
        assert_eq!(path.nearest_tracked(&[0.0], &mut c), 1);
        assert_eq!(path.nearest(&[0.5]), 0);
    }
}
