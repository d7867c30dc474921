//! Stencil sums at every averaging factor, band of factors by band of factors, in memory
//! bounded by a fraction of the series (the `all` grid's O(N log^2 N) sums of
//! [`super::allm`]).
//!
//! For a stencil `c_0 .. c_K` and a sequence `w` of `L` values the sums are
//! `S(m) = sum_{i=0}^{T-1} (sum_k c_k w_{i+km})^2`, `T = L - K m`, for every factor
//! `1 <= m <= (L - 1)/K`. Expanded, `S(m) = sum_k c_k^2 (Q(T + km) - Q(km))
//! + 2 sum_{a<b} c_a c_b X_ab(m)` with `Q` the prefix sums of `w^2` and the lag sums
//! `X_ab(m) = sum_{p=am}^{L-(K-a)m-1} w_p w_{p+(b-a)m}`.
//!
//! **Blocks.** `w` is cut into blocks of `B` values (`B` from `L` alone, about `L/128`).
//! A lag sum over whole blocks `i0 <= i < i1` at lags `l = eB + t` (`0 <= t < B`) is
//! the inverse transform of `sum_i conj(F_i) D_{i+e}`, where `F_i` is the transform of
//! block `i` zero-padded to `2B` and `D_k = F_k + (-1)^f F_{k+1}` that of blocks `k`,
//! `k + 1` side by side: one accumulated spectrum per lag block `e`, read out (inverse
//! transformed) at the block indices where a lag sum's range starts and ends. Each
//! `X_ab(m)` is such a sum over the whole blocks inside its range plus two wedges, the
//! partial blocks at its ends (under one block wide: the factors of a lag block are
//! taken in runs whose ranges start and end in the same blocks), summed by divide and
//! conquer over `m` with small FFT correlations.
//!
//! **Bands.** The factors are taken `H B` at a time (a band: `H` lag blocks of the
//! first lag, `H` set by `K` so that a band holds at most [`SPECTRA`] spectra of `B + 1`
//! complex values, about 0.45 of the series); the sweep of a band runs once over
//! the blocks, transforming each block as it enters one of the sliding windows
//! (`F_i`, and the `D` of each lag `(b - a) m`). So the memory is a fixed fraction of
//! `L`, never proportional to the number of factors, and the cost is about `P` block
//! transforms per band (`P = L/B` blocks, `L/(HB)` bands).
//!
//! **Bits.** Every value depends on `w`, the stencil and `B` only: the spectra are
//! accumulated in block order, the read-out block indices and wedges of a lag block are
//! fixed by the lag block, and parallel work is split into independent jobs whose
//! results are added in a fixed order. Which bands are computed, in which order and on
//! how many threads, changes nothing.
//!
//! **Rounding.** Every part carries a bound: an accumulated read-out
//! `(FFT_ERR_PER_LOG2 log2(2B) + n + 4) eps sum_i ||block_i|| ||blocks_{i+e, i+e+1}||`
//! for `n` accumulated blocks (the transforms' normwise error, and the sequential sum of
//! `n` products in each frequency bin, taken back to the time domain by Parseval and
//! Cauchy–Schwarz); the wedges and the prefix sums as in [`super::allm`].

use super::kernels::fastsum::{dot, fft_size, plans, prefix_squares, Correlator, FFT_ERR_PER_LOG2};
use super::seq::Seq;
use crate::sum::Neumaier;
use rayon::prelude::*;
use realfft::num_complex::Complex;
use realfft::RealFftPlanner;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

/// Blocks the sequence is cut into, about.
const TARGET_BLOCKS: usize = 128;

/// The smallest block (a multiple of 6, as every block length: see [`block_len`]).
const MIN_BLOCK: usize = 240;

/// Spectra a band's sweep holds at most (the windows and the accumulators).
const SPECTRA: usize = 28;

/// Block transforms, or wedges, computed at the same time at most (each needs buffers
/// of a few blocks: the memory must not grow with the number of cores).
const MAX_LANES: usize = 4;

/// Frequency bins of the accumulators updated together (an even number: the bins'
/// parity decides the sign of the second block's term).
const TILE: usize = 2048;

/// Below this many factors a wedge is summed directly.
const WEDGE_BASE: usize = 32;

/// A rectangle of a wedge is summed directly when its number of products is at most
/// this many times `size log2(size)` of the FFT that would replace it.
const RECT_DIRECT_RATIO: f64 = 6.0;

