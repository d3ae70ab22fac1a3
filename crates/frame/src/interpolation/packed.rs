//! The update's layout of the interpolation weights ([`Packed`]: `f32`, blocks of 8 rows per
//! key set) and the sparse weighted sums over it, portable and with AVX2/FMA.

use nalgebra::Vector3;

/// Where a sum's output goes: `f64` vectors or a flat `f32` buffer `[x0, y0, z0, x1, ...]`.
pub(super) trait Sink {
    /// Bytes stored per row (read by the instrumented count of the tests).
    #[allow(dead_code)]
    const BYTES: usize;
    fn put(&mut self, v: usize, u: Vector3<f64>);
    fn get(&self, v: usize) -> Vector3<f64>;
}

impl Sink for [Vector3<f64>] {
    const BYTES: usize = 24;
    #[inline(always)]
    fn put(&mut self, v: usize, u: Vector3<f64>) {
        self[v] = u;
    }
    #[inline(always)]
    fn get(&self, v: usize) -> Vector3<f64> {
        self[v]
    }
}

impl Sink for [f32] {
    const BYTES: usize = 12;
    #[inline(always)]
    fn put(&mut self, v: usize, u: Vector3<f64>) {
        self[3 * v..3 * v + 3].copy_from_slice(&[u.x as f32, u.y as f32, u.z as f32]);
    }
    #[inline(always)]
    fn get(&self, v: usize) -> Vector3<f64> {
        Vector3::new(f64::from(self[3 * v]), f64::from(self[3 * v + 1]), f64::from(self[3 * v + 2]))
    }
}

/// Rows per block of the packed layout.
pub(super) const BLOCK: usize = 8;

/// The update's layout of the weights: per row group (rows sharing a key set), its keys once,
/// and its rows in blocks of [`BLOCK`], each block holding its weights as `f32`, key by key
/// (`BLOCK` weights per key, contiguous). The sum runs over the blocks in storage order, so it
/// streams the weights once; accumulation is in `f64`.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Packed {
    /// Per group: (first key in `keys`, number of keys, first row in `rows`, number of rows,
    /// first weight in `weights`).
    pub(super) groups: Vec<[u32; 5]>,
    pub(super) keys: Vec<u32>,
    pub(super) rows: Vec<u32>,
    pub(super) weights: Vec<f32>,
    /// Per vertex, the index in `weights` of its first weight (the others follow every
    /// `BLOCK` entries).
    pub(super) base: Vec<u32>,
}


