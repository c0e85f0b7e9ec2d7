//! The grouped SIMD pass of an LWR fit: every receptive field's weighted sums over the data,
//! [`FIELD_LANES`] fields per pass.

/// Receptive fields accumulated together in one pass over the data. Each lane is one
/// field and does exactly the operations, in exactly the order, that the field would do
/// alone (element-wise `+` and `×`, which the compiler does not fuse), so a field's fit
/// does not depend on which fields share its pass: the grouping is only for speed (the
/// data are read once per group, and the lanes fill a SIMD register).
pub(super) const FIELD_LANES: usize = 8;

/// One field's weighted sums over the data: the upper triangle of `Σ w s sᵀ` (q × q,
/// row-major, `s = [z − c, 1]`), `Σ w s y`, `Σ w` and `Σ w²`.
pub(super) struct FieldSums {
    pub(super) a: Vec<f64>,
    pub(super) r: Vec<f64>,
    pub(super) sw: f64,
    pub(super) sw2: f64,
}

/// The sums of the fields centred at `centres` (up to [`FIELD_LANES`] rows of p), in
/// their order. Compiled for the widest SIMD the processor offers.
pub(super) fn field_sums(
    z: &[f64],
    y: &[f64],
    centres: &[f64],
    p: usize,
    inv2s2: f64,
) -> Vec<FieldSums> {
    struct Sums<'a> {
        z: &'a [f64],
        y: &'a [f64],
        centres: &'a [f64],
        p: usize,
        inv2s2: f64,
    }
    impl pulp::WithSimd for Sums<'_> {
        type Output = Vec<FieldSums>;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, simd: S) -> Vec<FieldSums> {
            field_sums_lanes(simd, self.z, self.y, self.centres, self.p, self.inv2s2)
        }
    }
    pulp::Arch::new().dispatch(Sums { z, y, centres, p, inv2s2 })
}

/// Samples whose weighted terms are gathered before they are added to the sums: each sum
/// then runs over a block in registers instead of being loaded and stored once per sample.
const SAMPLE_BLOCK: usize = 32;

/// How many sums of the upper triangle one pass over a block keeps in registers.
const ENTRY_CHUNK: usize = 4;

#[inline(always)]
fn field_sums_lanes<S: pulp::Simd>(
    simd: S,
    z: &[f64],
    y: &[f64],
    centres: &[f64],
    p: usize,
    inv2s2: f64,
) -> Vec<FieldSums> {
    const L: usize = FIELD_LANES;
    let q = p + 1;
    let used = centres.len() / p;
    // Lanes past `used` repeat the last centre; their sums are dropped.
    let c: Vec<[f64; L]> =
        (0..p).map(|k| std::array::from_fn(|f| centres[f.min(used - 1) * p + k])).collect();
    let mut a = vec![[0.0; L]; q * q];
    let mut r = vec![[0.0; L]; q];
    let (mut sw, mut sw2) = ([0.0; L], [0.0; L]);
    // A block of samples: per sample and lane, `w·s` and `s` (q values each, `s = [z − c,
    // 1]`) and y. A lane whose weight is 0 stores zeros for both, so its products are exact
    // zeros (a field alone skips the sample) even where `s` is so large that `0 · s` would
    // not be 0. Every sum still adds its terms in sample order, so the grouping changes no
    // bit of it.
    let mut ws_block = vec![[0.0; L]; SAMPLE_BLOCK * q];
    let mut s_block = vec![[0.0; L]; SAMPLE_BLOCK * q];
    let mut y_block = [0.0; SAMPLE_BLOCK];
    let mut filled = 0;
    let mut s = vec![[0.0; L]; q];
    s[p] = [1.0; L];
    let zero = simd.splat_f64s(0.0);
    let mut samples = z.chunks_exact(p).zip(y).peekable();
    while let Some((zi, &yi)) = samples.next() {
        let mut d2 = [0.0; L];
        {
            let (d2v, _) = S::as_mut_simd_f64s(&mut d2);
            for (sk, (&zv, ck)) in s.iter_mut().zip(zi.iter().zip(&c)) {
                let zv = simd.splat_f64s(zv);
                let (skv, _) = S::as_mut_simd_f64s(sk);
                let (ckv, _) = S::as_simd_f64s(ck);
                for ((d, sv), &cv) in d2v.iter_mut().zip(skv).zip(ckv) {
                    *sv = simd.sub_f64s(zv, cv);
                    *d = simd.add_f64s(*d, simd.mul_f64s(*sv, *sv));
                }
            }
        }
        let w: [f64; L] = std::array::from_fn(|f| (-d2[f] * inv2s2).exp());
        if w != [0.0; L] {
            // A weight of 0 is +0, so adding it and its square leaves the sums as skipping
            // would.
            for f in 0..L {
                sw[f] += w[f];
                sw2[f] += w[f] * w[f];
            }
            let (wv, _) = S::as_simd_f64s(&w);
            let ws_row = &mut ws_block[filled * q..(filled + 1) * q];
            let s_row = &mut s_block[filled * q..(filled + 1) * q];
            for ((wsk, sk_out), sk) in ws_row.iter_mut().zip(s_row.iter_mut()).zip(&s) {
                let (wsv, _) = S::as_mut_simd_f64s(wsk);
                let (sov, _) = S::as_mut_simd_f64s(sk_out);
                let (skv, _) = S::as_simd_f64s(sk);
                for (((ws, so), &sv), &w) in wsv.iter_mut().zip(sov).zip(skv).zip(wv) {
                    let live = simd.less_than_f64s(zero, w);
                    *ws = simd.select_f64s(live, simd.mul_f64s(w, sv), zero);
                    *so = simd.select_f64s(live, sv, zero);
                }
            }
            y_block[filled] = yi;
            filled += 1;
        }
        if filled == SAMPLE_BLOCK || (samples.peek().is_none() && filled > 0) {
            add_block(&mut a, &mut r, &ws_block, &s_block, &y_block[..filled], q);
            filled = 0;
        }
    }
    (0..used)
        .map(|f| FieldSums {
            a: a.iter().map(|v| v[f]).collect(),
            r: r.iter().map(|v| v[f]).collect(),
            sw: sw[f],
            sw2: sw2[f],
        })
        .collect()
}