/// The block length for `len` values: a multiple of 6 (so that the factors of a lag
/// block of the second or third lag never straddle two bands) whose double is an FFT
/// size of small primes.
pub(crate) fn block_len(len: usize) -> usize {
    let target = len.div_ceil(TARGET_BLOCKS).max(MIN_BLOCK);
    6 * fft_size(target.div_ceil(6))
}

/// The lag-sum pairs `(a, b)`, `a < b <= K`, in the order of the expansion.
fn pairs(k: usize) -> Vec<(usize, usize)> {
    let mut v = Vec::new();
    for a in 0..=k {
        for b in a + 1..=k {
            v.push((a, b));
        }
    }
    v
}

/// The sums of one band: `S(m)` and its rounding bound for `m` in `m0..m1`.
pub(crate) struct BandSums {
    /// First factor.
    pub(crate) m0: usize,
    /// `S(m)`, indexed by `m - m0`.
    pub(crate) s: Vec<f64>,
    /// Bound on the rounding error of each.
    pub(crate) b: Vec<f64>,
}

/// The stencil sums of one sequence (see the module documentation).
pub(crate) struct Engine<S: Seq> {
    seq: S,
    c: Vec<f64>,
    k: usize,
    len: usize,
    b: usize,
    nblk: usize,
    h: usize,
    /// 2-norm of each block (one more, 0, past the last).
    bnorm: Vec<f64>,
    /// State `(s, c)` of the compensated prefix sums of `w^2` at each block start.
    qck: Vec<(f64, f64)>,
    energy: f64,
    m_max: usize,
}

/// One lag sum's read-outs of a lag block: the accumulated spectrum at the block
/// indices `cut`, each added with `sign` to the pair `term`'s sums of the factors
/// `m_first ..= m_last`.
struct ReadOut {
    cut: usize,
    sign: f64,
    term: usize,
    m_first: usize,
    m_last: usize,
}

/// The accumulated spectrum of one lag block `e` of the lag `kappa m`.
struct Acc {
    kappa: usize,
    e: usize,
    /// The last block index any read-out needs (exclusive).
    end: usize,
    spec: Vec<Complex<f64>>,
    reads: Vec<ReadOut>,
}

/// A wedge of a lag sum: `p` in `[lo(m), pc)` (`left`) or `[pc, hi(m))`, for the
/// factors `m_first ..= m_last`, added to the pair `term`.
struct WedgeJob {
    term: usize,
    a: usize,
    kappa: usize,
    left: bool,
    pc: usize,
    m_first: usize,
    m_last: usize,
}

impl<S: Seq> Engine<S> {
    /// The engine of stencil `c` on `seq`, blocks of [`block_len`].
    pub(crate) fn new(seq: S, c: &[f64]) -> Self {
        let b = block_len(seq.len());
        Self::with_block(seq, c, b)
    }

    /// The engine with blocks of `b` values (any `b >= 2`; tests use small ones).
    pub(crate) fn with_block(seq: S, c: &[f64], b: usize) -> Self {
        assert!(c.len() >= 2 && b >= 2);
        let len = seq.len();
        let k = c.len() - 1;
        let nblk = len.div_ceil(b);
        let mut bnorm = Vec::with_capacity(nblk + 1);
        let mut qck = Vec::with_capacity(nblk + 1);
        let (mut s, mut comp) = (0.0f64, 0.0f64);
        let mut buf = vec![0.0; b];
        for blk in 0..nblk {
            qck.push((s, comp));
            let n = b.min(len - blk * b);
            seq.fill(blk * b, &mut buf[..n]);
            let mut sq = 0.0;
            for &v in &buf[..n] {
                let t = v * v;
                sq += t;
                let mut acc = Neumaier { sum: s, comp };
                acc.add(t);
                (s, comp) = (acc.sum, acc.comp);
            }
            bnorm.push(sq.sqrt());
        }
        bnorm.push(0.0);
        let energy = if len == 0 { 0.0 } else { s + comp };
        // Spectra of a band: the left block, each lag's window (kappa H + 1 blocks) and
        // accumulators (kappa H): 1 + K + H K (K + 1).
        let h = (SPECTRA.saturating_sub(1 + k) / (k * (k + 1))).max(1);
        Engine {
            seq,
            c: c.to_vec(),
            k,
            len,
            b,
            nblk,
            h,
            bnorm,
            qck,
            energy,
            m_max: len.saturating_sub(1) / k,
        }
    }

    /// The largest factor (`K m < L`).
    pub(crate) fn m_max(&self) -> usize {
        self.m_max
    }