/// [`apply_packed`] with AVX2 and FMA intrinsics, in `f32`: per block of 8 rows three
/// `f32x8` accumulators (x, y, z); four blocks at a time so that twelve independent
/// multiply-add chains hide the FMA latency. Key displacements are rounded to `f32` once per
/// group and key; the sums are widened to `f64` on output (`F32 = false`, `out` a
/// `Vector3<f64>` per row) or stored as `f32` (`F32 = true`, `out` 3 floats per row).
///
/// # Safety
/// The CPU must support AVX2 and FMA; `out` must hold every row of `p` in its format.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn apply_avx2_fma<const F32: bool>(p: &Packed, key_values: &[Vector3<f64>], out: *mut u8) {
    use std::arch::x86_64::*;
    const MAX_KEYS: usize = 64;
    let wp = p.weights.as_ptr();
    let mut u32s = [[0.0f32; 3]; MAX_KEYS];
    let out64 = out as *mut f64;
    let out32 = out as *mut f32;
    for &[ks, k, rs, n, ws] in &p.groups {
        let (ks, k, rs, n, ws) = (ks as usize, k as usize, rs as usize, n as usize, ws as usize);
        let keys = &p.keys[ks..ks + k];
        let rows = &p.rows[rs..rs + n];
        if k == 0 || k > MAX_KEYS {
            // Rows without keys (zero) or with very many keys: the portable sum, row by row.
            for (i, &v) in rows.iter().enumerate() {
                let u = if k == 0 { Vector3::zeros() } else { row_sum(p, ws, k, i, keys, key_values) };
                skelbench_method::tally!(0, 4, if F32 { 12 } else { 24 });
                let v = v as usize;
                if F32 {
                    let o = out32.add(3 * v);
                    *o = u.x as f32;
                    *o.add(1) = u.y as f32;
                    *o.add(2) = u.z as f32;
                } else {
                    let o = out64.add(3 * v);
                    *o = u.x;
                    *o.add(1) = u.y;
                    *o.add(2) = u.z;
                }
            }
            continue;
        }
        for (j, &key) in keys.iter().enumerate() {
            let u = key_values[key as usize];
            skelbench_method::tally!(0, 4 + 24, 0);
            u32s[j] = [u.x as f32, u.y as f32, u.z as f32];
        }
        let blocks = n.div_ceil(BLOCK);
        assert!(ws + blocks * BLOCK * k <= p.weights.len());
        let mut b = 0;
        while b < blocks {
            let m = (blocks - b).min(4);
            // SAFETY: weights of blocks b..b+m are in bounds (asserted above).
            let w = wp.add(ws + b * BLOCK * k);
            let mut acc = [[_mm256_setzero_ps(); 3]; 4];
            // Per block: BLOCK * k weights read, 3 multiply-adds (2 flops each) per weight; a
            // lone block adds its even and odd chains (3 x BLOCK adds).
            skelbench_method::tally!(m * (6 * BLOCK * k) + if m == 1 { 3 * BLOCK } else { 0 }, m * 4 * BLOCK * k, 0);
            match m {
                4 => blocks_fma::<4>(w, k, &u32s, &mut acc),
                3 => blocks_fma::<3>(w, k, &u32s, &mut acc),
                2 => blocks_fma::<2>(w, k, &u32s, &mut acc),
                _ => block_fma(w, k, &u32s, &mut acc[0]),
            }
            for q in 0..m {
                // Transpose x, y, z of 8 rows to (x, y, z, 0) per row in registers: rows l and
                // l + 4 share the 128-bit halves of r[l].
                let [x, y, z] = acc[q];
                let zero = _mm256_setzero_ps();
                let (t0, t1) = (_mm256_unpacklo_ps(x, y), _mm256_unpackhi_ps(x, y));
                let (t2, t3) = (_mm256_unpacklo_ps(z, zero), _mm256_unpackhi_ps(z, zero));
                let r = [
                    _mm256_shuffle_ps::<0x44>(t0, t2),
                    _mm256_shuffle_ps::<0xEE>(t0, t2),
                    _mm256_shuffle_ps::<0x44>(t1, t3),
                    _mm256_shuffle_ps::<0xEE>(t1, t3),
                ];
                let first = (b + q) * BLOCK;
                let count = (n - first).min(BLOCK);
                skelbench_method::tally!(0, 4 * count, count * if F32 { 12 } else { 24 });
                let block_rows = rows.as_ptr().add(first);
                // Rows ascend within a group: 8 rows spanning 8 indices are consecutive
                // vertices, written with contiguous stores.
                let consecutive = count == BLOCK && *block_rows.add(BLOCK - 1) - *block_rows == (BLOCK - 1) as u32;
                if consecutive && F32 {
                    // SAFETY: the 8 rows are in `out` (the caller's contract).
                    store_consecutive_f32(out32.add(3 * *block_rows as usize), &r);
                    continue;
                }
                if consecutive {
                    // SAFETY: the 8 rows are in `out` (the caller's contract).
                    store_consecutive_f64(out64.add(3 * *block_rows as usize), x, y, z);
                    continue;
                }
                for l in 0..count {
                    let half = if l < 4 { _mm256_castps256_ps128(r[l]) } else { _mm256_extractf128_ps::<1>(r[l - 4]) };
                    // SAFETY: every row is in `out` (the caller's contract).
                    let v = *block_rows.add(l) as usize;
                    if F32 {
                        let o = out32.add(3 * v);
                        _mm_storel_epi64(o as *mut __m128i, _mm_castps_si128(half));
                        _mm_store_ss(o.add(2), _mm_movehl_ps(half, half));
                    } else {
                        let d = _mm256_cvtps_pd(half);
                        let o = out64.add(3 * v);
                        _mm_storeu_pd(o, _mm256_castpd256_pd128(d));
                        _mm_store_sd(o.add(2), _mm256_extractf128_pd::<1>(d));
                    }
                }
            }
            b += m;
        }
    }
}

/// One block of 8 rows with `k` keys (weights at `w`, key displacements `u`): the sums of
/// x, y and z into `acc`, even and odd keys in separate multiply-add chains.
///
/// # Safety
/// AVX2 and FMA; `BLOCK * k` weights readable at `w`; `u` holds `k` keys.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn block_fma(w: *const f32, k: usize, u32s: &[[f32; 3]], acc: &mut [std::arch::x86_64::__m256; 3]) {
    use std::arch::x86_64::*;
    let (mut e, mut o) = ([_mm256_setzero_ps(); 3], [_mm256_setzero_ps(); 3]);
    let mut j = 0;
    while j + 1 < k {
        let (u, v) = (u32s.get_unchecked(j), u32s.get_unchecked(j + 1));
        let (w0, w1) = (_mm256_loadu_ps(w.add(j * BLOCK)), _mm256_loadu_ps(w.add((j + 1) * BLOCK)));
        for c in 0..3 {
            e[c] = _mm256_fmadd_ps(w0, _mm256_set1_ps(u[c]), e[c]);
            o[c] = _mm256_fmadd_ps(w1, _mm256_set1_ps(v[c]), o[c]);
        }
        j += 2;
    }
    if j < k {
        let u = u32s.get_unchecked(j);
        let w0 = _mm256_loadu_ps(w.add(j * BLOCK));
        for c in 0..3 {
            e[c] = _mm256_fmadd_ps(w0, _mm256_set1_ps(u[c]), e[c]);
        }
    }
    for c in 0..3 {
        acc[c] = _mm256_add_ps(e[c], o[c]);
    }
}

