//! The nearest point `s_min` of the average trajectory `s_av` to a query (Eq. 9), found
//! exactly by a branch-and-bound search over a k-d tree of bounding boxes (median splits
//! on the widest coordinate), optionally started from the previous answer ([`Cursor`]).
//! The binary tree is folded so that each searched node has up to [`WIDE`] children
//! whose bounds are computed side by side, and each leaf's [`LEAF`] distances are too;
//! the search is compiled for the widest vector unit the processor has.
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

/// Points per leaf of the search tree: the lanes of one vectorized distance pass. Splits
/// put whole leaves on each side, so every leaf but the last of its parent is full.
const LEAF: usize = 16;
/// Children of a node of the searched tree, whose boxes are tested side by side: the
/// binary k-d tree with three levels folded into one.
const WIDE: usize = 8;
/// Levels of the searched tree a path may have ([`AveragePath::new`] refuses a deeper
/// tree). Median splits halve the leaf count and a fold takes up to three binary levels,
/// so even 2³⁰ points give about 9; 8400 points give 3.
const MAX_DEPTH: usize = 16;
/// The traversal stack of a tree `depth` levels deep: each node searched replaces its
/// entry by at most [`WIDE`] children, so a path of `depth` nodes leaves at most this
/// many entries.
const fn stack_size(depth: usize) -> usize {
    depth * (WIDE - 1) + 1
}
/// Levels of the trees searched with a short stack (whose zeroing is a visible share of a
/// search): up to 6 levels hold 8⁶ leaves, millions of points.
const SHALLOW: usize = 6;
/// Marks a child of a [`Wide`] node that is a leaf (the rest is the leaf's index).
const LEAF_CHILD: u32 = 1 << 31;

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

/// A node of the binary k-d tree, which is built and then folded into [`Wide`] nodes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    start: u32,
    end: u32,
    /// Index of the left child; `u32::MAX` for a leaf. The right child is `left + 1`.
    left: u32,
}

/// A node of the searched tree: up to [`WIDE`] children, each another `Wide` node or a
/// leaf ([`LEAF_CHILD`] set).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Wide {
    count: u32,
    children: [u32; WIDE],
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
    /// The points in metric units (raw or z) by leaf, coordinate-major: leaf b (tree-order points
    /// `b·LEAF..(b+1)·LEAF`) holds p rows of [`LEAF`] values, so that one pass computes
    /// the distances of a leaf's points side by side. Lanes past the end are NaN, whose
    /// distance never qualifies.
    leaf_blocks: Vec<f64>,
    /// `perm[j]`: the index in `s_av` of tree-order point j.
    perm: Vec<u32>,
    /// `rank[i]`: the tree-order position of `s_av` point i.
    rank: Vec<u32>,
    /// The searched tree; the root is node 0.
    wide: Vec<Wide>,
    /// Per [`Wide`] node, its children's bounding boxes: for each coordinate, [`WIDE`]
    /// lower bounds, then [`WIDE`] upper bounds (2·p·WIDE values).
    wide_boxes: Vec<f64>,
    /// Per leaf, one past its last tree-order point (it starts at `leaf · LEAF`).
    leaf_end: Vec<u32>,
    /// Levels of the searched tree.
    depth: usize,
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