    /// The band of factor `m`.
    pub(crate) fn band_of(&self, m: usize) -> usize {
        m / (self.h * self.b)
    }

    /// The factors of band `g`: `(m0, m1)`, `m0..m1`, within `1..=m_max` (empty past
    /// the last band).
    pub(crate) fn band_range(&self, g: usize) -> (usize, usize) {
        let w = self.h * self.b;
        let m0 = (g * w).max(1);
        let m1 = ((g + 1) * w).min(self.m_max + 1);
        (m0, m1.max(m0))
    }

    /// Norm of blocks `k` and `k + 1` together.
    fn seg_norm(&self, k: usize) -> f64 {
        let a = self.bnorm.get(k).copied().unwrap_or(0.0);
        let b = self.bnorm.get(k + 1).copied().unwrap_or(0.0);
        (a * a + b * b).sqrt()
    }

    /// The factors `m` (within `1..=m_max`) whose lag `kappa m` falls in lag block `e`.
    fn factors_of(&self, kappa: usize, e: usize) -> Option<(usize, usize)> {
        let lo = (e * self.b).div_ceil(kappa).max(1);
        let hi = (((e + 1) * self.b - 1) / kappa).min(self.m_max);
        (lo <= hi).then_some((lo, hi))
    }

    /// The sums of band `g`.
    pub(crate) fn band(&self, g: usize) -> BandSums {
        let (m0, m1) = self.band_range(g);
        let nm = m1 - m0;
        let pairs = pairs(self.k);
        if nm == 0 {
            return BandSums {
                m0,
                s: Vec::new(),
                b: Vec::new(),
            };
        }
        let (accs, wedges) = self.plan(&pairs, m0, m1);
        let mut parts = Parts {
            coef: pairs
                .iter()
                .map(|&(a, b)| 2.0 * self.c[a] * self.c[b])
                .collect(),
            m0,
            s: vec![0.0; nm],
            mag: vec![0.0; nm],
            bnd: vec![0.0; nm],
        };
        self.sweep(accs, &mut parts);
        self.wedges(&wedges, m1, &mut parts);
        let (s, b) = self.assemble(m0, m1, &parts);
        BandSums { m0, s, b }
    }

    /// The accumulators and wedges of the band `m0..m1`.
    fn plan(&self, pairs: &[(usize, usize)], m0: usize, m1: usize) -> (Vec<Acc>, Vec<WedgeJob>) {
        let (b, len, k) = (self.b, self.len, self.k);
        let mut accs: BTreeMap<(usize, usize), Acc> = BTreeMap::new();
        let mut wedges = Vec::new();
        for (term, &(a, bb)) in pairs.iter().enumerate() {
            let kappa = bb - a;
            let (e0, e1) = ((kappa * m0) / b, (kappa * (m1 - 1)) / b);
            for e in e0..=e1 {
                let Some((mf, ml)) = self.factors_of(kappa, e) else {
                    continue;
                };
                // Runs of factors whose range starts and ends in the same blocks:
                // whole blocks `i_lo..i_hi` from the accumulated spectrum, the partial
                // blocks at both ends (under one block wide) as wedges.
                let key = |m: usize| {
                    let i_lo = (a * m).div_ceil(b);
                    let i_hi = if bb == k {
                        self.nblk
                    } else {
                        (len - (k - a) * m) / b
                    };
                    (i_lo, i_hi)
                };
                let mut rf = mf;
                while rf <= ml {
                    let (i_lo, i_hi) = key(rf);
                    let mut rl = rf;
                    while rl < ml && key(rl + 1) == (i_lo, i_hi) {
                        rl += 1;
                    }
                    let (of, ol) = (rf.max(m0), rl.min(m1 - 1));
                    let (pc_l, pc_r) = if i_lo < i_hi {
                        if of <= ol {
                            let acc = accs.entry((kappa, e)).or_insert_with(|| Acc {
                                kappa,
                                e,
                                end: 0,
                                spec: Vec::new(),
                                reads: Vec::new(),
                            });
                            // Blocks past `nblk - e` meet only zeros.
                            let last = self.nblk.saturating_sub(e);
                            for (cut, sign) in [(i_lo, -1.0), (i_hi, 1.0)] {
                                let cut = cut.min(last);
                                if cut == 0 {
                                    continue;
                                }
                                acc.end = acc.end.max(cut);
                                acc.reads.push(ReadOut {
                                    cut,
                                    sign,
                                    term,
                                    m_first: of,
                                    m_last: ol,
                                });
                            }
                        }
                        (i_lo * b, i_hi * b)
                    } else {
                        (a * rl, a * rl)
                    };
                    let nonempty = [pc_l > a * rf, pc_r < len - (k - a) * rf];
                    for ((left, pc), keep) in
                        [(true, pc_l), (false, pc_r)].into_iter().zip(nonempty)
                    {
                        if keep && of <= ol {
                            wedges.push(WedgeJob {
                                term,
                                a,
                                kappa,
                                left,
                                pc,
                                m_first: rf,
                                m_last: rl,
                            });
                        }
                    }
                    rf = rl + 1;
                }
            }
        }
        let mut accs: Vec<Acc> = accs.into_values().filter(|a| a.end > 0).collect();
        for acc in &mut accs {
            acc.reads.sort_by_key(|r| r.cut);
        }
        (accs, wedges)
    }