/// 8 consecutive rows, transposed to `(x, y, z, 0)` per row in `r` (rows `l` and `l + 4` in
/// the 128-bit halves of `r[l]`), stored as `f32` at `o`: rows 4h..4h+4 as three f32x4
/// (x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3).
///
/// # Safety
/// AVX2; 24 floats writable at `o`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn store_consecutive_f32(o: *mut f32, r: &[std::arch::x86_64::__m256; 4]) {
    use std::arch::x86_64::*;
    for h in 0..2 {
        let part = |l: usize| if h == 0 { _mm256_castps256_ps128(r[l]) } else { _mm256_extractf128_ps::<1>(r[l]) };
        let (r0, r1, r2, r3) = (part(0), part(1), part(2), part(3));
        let s0 = _mm_blend_ps::<0b1000>(r0, _mm_shuffle_ps::<0x00>(r1, r1));
        let s1 = _mm_shuffle_ps::<0x49>(r1, r2);
        let s2 = _mm_blend_ps::<0b0001>(_mm_shuffle_ps::<0x90>(r3, r3), _mm_shuffle_ps::<0xAA>(r2, r2));
        let oh = o.add(12 * h);
        _mm_storeu_ps(oh, s0);
        _mm_storeu_ps(oh.add(4), s1);
        _mm_storeu_ps(oh.add(8), s2);
    }
}

/// 8 consecutive rows of sums `x`, `y`, `z` (one lane per row), widened to `f64` and stored at
/// `o` by six contiguous f64x4 stores (x0 y0 z0 x1 | y1 z1 x2 y2 | ...).
///
/// # Safety
/// AVX2; 24 doubles writable at `o`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn store_consecutive_f64(o: *mut f64, x: std::arch::x86_64::__m256, y: std::arch::x86_64::__m256, z: std::arch::x86_64::__m256) {
    use std::arch::x86_64::*;
    for h in 0..2 {
        let (xa, ya, za) = if h == 0 {
            (_mm256_castps256_ps128(x), _mm256_castps256_ps128(y), _mm256_castps256_ps128(z))
        } else {
            (_mm256_extractf128_ps::<1>(x), _mm256_extractf128_ps::<1>(y), _mm256_extractf128_ps::<1>(z))
        };
        let (a, bb, c) = (_mm256_cvtps_pd(xa), _mm256_cvtps_pd(ya), _mm256_cvtps_pd(za));
        let t0 = _mm256_unpacklo_pd(a, bb); // x0 y0 | x2 y2
        let t1 = _mm256_unpackhi_pd(a, bb); // x1 y1 | x3 y3
        let u = _mm256_unpacklo_pd(c, t1); // z0 x1 | z2 x3
        let w = _mm256_unpackhi_pd(t1, c); // y1 z1 | y3 z3
        let oh = o.add(12 * h);
        _mm256_storeu_pd(oh, _mm256_permute2f128_pd::<0x20>(t0, u));
        _mm256_storeu_pd(oh.add(4), _mm256_permute2f128_pd::<0x30>(w, t0));
        _mm256_storeu_pd(oh.add(8), _mm256_permute2f128_pd::<0x31>(u, w));
    }
}

/// Row `i` of the group whose weights start at `ws` with `k` keys `keys`, summed in `f64`.
#[inline]
pub(super) fn row_sum(p: &Packed, ws: usize, k: usize, i: usize, keys: &[u32], key_values: &[Vector3<f64>]) -> Vector3<f64> {
    let base = ws + (i / BLOCK) * BLOCK * k + i % BLOCK;
    skelbench_method::tally!(6 * k, k * (4 + 4 + 24), 0);
    keys.iter().enumerate().fold(Vector3::zeros(), |s, (j, &key)| s + key_values[key as usize] * f64::from(p.weights[base + j * BLOCK]))
}

