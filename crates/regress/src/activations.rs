//! The copy of every receptive field's centre and metric diagonal that the activation
//! passes read (LWPR's updates and queries, RFWR's updates): each computes the distance of
//! every field, and most fields are too far for their own data to be read.

use crate::incremental::dim;

/// Receptive fields whose distances one step of the activation pass computes side by side.
pub(crate) const ACT_LANES: usize = 4;

/// How a field's squared distance `Σ_j d_j v_j²` (`v = x − c`) is rounded: the two
/// groupings of the product differ in the last bits, and each learner keeps its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DistanceForm {
    /// `d_j · (v_j · v_j)` (LWPR's update).
    MetricTimesSquare,
    /// `(d_j · v_j) · v_j` (LWPR's query, RFWR).
    ScaledTimesOffset,
}

/// Centres and metric diagonals of the receptive fields, contiguous and interleaved in
/// groups of [`ACT_LANES`] fields (group g, input j: `c[g·n + j][lane]`), so that the pass
/// over every field reads memory in order and computes a group's distances in one SIMD
/// register. Each lane does exactly the operations of a field alone, so a distance does not
/// depend on the field's group. Kept equal to the fields' own centre and metric diagonal
/// by the model that owns it (derived, not serialized); lanes past the last field hold
/// zeros and are never read.
#[derive(Clone, Debug, Default)]
pub(crate) struct Activations {
    pub(crate) c: Vec<[f64; ACT_LANES]>,
    pub(crate) d: Vec<[f64; ACT_LANES]>,
    pub(crate) len: usize,
}

impl Activations {
    /// Appends a field with centre `c` (n values) and metric diagonal `d`.
    pub(crate) fn push(&mut self, c: &[f64], d: impl Iterator<Item = f64>) {
        let n = c.len();
        let (g, lane) = (self.len / ACT_LANES, self.len % ACT_LANES);
        if lane == 0 {
            self.c.resize((g + 1) * n, [0.0; ACT_LANES]);
            self.d.resize((g + 1) * n, [0.0; ACT_LANES]);
        }
        for (j, (&cj, dj)) in c.iter().zip(d).enumerate() {
            self.c[g * n + j][lane] = cj;
            self.d[g * n + j][lane] = dj;
        }
        self.len += 1;
    }

    /// Replaces field `k`'s metric diagonal (n values).
    pub(crate) fn set_metric(&mut self, k: usize, n: usize, d: impl Iterator<Item = f64>) {
        let (g, lane) = (k / ACT_LANES, k % ACT_LANES);
        for (j, dj) in d.take(n).enumerate() {
            self.d[g * n + j][lane] = dj;
        }
    }

    /// Mirrors `Vec::swap_remove(k)` of the fields.
    pub(crate) fn swap_remove(&mut self, k: usize, n: usize) {
        let last = self.len - 1;
        let (g, lane) = (k / ACT_LANES, k % ACT_LANES);
        let (gl, ll) = (last / ACT_LANES, last % ACT_LANES);
        for j in 0..n {
            self.c[g * n + j][lane] = self.c[gl * n + j][ll];
            self.d[g * n + j][lane] = self.d[gl * n + j][ll];
            self.c[gl * n + j][ll] = 0.0;
            self.d[gl * n + j][ll] = 0.0;
        }
        self.len = last;
        self.c.truncate(self.len.div_ceil(ACT_LANES) * n);
        self.d.truncate(self.len.div_ceil(ACT_LANES) * n);
    }

    /// The distances of group `g`'s fields summed in `form`.
    #[inline(always)]
    pub(crate) fn distances_in<const N: usize>(
        &self,
        form: DistanceForm,
        g: usize,
        x: &[f64],
    ) -> [f64; ACT_LANES] {
        match form {
            DistanceForm::MetricTimesSquare => self.distances_d_vv::<N>(g, x),
            DistanceForm::ScaledTimesOffset => self.distances_dv_v::<N>(g, x),
        }
    }

    /// `Σ_j d_j · (v_j · v_j)`, `v = x − c`, of group `g`'s fields: LWPR's update distance.
    /// `N`: the input count of a specialized copy, or 0 (see [`dim`]).
    #[inline(always)]
    pub(crate) fn distances_d_vv<const N: usize>(&self, g: usize, x: &[f64]) -> [f64; ACT_LANES] {
        self.distances::<N>(g, x, |d, v| d * (v * v))
    }

    /// `Σ_j (d_j · v_j) · v_j`, `v = x − c`, of group `g`'s fields: LWPR's query distance
    /// and RFWR's distance.
    #[inline(always)]
    pub(crate) fn distances_dv_v<const N: usize>(&self, g: usize, x: &[f64]) -> [f64; ACT_LANES] {
        self.distances::<N>(g, x, |d, v| d * v * v)
    }

    /// `Σ_j term(d_j, x_j − c_j)` of group `g`'s fields, summed over j in order from 0. A
    /// copy with `N` inputs fixed unrolls the sum (the same operations in the same order).
    #[inline(always)]
    fn distances<const N: usize>(
        &self,
        g: usize,
        x: &[f64],
        term: impl Fn(f64, f64) -> f64,
    ) -> [f64; ACT_LANES] {
        let n = dim::<N>(x.len());
        let (x, c, d) = (&x[..n], &self.c[g * n..(g + 1) * n], &self.d[g * n..(g + 1) * n]);
        let mut q = [0.0; ACT_LANES];
        for j in 0..n {
            for l in 0..ACT_LANES {
                q[l] += term(d[j][l], x[j] - c[j][l]);
            }
        }
        q
    }

    /// Asserts that this copy holds exactly `fields` (centre, metric diagonal), in order,
    /// with zeros past the last, and that `distances(group, probe)` gives `dist(field)` for
    /// every field, bit for bit.
    #[cfg(test)]
    pub(crate) fn assert_mirrors(
        &self,
        fields: &[(&[f64], Vec<f64>)],
        probe: &[f64],
        distances: fn(&Self, usize, &[f64]) -> [f64; ACT_LANES],
        dist: impl Fn(usize) -> f64,
    ) {
        let n = probe.len();
        assert_eq!(self.len, fields.len());
        assert_eq!(self.c.len(), fields.len().div_ceil(ACT_LANES) * n);
        for g in 0..fields.len().div_ceil(ACT_LANES) {
            let q = distances(self, g, probe);
            for (lane, ql) in q.iter().enumerate() {
                let f = g * ACT_LANES + lane;
                let Some((c, d)) = fields.get(f) else {
                    assert_eq!((self.c[g * n][lane], self.d[g * n][lane]), (0.0, 0.0));
                    continue;
                };
                for j in 0..n {
                    assert_eq!(self.c[g * n + j][lane].to_bits(), c[j].to_bits(), "field {f}");
                    assert_eq!(self.d[g * n + j][lane].to_bits(), d[j].to_bits(), "field {f}");
                }
                assert_eq!(ql.to_bits(), dist(f).to_bits(), "field {f}");
            }
        }
    }
}