    /// Runs the blocks through the accumulators and adds their read-outs.
    fn sweep(&self, mut accs: Vec<Acc>, parts: &mut Parts) {
        let b = self.b;
        let size = 2 * b;
        let half = b + 1;
        let zero = Complex::new(0.0, 0.0);
        let i_max = accs.iter().map(|a| a.end).max().unwrap_or(0);
        for acc in &mut accs {
            acc.spec = vec![zero; half];
        }
        let (fwd, inv) = plans(size);
        let log2 = (size as f64).log2();
        let eps = f64::EPSILON;
        let mut cache: BTreeMap<usize, Vec<Complex<f64>>> = BTreeMap::new();
        let mut pool: Vec<Vec<Complex<f64>>> = Vec::new();
        let mut lanes: Vec<(Vec<f64>, Vec<Complex<f64>>)> = Vec::new();
        let n_lanes = rayon::current_num_threads().clamp(1, MAX_LANES);
        let scratch_len = fwd.get_scratch_len().max(inv.get_scratch_len());
        let mut read_buf = (vec![zero; half], vec![0.0; size], vec![zero; scratch_len]);
        // Running sums of the read-out bounds, `sum_i ||block_i|| ||blocks i+e, i+e+1||`.
        let mut bsum = vec![0.0f64; accs.len()];
        for i in 0..=i_max {
            // Read-outs of the sums over blocks `< i`.
            for (ai, acc) in accs.iter().enumerate() {
                if !acc.reads.iter().any(|r| r.cut == i) {
                    continue;
                }
                let (spec, out, scratch) = &mut read_buf;
                spec.copy_from_slice(&acc.spec);
                // The DC and Nyquist bins of a real signal's spectrum are real.
                spec[0].im = 0.0;
                spec[half - 1].im = 0.0;
                inv.process_with_scratch(spec, out, scratch)
                    .expect("fft sizes match");
                let scale = 1.0 / size as f64;
                let bound = (FFT_ERR_PER_LOG2 * log2 + i as f64 + 4.0) * eps * bsum[ai];
                for r in acc.reads.iter().filter(|r| r.cut == i) {
                    for m in r.m_first..=r.m_last {
                        let t = acc.kappa * m - acc.e * b;
                        parts.add(r.term, m, r.sign * (out[t] * scale), bound);
                    }
                }
            }
            if i == i_max {
                break;
            }
            // The blocks step `i` needs: `i` and, for each live accumulator, `i + e` and
            // `i + e + 1`.
            let mut needed = vec![i];
            for acc in accs.iter().filter(|a| i < a.end) {
                for blk in [i + acc.e, i + acc.e + 1] {
                    if blk < self.nblk {
                        needed.push(blk);
                    }
                }
            }
            needed.sort_unstable();
            needed.dedup();
            let stale: Vec<usize> = cache
                .keys()
                .copied()
                .filter(|k| needed.binary_search(k).is_err())
                .collect();
            for k in stale {
                pool.push(cache.remove(&k).expect("listed"));
            }
            let missing: Vec<usize> = needed
                .iter()
                .copied()
                .filter(|k| !cache.contains_key(k))
                .collect();
            // A few transforms at a time (each lane holds an input and a scratch
            // buffer; the first step of a band fills whole windows).
            for group in missing.chunks(n_lanes) {
                while lanes.len() < group.len() {
                    lanes.push((vec![0.0; size], vec![zero; scratch_len]));
                }
                let mut outs: Vec<Vec<Complex<f64>>> = group
                    .iter()
                    .map(|_| pool.pop().unwrap_or_else(|| vec![zero; half]))
                    .collect();
                outs.par_iter_mut()
                    .zip(lanes.par_iter_mut())
                    .zip(group.par_iter())
                    .for_each(|((out, (buf, scratch)), &blk)| {
                        let n = b.min(self.len - blk * b);
                        self.seq.fill(blk * b, &mut buf[..n]);
                        buf[n..].fill(0.0);
                        fwd.process_with_scratch(buf, out, scratch)
                            .expect("fft sizes match");
                    });
                for (&blk, out) in group.iter().zip(outs) {
                    cache.insert(blk, out);
                }
            }
            let fi = &cache[&i];
            let cache = &cache;
            let nb = self.nblk;
            // The live accumulators, a tile of frequency bins at a time on each thread:
            // a tile of `F_i` and of the window blocks serves every accumulator while it
            // is in cache (each bin's sum gets the same product whatever the tiling).
            let mut tiles: Vec<Vec<TileOf<'_>>> =
                (0..half.div_ceil(TILE)).map(|_| Vec::new()).collect();
            for (acc, bs) in accs.iter_mut().zip(bsum.iter_mut()) {
                if i < acc.end && i + acc.e < nb {
                    *bs += self.bnorm[i] * self.seg_norm(i + acc.e);
                    let e = acc.e;
                    for (t, chunk) in acc.spec.chunks_mut(TILE).enumerate() {
                        tiles[t].push((chunk, e));
                    }
                }
            }
            tiles.into_par_iter().enumerate().for_each(|(t, list)| {
                let lo = t * TILE;
                for (chunk, e) in list {
                    let hi = lo + chunk.len();
                    let f1 = &cache[&(i + e)][lo..hi];
                    match cache.get(&(i + e + 1)) {
                        Some(f2) => mac_pair(chunk, &fi[lo..hi], f1, &f2[lo..hi]),
                        None => mac(chunk, &fi[lo..hi], f1),
                    }
                }
            });
        }
    }