/// `M` consecutive blocks of 8 rows and `k` keys from the weights at `w`: `3 M` independent
/// multiply-add chains.
///
/// # Safety
/// AVX2 and FMA; `M * BLOCK * k` weights readable at `w`; `u` holds `k` keys.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) unsafe fn blocks_fma<const M: usize>(w: *const f32, k: usize, u: &[[f32; 3]], acc: &mut [[std::arch::x86_64::__m256; 3]; 4]) {
    use std::arch::x86_64::*;
    let mut a = [[_mm256_setzero_ps(); 3]; M];
    for j in 0..k {
        let uj = u.get_unchecked(j);
        let (ux, uy, uz) = (_mm256_set1_ps(uj[0]), _mm256_set1_ps(uj[1]), _mm256_set1_ps(uj[2]));
        for q in 0..M {
            let wq = _mm256_loadu_ps(w.add(q * BLOCK * k + j * BLOCK));
            a[q][0] = _mm256_fmadd_ps(wq, ux, a[q][0]);
            a[q][1] = _mm256_fmadd_ps(wq, uy, a[q][1]);
            a[q][2] = _mm256_fmadd_ps(wq, uz, a[q][2]);
        }
    }
    acc[..M].copy_from_slice(&a);
}

/// The packed sum (see [`Interpolation::apply`]) in `f64`; `FUSED` uses `mul_add` (only
/// where FMA is available: elsewhere it is a library call).
#[inline(always)]
pub(super) fn apply_packed<const FUSED: bool, S: Sink + ?Sized>(p: &Packed, key_values: &[Vector3<f64>], out: &mut S) {
    for &g in &p.groups {
        apply_group::<FUSED, S>(p, g, key_values, out);
    }
}

#[inline(always)]
pub(super) fn apply_group<const FUSED: bool, S: Sink + ?Sized>(p: &Packed, [ks, k, rs, n, ws]: [u32; 5], key_values: &[Vector3<f64>], out: &mut S) {
    let (ks, k, rs, n, ws) = (ks as usize, k as usize, rs as usize, n as usize, ws as usize);
    let keys = &p.keys[ks..ks + k];
    let rows = &p.rows[rs..rs + n];
    if k == 0 {
        // Rows without keys (clamped faces): zero displacement.
        for &v in rows {
            skelbench_method::tally!(0, 4, S::BYTES);
            out.put(v as usize, Vector3::zeros());
        }
        return;
    }
    let weights = &p.weights[ws..ws + n.div_ceil(BLOCK) * BLOCK * k];
    for (b, block) in weights.chunks_exact(BLOCK * k).enumerate() {
        let (mut x, mut y, mut z) = ([0.0f64; BLOCK], [0.0f64; BLOCK], [0.0f64; BLOCK]);
        for (&key, w) in keys.iter().zip(block.chunks_exact(BLOCK)) {
            let u = key_values[key as usize];
            skelbench_method::tally!(6 * BLOCK, 4 + 24 + 4 * BLOCK, 0);
            let w: &[f32; BLOCK] = w.try_into().expect("block");
            for l in 0..BLOCK {
                let wl = f64::from(w[l]);
                if FUSED {
                    x[l] = wl.mul_add(u.x, x[l]);
                    y[l] = wl.mul_add(u.y, y[l]);
                    z[l] = wl.mul_add(u.z, z[l]);
                } else {
                    x[l] += wl * u.x;
                    y[l] += wl * u.y;
                    z[l] += wl * u.z;
                }
            }
        }
        let first = b * BLOCK;
        for (l, &v) in rows[first..(first + BLOCK).min(n)].iter().enumerate() {
            skelbench_method::tally!(0, 4, S::BYTES);
            out.put(v as usize, Vector3::new(x[l], y[l], z[l]));
        }
    }
}

/// Stores the `f64` weights `row` as `f32` at `base`, `base + BLOCK`, ...; the `f32` weights
/// are corrected so that their sum is the nearest to the `f64` row's sum (one for every
/// non-empty row): the residual of rounding goes to the row's largest weight.
#[inline]
pub(super) fn store_row(weights: &mut [f32], base: usize, row: &[f64]) {
    if row.is_empty() {
        return;
    }
    let slots = &mut weights[base..base + (row.len() - 1) * BLOCK + 1];
    let (mut sum32, mut target, mut largest, mut big) = (0.0f64, 0.0f64, 0, -1.0f64);
    for (j, &w) in row.iter().enumerate() {
        let w32 = w as f32;
        slots[j * BLOCK] = w32;
        sum32 += f64::from(w32);
        target += w;
        if w.abs() > big {
            big = w.abs();
            largest = j;
        }
    }
    let slot = largest * BLOCK;
    slots[slot] = (f64::from(slots[slot]) + (target - sum32)) as f32;
}