/// [`d2`] of the [`LEAF`] points of a leaf block (p rows of LEAF values) side by side:
/// each lane sums the same squares in the same coordinate order as `d2`, so its value is
/// `d2`'s to the bit.
#[inline(always)]
fn leaf_d2(q: &[f64], block: &[f64]) -> [f64; LEAF] {
    let mut s = [0.0; LEAF];
    for (&a, row) in q.iter().zip(block.chunks_exact(LEAF)) {
        for (s, &b) in s.iter_mut().zip(row) {
            let d = a - b;
            *s += d * d;
        }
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

/// The lower bounds of `d2` over the [`WIDE`] boxes of a node's children (per
/// coordinate, WIDE lower bounds then WIDE upper bounds), side by side, each summed in
/// coordinate order.
#[inline(always)]
fn children_lb(q: &[f64], boxes: &[f64]) -> [f64; WIDE] {
    let mut s = [0.0; WIDE];
    for (&a, b) in q.iter().zip(boxes.chunks_exact(2 * WIDE)) {
        let (lo, hi) = b.split_at(WIDE);
        for ((s, &l), &h) in s.iter_mut().zip(lo).zip(hi) {
            let d = face_gap(a, l, h);
            *s += d * d;
        }
    }
    s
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
        let (perm, rank) = (Vec::new(), Vec::new());
        let (wide, wide_boxes, leaf_end) = (Vec::new(), Vec::new(), Vec::new());
        let mut a = Self {
            p,
            n,
            raw,
            metric,
            standardizer,
            // The points in metric units, in `s_av`'s order until the build lays them out.
            leaf_blocks: pts,
            perm,
            rank,
            wide,
            wide_boxes,
            leaf_end,
            depth: 0,
        };
        a.build()?;
        Ok(a)
    }

    fn build(&mut self) -> Result<(), String> {
        // A k-d tree: each node splits its points at the median of the coordinate with
        // the widest spread. Children are allocated together (right = left + 1).
        let p = self.p;
        let metric_pts = std::mem::take(&mut self.leaf_blocks);
        let coord = |i: u32, c: usize| metric_pts[i as usize * p + c];
        let mut perm: Vec<u32> = (0..self.n as u32).collect();
        let mut nodes = vec![Node { start: 0, end: self.n as u32, left: u32::MAX }];
        let mut boxes: Vec<f64> = Vec::new();
        let mut k = 0;
        while k < nodes.len() {
            let Node { start, end, .. } = nodes[k];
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
                // The left child takes half the leaves (rounded up), so that node starts
                // stay multiples of LEAF and leaves are full.
                let mid = range.len().div_ceil(LEAF).div_ceil(2) * LEAF;
                range.select_nth_unstable_by(mid, |&a, &b| {
                    coord(a, dim).total_cmp(&coord(b, dim)).then(a.cmp(&b))
                });
                let left = nodes.len() as u32;
                nodes[k].left = left;
                let m = start + mid as u32;
                nodes.push(Node { start, end: m, left: u32::MAX });
                nodes.push(Node { start: m, end, left: u32::MAX });
            }
            k += 1;
        }
        let blocks = self.n.div_ceil(LEAF);
        self.leaf_blocks = vec![f64::NAN; blocks * p * LEAF];
        for (j, &i) in perm.iter().enumerate() {
            let (b, lane) = (j / LEAF, j % LEAF);
            for c in 0..p {
                self.leaf_blocks[(b * p + c) * LEAF + lane] = coord(i, c);
            }
        }
        self.rank = vec![0; self.n];
        for (j, &i) in perm.iter().enumerate() {
            self.rank[i as usize] = j as u32;
        }
        self.perm = perm;
        self.fold(&nodes, &boxes)
    }

    /// Folds the binary tree into [`Wide`] nodes: each takes the frontier of its binary
    /// subtree after splitting its largest internal node until it has [`WIDE`] children.
    fn fold(&mut self, nodes: &[Node], boxes: &[f64]) -> Result<(), String> {
        let p = self.p;
        let is_leaf = |k: usize| nodes[k].left == u32::MAX;
        self.leaf_end = vec![0; self.n.div_ceil(LEAF)];
        // (binary node, wide node it becomes, depth)
        let mut queue = vec![(0usize, 0usize, 1usize)];
        self.wide.push(Wide { count: 0, children: [0; WIDE] });
        self.wide_boxes = vec![0.0; 2 * p * WIDE];
        while let Some((k, w, depth)) = queue.pop() {
            if depth > MAX_DEPTH {
                return Err(format!("average path: a search tree deeper than {MAX_DEPTH}"));
            }
            self.depth = self.depth.max(depth);
            let mut frontier = vec![k];
            while frontier.len() < WIDE {
                let Some(at) = (0..frontier.len())
                    .filter(|&i| !is_leaf(frontier[i]))
                    .max_by_key(|&i| nodes[frontier[i]].end - nodes[frontier[i]].start)
                else {
                    break;
                };
                let left = nodes[frontier[at]].left as usize;
                frontier[at] = left;
                frontier.insert(at + 1, left + 1);
            }
            self.wide[w].count = frontier.len() as u32;
            for (lane, &child) in frontier.iter().enumerate() {
                let node = nodes[child];
                self.wide[w].children[lane] = if is_leaf(child) {
                    let leaf = node.start as usize / LEAF;
                    self.leaf_end[leaf] = node.end;
                    LEAF_CHILD | leaf as u32
                } else {
                    let next = self.wide.len();
                    self.wide.push(Wide { count: 0, children: [0; WIDE] });
                    self.wide_boxes.extend(std::iter::repeat_n(0.0, 2 * p * WIDE));
                    queue.push((child, next, depth + 1));
                    next as u32
                };
                let b = &boxes[child * 2 * p..(child + 1) * 2 * p];
                let out = &mut self.wide_boxes[w * 2 * p * WIDE..(w + 1) * 2 * p * WIDE];
                for c in 0..p {
                    out[2 * c * WIDE + lane] = b[c];
                    out[(2 * c + 1) * WIDE + lane] = b[p + c];
                }
            }
        }
        Ok(())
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
        let mut point = [0.0; MAX_INPUTS];
        for j in 0..self.n {
            let r = self.rank[j] as usize;
            let (b, lane) = (r / LEAF, r % LEAF);
            for (c, v) in point[..self.p].iter_mut().enumerate() {
                *v = self.leaf_blocks[(b * self.p + c) * LEAF + lane];
            }
            let d = d2(q, &point[..self.p]);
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
        struct Search<'a> {
            path: &'a AveragePath,
            q: &'a [f64],
            hint: Option<usize>,
        }
        impl pulp::WithSimd for Search<'_> {
            type Output = usize;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) -> usize {
                self.path.search_any_width(self.q, self.hint)
            }
        }
        // Compiled for the widest vector unit the processor has: the leaf distances fill
        // its lanes. The arithmetic is the same on every unit (no fused multiply-add).
        pulp::Arch::new().dispatch(Search { path: self, q, hint })
    }

    #[inline(always)]
    fn search_any_width(&self, q: &[f64], hint: Option<usize>) -> usize {
        // Eq. 14 gives 3 + 2(A − 1) inputs for A coupled axes (3 when decoupled): a fixed
        // width lets the distance kernels unroll.
        const SHORT: usize = stack_size(SHALLOW);
        const LONG: usize = stack_size(MAX_DEPTH);
        match (self.p, self.depth <= SHALLOW) {
            (1, true) => self.search_width::<1, SHORT>(q, hint),
            (2, true) => self.search_width::<2, SHORT>(q, hint),
            (3, true) => self.search_width::<3, SHORT>(q, hint),
            (4, true) => self.search_width::<4, SHORT>(q, hint),
            (5, true) => self.search_width::<5, SHORT>(q, hint),
            (6, true) => self.search_width::<6, SHORT>(q, hint),
            (7, true) => self.search_width::<7, SHORT>(q, hint),
            (8, true) => self.search_width::<8, SHORT>(q, hint),
            _ => self.search_width::<0, LONG>(q, hint),
        }
    }

    /// The branch-and-bound search for `P` inputs (`P = 0`: the width known only at run
    /// time) with a stack of `S` entries (at least `stack_size(self.depth)`). Every
    /// instance runs the same arithmetic in the same order, so the answer does not depend
    /// on which one runs.
    #[inline(always)]
    fn search_width<const P: usize, const S: usize>(
        &self,
        q: &[f64],
        hint: Option<usize>,
    ) -> usize {
        let p = if P == 0 { self.p } else { P };
        let q = &q[..p];
        let mut best = f64::INFINITY;
        let mut best_i = usize::MAX;
        // `r` is a tree-order position; ties are broken by the index in `s_av`.
        let take = |d: f64, r: usize, best: &mut f64, best_i: &mut usize| {
            if d <= *best {
                let j = self.perm[r] as usize;
                if d < *best || j < *best_i {
                    *best = d;
                    *best_i = j;
                }
            }
        };
        let scan_leaf = |leaf: usize, best: &mut f64, best_i: &mut usize| {
            let (start, end) = (leaf * LEAF, self.leaf_end[leaf] as usize);
            let d = leaf_d2(q, &self.leaf_blocks[leaf * p * LEAF..(leaf + 1) * p * LEAF]);
            // One vector comparison gives the lanes as near as the best (NaN lanes, past
            // the leaf's end, never are); only those are looked at.
            let mut near = d
                .iter()
                .enumerate()
                .fold(0u64, |m, (lane, &d)| m | (u64::from(d <= *best) << lane));
            while near != 0 {
                let lane = near.trailing_zeros() as usize;
                near &= near - 1;
                if start + lane < end {
                    take(d[lane], start + lane, best, best_i);
                }
            }
        };
        // The leaf of the previous answer first: its points are the first bound.
        let hint_leaf = hint.map(|c| self.rank[c] as usize / LEAF);
        if let Some(leaf) = hint_leaf {
            scan_leaf(leaf, &mut best, &mut best_i);
        }
        // Entries are (child, lower bound): a Wide node's index, or a leaf's with
        // LEAF_CHILD set. The root's bound is not computed: its children's are.
        let (mut stack, mut bounds) = ([0u32; S], [0.0f64; S]);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (child, lb) = (stack[top], bounds[top]);
            if lb > best {
                continue;
            }
            if child & LEAF_CHILD != 0 {
                let leaf = (child & !LEAF_CHILD) as usize;
                if Some(leaf) != hint_leaf {
                    scan_leaf(leaf, &mut best, &mut best_i);
                }
                continue;
            }
            let w = child as usize;
            let node = self.wide[w];
            let span = 2 * p * WIDE;
            let lbs = children_lb(q, &self.wide_boxes[w * span..(w + 1) * span]);
            // The children that may hold a nearer point; the nearest is pushed last, so
            // that it is searched first and tightens the bound for the others.
            let mut nearest = (f64::INFINITY, 0u32);
            let mut any = false;
            for (&b, &c) in lbs.iter().zip(&node.children).take(node.count as usize) {
                if b <= best {
                    if !any || b < nearest.0 {
                        if any {
                            (stack[top], bounds[top]) = (nearest.1, nearest.0);
                            top += 1;
                        }
                        nearest = (b, c);
                        any = true;
                    } else {
                        (stack[top], bounds[top]) = (c, b);
                        top += 1;
                    }
                }
            }
            if any {
                (stack[top], bounds[top]) = (nearest.1, nearest.0);
                top += 1;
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
    fn long_paths_equal_exhaustive() {
        // Thousands of points fold into several levels of wide nodes, with partial leaves.
        for (n, p) in [(5003, 5), (4099, 3), (2049, 1)] {
            let raw = curve(n, p, n as u64);
            let path =
                AveragePath::new(raw, p, NearestMetric::Raw, Standardizer::identity(p)).unwrap();
            let mut cursor = Cursor::default();
            for q in curve(600, p, 3).chunks_exact(p) {
                let want = path.nearest_exhaustive(q);
                assert_eq!(path.nearest(q), want);
                assert_eq!(path.nearest_tracked(q, &mut cursor), want);
            }
        }
    }

    #[test]
    fn a_query_that_is_not_finite_gets_the_answer_of_the_scan() {
        let raw = curve(300, 3, 5);
        let path = AveragePath::new(raw, 3, NearestMetric::Raw, Standardizer::identity(3)).unwrap();
        for q in [[f64::NAN, 0.0, 0.0], [f64::INFINITY, 0.0, 0.0], [0.0, f64::NEG_INFINITY, 1.0]] {
            let mut cursor = Cursor::default();
            assert_eq!(path.nearest(&q), path.nearest_exhaustive(&q), "{q:?}");
            assert_eq!(path.nearest_tracked(&q, &mut cursor), path.nearest_exhaustive(&q));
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