    /// Adds the wedges of the band's lag sums.
    fn wedges(&self, jobs: &[WedgeJob], m1: usize, parts: &mut Parts) {
        // The band's correlations share their plans, dropped after the band.
        let planner = Arc::new(Mutex::new(RealFftPlanner::new()));
        // A few wedges at a time (as many as the threads, at most MAX_LANES: each holds
        // buffers of a few blocks), added in job order. Their
        // buffers are made here, at full size, so that the threads allocate nothing
        // large: the allocator would keep what each thread freed for that thread.
        let at_once = rayon::current_num_threads().clamp(1, MAX_LANES);
        for group in jobs.chunks(at_once) {
            let mut work: Vec<Wedge> = group
                .iter()
                .map(|j| Wedge::new(self, j, Correlator::with_plans(Arc::clone(&planner))))
                .collect();
            work.par_iter_mut().zip(group).for_each(|(w, j)| {
                if j.left {
                    w.left(j.m_first, j.m_last + 1, j.pc);
                } else {
                    w.right(j.m_first, j.m_last + 1, j.pc);
                }
            });
            for (j, w) in group.iter().zip(&work) {
                for m in j.m_first.max(parts.m0)..=j.m_last.min(m1 - 1) {
                    let o = m - j.m_first;
                    parts.add(j.term, m, w.val[o], w.bnd[o]);
                }
            }
        }
    }

    /// `q[j] = sum_{i<j} w_i^2` (compensated, the bits of `prefix_squares`) for `j` in
    /// `lo..=hi`.
    fn q_range(&self, lo: usize, hi: usize) -> Vec<f64> {
        let b = self.b;
        let blk = (lo / b).min(self.nblk.saturating_sub(1));
        let start = blk * b;
        let (mut s, mut comp) = self.qck.get(blk).copied().unwrap_or((0.0, 0.0));
        let mut out = Vec::with_capacity(hi - lo + 1);
        let mut buf = vec![0.0; (hi - start).min(self.len - start)];
        self.seq.fill(start, &mut buf);
        for j in start..=hi {
            if j >= lo {
                out.push(if j == 0 { 0.0 } else { s + comp });
            }
            if j < hi && j < self.len {
                let mut acc = Neumaier { sum: s, comp };
                acc.add(buf[j - start] * buf[j - start]);
                (s, comp) = (acc.sum, acc.comp);
            }
        }
        out
    }