/// Adds a block's terms to the sums: `r[k] += ws_k · y` and, over the upper triangle,
/// `a[k][l] += ws_k · s_l`, sample after sample.
#[inline(always)]
fn add_block(
    a: &mut [[f64; FIELD_LANES]],
    r: &mut [[f64; FIELD_LANES]],
    ws_block: &[[f64; FIELD_LANES]],
    s_block: &[[f64; FIELD_LANES]],
    y_block: &[f64],
    q: usize,
) {
    for k in 0..q {
        let mut acc = r[k];
        for (i, &yi) in y_block.iter().enumerate() {
            let wsk = ws_block[i * q + k];
            for f in 0..FIELD_LANES {
                acc[f] += wsk[f] * yi;
            }
        }
        r[k] = acc;
        let mut l = k;
        while l < q {
            let row = &mut a[k * q..(k + 1) * q];
            match q - l {
                1 => add_entries::<1>(row, ws_block, s_block, y_block.len(), q, k, l),
                2 => add_entries::<2>(row, ws_block, s_block, y_block.len(), q, k, l),
                3 => add_entries::<3>(row, ws_block, s_block, y_block.len(), q, k, l),
                _ => add_entries::<ENTRY_CHUNK>(row, ws_block, s_block, y_block.len(), q, k, l),
            }
            l += ENTRY_CHUNK;
        }
    }
}

/// `row[l + j] += Σ_i ws_k(i) · s_(l+j)(i)` for j < N, over the block's `n` samples in order.
#[inline(always)]
fn add_entries<const N: usize>(
    row: &mut [[f64; FIELD_LANES]],
    ws_block: &[[f64; FIELD_LANES]],
    s_block: &[[f64; FIELD_LANES]],
    n: usize,
    q: usize,
    k: usize,
    l: usize,
) {
    let mut acc: [[f64; FIELD_LANES]; N] = std::array::from_fn(|j| row[l + j]);
    for i in 0..n {
        let wsk = ws_block[i * q + k];
        let s = &s_block[i * q + l..i * q + l + N];
        for j in 0..N {
            for f in 0..FIELD_LANES {
                acc[j][f] += wsk[f] * s[j][f];
            }
        }
    }
    row[l..l + N].copy_from_slice(&acc);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_sums_are_the_plain_sums_in_sample_order() {
        let (n, p) = (3 * SAMPLE_BLOCK + 7, 3);
        let z: Vec<f64> = (0..n * p)
            .map(|k| {
                let (i, j) = (k / p, k % p);
                // Every 10th sample lies far from every centre: weight 0 in all lanes.
                let far = if i % 10 == 3 { 40.0 } else { 0.0 };
                far + (0.37 * i as f64 + 1.3 * j as f64).sin() * (1.0 + j as f64)
            })
            .collect();
        let y: Vec<f64> = (0..n).map(|i| (0.11 * i as f64).cos() * 3.0 - 1.0).collect();
        // Centre 4 sits where samples have weight 0 in its lane only.
        let centres =
            [0.0, 0.5, -0.5, 1.0, -1.0, 0.2, -0.3, 0.8, 1.5, 25.0, 25.0, 25.0, 0.1, 0.1, 0.1];
        let inv2s2 = 0.5 / (0.7 * 0.7);
        let q = p + 1;
        let got = field_sums(&z, &y, &centres, p, inv2s2);
        assert_eq!(got.len(), 5);
        for (f, sums) in got.iter().enumerate() {
            let c = &centres[f * p..(f + 1) * p];
            let (mut a, mut r, mut sw, mut sw2) = (vec![0.0; q * q], vec![0.0; q], 0.0, 0.0);
            let mut zero_weight = 0;
            for (zi, &yi) in z.chunks_exact(p).zip(&y) {
                let mut s: Vec<f64> = zi.iter().zip(c).map(|(a, b)| a - b).collect();
                let d2 = s.iter().fold(0.0, |acc, v| acc + v * v);
                s.push(1.0);
                let w = (-d2 * inv2s2).exp();
                if w == 0.0 {
                    zero_weight += 1;
                    continue;
                }
                sw += w;
                sw2 += w * w;
                for k in 0..q {
                    let ws = w * s[k];
                    r[k] += ws * yi;
                    for l in k..q {
                        a[k * q + l] += ws * s[l];
                    }
                }
            }
            assert!(zero_weight >= n / 10, "field {f}: only {zero_weight} samples weigh 0");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&sums.a), bits(&a), "field {f}: a");
            assert_eq!(bits(&sums.r), bits(&r), "field {f}: r");
            assert_eq!((sums.sw.to_bits(), sums.sw2.to_bits()), (sw.to_bits(), sw2.to_bits()));
        }
    }
}