    /// `S(m)` and its bound from the lag sums, as `stencil_sums` assembles them.
    fn assemble(&self, m0: usize, m1: usize, parts: &Parts) -> (Vec<f64>, Vec<f64>) {
        let (k, len, c) = (self.k, self.len, &self.c);
        let last = m1 - 1;
        // q at k m (k = 1..=K) and at L - (K - k) m (k = 0..K).
        let heads: Vec<Vec<f64>> = (1..=k).map(|kk| self.q_range(kk * m0, kk * last)).collect();
        let tails: Vec<Vec<f64>> = (0..k)
            .map(|kk| self.q_range(len - (k - kk) * last, len - (k - kk) * m0))
            .collect();
        let q = |kk: usize, m: usize, tail: bool| -> f64 {
            if tail {
                if kk == k {
                    return if len == 0 { 0.0 } else { self.energy };
                }
                tails[kk][(len - (k - kk) * m) - (len - (k - kk) * last)]
            } else if kk == 0 {
                0.0
            } else {
                heads[kk - 1][kk * m - kk * m0]
            }
        };
        let eps = f64::EPSILON;
        let q_err = 4.0 * eps * self.energy;
        // The squares' K + 1 windows, and up to four parts (two read-outs, two wedges)
        // of each lag sum, added one after the other.
        let n_terms = (k + 1 + 4 * (k * (k + 1) / 2) + 1) as f64;
        let mut vals = Vec::with_capacity(m1 - m0);
        let mut bnds = Vec::with_capacity(m1 - m0);
        for m in m0..m1 {
            let (mut s, mut mag, mut err) = (0.0, 0.0, 0.0);
            for (kk, &ck) in c.iter().enumerate() {
                let v = ck * ck * (q(kk, m, true) - q(kk, m, false));
                s += v;
                mag += v.abs();
                err += ck * ck * q_err;
            }
            let i = m - m0;
            s += parts.s[i];
            mag += parts.mag[i];
            err += parts.bnd[i];
            err += n_terms * eps * mag;
            vals.push(s);
            bnds.push(err);
        }
        (vals, bnds)
    }
}

/// A tile of one accumulator and the lag block `e` it belongs to.
type TileOf<'a> = (&'a mut [Complex<f64>], usize);

/// `acc += conj(a) (b + (-1)^f c)` bin by bin (`c`: the next block, shifted by `B` in
/// the `2B`-periodic transform).
fn mac_pair(acc: &mut [Complex<f64>], a: &[Complex<f64>], b: &[Complex<f64>], c: &[Complex<f64>]) {
    let n = acc.len();
    let (acc2, rest) = acc.split_at_mut(n - n % 2);
    for (((s, a), b), c) in acc2
        .chunks_exact_mut(2)
        .zip(a.chunks_exact(2))
        .zip(b.chunks_exact(2))
        .zip(c.chunks_exact(2))
    {
        s[0] += a[0].conj() * (b[0] + c[0]);
        s[1] += a[1].conj() * (b[1] - c[1]);
    }
    if let Some(s) = rest.first_mut() {
        let f = n - 1;
        let d = if f.is_multiple_of(2) {
            b[f] + c[f]
        } else {
            b[f] - c[f]
        };
        *s += a[f].conj() * d;
    }
}

/// `acc += conj(a) b` bin by bin.
fn mac(acc: &mut [Complex<f64>], a: &[Complex<f64>], b: &[Complex<f64>]) {
    for ((s, a), b) in acc.iter_mut().zip(a).zip(b) {
        *s += a.conj() * b;
    }
}

/// The lag sums of a band, each part (a read-out or a wedge) added to `S(m)` times its
/// pair's coefficient `2 c_a c_b` as it comes: the sum, the sum of the parts' absolute
/// values and of their bounds.
struct Parts {
    coef: Vec<f64>,
    m0: usize,
    s: Vec<f64>,
    mag: Vec<f64>,
    bnd: Vec<f64>,
}

impl Parts {
    fn add(&mut self, term: usize, m: usize, v: f64, bound: f64) {
        let (f, i) = (self.coef[term], m - self.m0);
        self.s[i] += f * v;
        self.mag[i] += f.abs() * v.abs();
        self.bnd[i] += f.abs() * bound;
    }
}

/// The data of one wedge and its divide and conquer over the factors.
struct Wedge {
    /// `w[a_lo ..]` (the wedge's `p`) and `w[b_lo ..]` (its partners).
    a_lo: usize,
    wa: Vec<f64>,
    b_lo: usize,
    wb: Vec<f64>,
    qa: Vec<f64>,
    qb: Vec<f64>,
    /// `lo(m) = a m` (left wedges), `hi(m) = len - beta m` (right wedges).
    a: usize,
    beta: usize,
    len: usize,
    kappa: usize,
    m_first: usize,
    corr: Correlator,
    tmp: Vec<f64>,
    val: Vec<f64>,
    bnd: Vec<f64>,
}

impl Wedge {
    fn new<S: Seq>(e: &Engine<S>, j: &WedgeJob, corr: Correlator) -> Wedge {
        let (len, kappa) = (e.len, j.kappa);
        let beta = e.k - j.a;
        let (a_lo, a_hi) = if j.left {
            (j.a * j.m_first, j.pc)
        } else {
            (j.pc, len - beta * j.m_first)
        };
        let a_hi = a_hi.max(a_lo);
        let b_lo = a_lo + kappa * j.m_first;
        let b_hi = a_hi + kappa * j.m_last;
        let mut wa = vec![0.0; a_hi - a_lo];
        e.seq.fill(a_lo, &mut wa);
        let mut wb = vec![0.0; b_hi - b_lo];
        e.seq.fill(b_lo, &mut wb);
        let nm = j.m_last - j.m_first + 1;
        let mut corr = corr;
        corr.reserve(wb.len());
        Wedge {
            tmp: Vec::with_capacity(wb.len()),
            qa: prefix_squares(&wa),
            qb: prefix_squares(&wb),
            a_lo,
            wa,
            b_lo,
            wb,
            a: j.a,
            beta,
            len,
            kappa,
            m_first: j.m_first,
            corr,
            val: vec![0.0; nm],
            bnd: vec![0.0; nm],
        }
    }

    fn norm_a(&self, p0: usize, p1: usize) -> f64 {
        (self.qa[p1 - self.a_lo] - self.qa[p0 - self.a_lo])
            .max(0.0)
            .sqrt()
    }

    fn norm_b(&self, p0: usize, p1: usize) -> f64 {
        (self.qb[p1 - self.b_lo] - self.qb[p0 - self.b_lo])
            .max(0.0)
            .sqrt()
    }

    /// Adds `sum_{p0 <= p < p1} w_p w_{p + kappa m}` for `m` in `m0..m1`.
    fn rect(&mut self, p0: usize, p1: usize, m0: usize, m1: usize) {
        if p1 <= p0 || m1 <= m0 {
            return;
        }
        let (np, nm, kappa) = (p1 - p0, m1 - m0, self.kappa);
        let b0 = p0 + kappa * m0;
        let b1 = p1 + kappa * (m1 - 1);
        let size = fft_size(b1 - b0) as f64;
        let a = &self.wa[p0 - self.a_lo..p1 - self.a_lo];
        if ((np * nm) as f64) <= RECT_DIRECT_RATIO * size * size.log2() || np <= 16 {
            let na = self.norm_a(p0, p1);
            for m in m0..m1 {
                let off = p0 + kappa * m - self.b_lo;
                let s = dot(a, &self.wb[off..off + np]);
                let e = np as f64 * f64::EPSILON * na * self.norm_b(p0 + kappa * m, p1 + kappa * m);
                self.val[m - self.m_first] += s;
                self.bnd[m - self.m_first] += e;
            }
            return;
        }
        let nlags = kappa * (nm - 1) + 1;
        let mut tmp = std::mem::take(&mut self.tmp);
        tmp.resize(nlags, 0.0);
        let bs = &self.wb[b0 - self.b_lo..b1 - self.b_lo];
        let size = self.corr.correlate(a, bs, &mut tmp);
        let e = FFT_ERR_PER_LOG2
            * f64::EPSILON
            * (size as f64).log2()
            * self.norm_a(p0, p1)
            * self.norm_b(b0, b1);
        for m in m0..m1 {
            self.val[m - self.m_first] += tmp[kappa * (m - m0)];
            self.bnd[m - self.m_first] += e;
        }
        self.tmp = tmp;
    }

    /// Adds `p` in `[a m, pc)` for `m` in `m0..m1` (`a m <= pc`).
    fn left(&mut self, m0: usize, m1: usize, pc: usize) {
        if m1 - m0 <= WEDGE_BASE {
            for m in m0..m1 {
                self.rect(self.a * m, pc, m, m + 1);
            }
            return;
        }
        let mid = m0 + (m1 - m0) / 2;
        let cut = (self.a * (mid - 1)).min(pc);
        self.rect(cut, pc, m0, mid);
        self.left(m0, mid, cut);
        self.left(mid, m1, pc);
    }

    /// Adds `p` in `[pc, len - beta m)` for `m` in `m0..m1`.
    fn right(&mut self, m0: usize, m1: usize, pc: usize) {
        let (len, beta) = (self.len, self.beta);
        let hi = |m: usize| (len - beta * m).max(pc);
        if m1 - m0 <= WEDGE_BASE {
            for m in m0..m1 {
                self.rect(pc, hi(m), m, m + 1);
            }
            return;
        }
        let mid = m0 + (m1 - m0) / 2;
        let cut = hi(mid - 1);
        self.rect(pc, cut, m0, mid);
        self.right(m0, mid, cut);
        self.right(mid, m1, pc);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{cumsum, phase_from_rate, white};
    use crate::variance::allm::remove_poly;

    struct Slice<'a>(&'a [f64]);
    impl Seq for Slice<'_> {
        fn len(&self) -> usize {
            self.0.len()
        }
        fn fill(&self, start: usize, out: &mut [f64]) {
            for (j, o) in out.iter_mut().enumerate() {
                *o = self.0.get(start + j).copied().unwrap_or(0.0);
            }
        }
    }

    use super::super::allm::direct_stencil;

    fn all(e: &Engine<Slice<'_>>) -> (Vec<f64>, Vec<f64>) {
        let (mut s, mut b) = (Vec::new(), Vec::new());
        let mut g = 0;
        loop {
            let (m0, m1) = e.band_range(g);
            if m0 > e.m_max() {
                break;
            }
            let band = e.band(g);
            assert_eq!(band.m0, m0);
            assert_eq!(band.s.len(), m1 - m0);
            s.extend(band.s);
            b.extend(band.b);
            g += 1;
        }
        (s, b)
    }

    /// Every factor of every band against the double-double direct sums, for stencils of
    /// one to three differences, blocks small and large against the series (so that
    /// cores, wedges and read-outs all take part), and the bound holds.
    #[test]
    fn bands_match_direct_and_bounds_hold() {
        for (seed, n) in [(1u64, 200usize), (2, 517), (3, 1999)] {
            let r = white(n, seed);
            let x = phase_from_rate(&r, 1.0);
            let rw = phase_from_rate(&cumsum(&r), 1.0);
            for w in [remove_poly(&x, 1), remove_poly(&rw, 1), remove_poly(&r, 0)] {
                for c in [&[1.0, -2.0, 1.0][..], &[-1.0, 3.0, -3.0, 1.0], &[1.0, -1.0]] {
                    for blk in [5usize, 13, 48, 240, 4096] {
                        let e = Engine::with_block(Slice(&w), c, blk);
                        let (v, b) = all(&e);
                        assert_eq!(v.len(), (w.len() - 1) / (c.len() - 1));
                        for (i, (&vm, &bm)) in v.iter().zip(&b).enumerate() {
                            let m = i + 1;
                            let d = direct_stencil(&w, c, m);
                            assert!(
                                (vm - d).abs() <= bm + 1e-13 * d.abs(),
                                "n={n} c={c:?} B={blk} m={m}: {vm} vs {d}, bound {bm}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// The bound is not absurdly loose: measured errors below 1/10 of it.
    #[test]
    fn bound_is_realistic() {
        let n = 8191;
        let r = white(n, 2);
        for x in [phase_from_rate(&r, 0.5), phase_from_rate(&cumsum(&r), 0.5)] {
            let z = remove_poly(&x, 1);
            let e = Engine::new(Slice(&z), &[1.0, -2.0, 1.0]);
            let (v, b) = all(&e);
            let mut worst = 0.0f64;
            for m in (1..=n / 2).step_by(7) {
                let d = direct_stencil(&z, &[1.0, -2.0, 1.0], m);
                worst = worst.max((v[m - 1] - d).abs() / b[m - 1]);
            }
            assert!(worst < 0.1, "max error/bound {worst:.3e}");
        }
    }

    /// Bands in any order and on any number of threads give the same bits.
    #[test]
    fn bits_do_not_depend_on_order_or_threads() {
        let x = phase_from_rate(&white(30_000, 5), 1.0);
        let z = remove_poly(&x, 1);
        let e = Engine::new(Slice(&z), &[1.0, -2.0, 1.0]);
        let (v, _) = all(&e);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let last = e.band_of(e.m_max());
        for g in (0..=last).rev().step_by(3) {
            let band = one.install(|| e.band(g));
            for (i, s) in band.s.iter().enumerate() {
                assert_eq!(s.to_bits(), v[band.m0 + i - 1].to_bits(), "band {g}");
            }
        }
    }
}
