//! Time-interval-error statistics: MTIE and TIE rms (NIST SP 1065 §5.2.16–5.2.17).

use std::collections::VecDeque;

/// Maximum time interval error (NIST SP 1065 §5.2.16 eq. 34):
///
/// `MTIE(tau) = max_{1 <= i <= N-m} ( max_{i <= j <= i+m} x_j - min_{i <= j <= i+m} x_j )`
///
/// over `N` phase points: the largest peak-to-peak phase excursion in any window of
/// `m + 1` points. Computed exactly with monotone deques (sliding max / min), O(N) per tau.
/// Returns (MTIE^2, number of windows `N - m`) so that the curve's `deviation` is MTIE.
pub fn mtie(x: &[f64], _tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    let len = x.len();
    if m == 0 || len < m + 2 {
        return None;
    }
    let w = m + 1;
    let mut maxq: VecDeque<usize> = VecDeque::with_capacity(w);
    let mut minq: VecDeque<usize> = VecDeque::with_capacity(w);
    let mut best = 0.0f64;
    for j in 0..len {
        while maxq.back().is_some_and(|&k| x[k] <= x[j]) {
            maxq.pop_back();
        }
        maxq.push_back(j);
        while minq.back().is_some_and(|&k| x[k] >= x[j]) {
            minq.pop_back();
        }
        minq.push_back(j);
        if j + 1 >= w {
            let start = j + 1 - w;
            while maxq.front().is_some_and(|&k| k < start) {
                maxq.pop_front();
            }
            while minq.front().is_some_and(|&k| k < start) {
                minq.pop_front();
            }
            let pp = x[maxq[0]] - x[minq[0]];
            best = best.max(pp);
        }
    }
    Some((best * best, len - m))
}

/// MTIE at every factor of `ms` (increasing, as [`mtie`] gives each) from one table of
/// window extrema built by doubling (the sparse table of range-extremum queries, Bender
/// & Farach-Colton 2000, kept at one level at a time): level `l` holds
/// `max x[i .. i + 2^l)` and `min` for every `i`, built from level `l - 1` in one pass,
/// and a window of `w = m + 1` points with `2^l <= w < 2^(l+1)` is the union of the two
/// level-`l` windows starting at `i` and `i + w - 2^l`. Every tau then costs one
/// branch-free pass of two loads, a max, a min and a subtraction per window, where the
/// sliding deques cost a branchy pass each; the levels cost `log2(m_max)` passes in
/// all. The values are [`mtie`]'s, bit for bit (maxima and minima are exact). Holds
/// two arrays the size of `x`.
pub fn mtie_many(x: &[f64], ms: &[usize]) -> Vec<Option<(f64, usize)>> {
    use rayon::prelude::*;
    debug_assert!(ms.windows(2).all(|w| w[0] < w[1]));
    let len = x.len();
    let (mut hi, mut lo) = (x.to_vec(), x.to_vec());
    // The width 2^l of the windows `hi` and `lo` hold.
    let mut width = 1usize;
    let mut out = Vec::with_capacity(ms.len());
    let mut k = 0;
    while k < ms.len() {
        let w = ms[k] + 1;
        if ms[k] == 0 || len < ms[k] + 2 {
            out.push(None);
            k += 1;
            continue;
        }
        while 2 * width <= w {
            // Level l + 1 from level l: valid starts shrink to len - 2 width + 1.
            let valid = len + 1 - 2 * width;
            for i in 0..valid {
                hi[i] = hi[i].max(hi[i + width]);
                lo[i] = lo[i].min(lo[i + width]);
            }
            width *= 2;
        }
        // The factors this level serves, in parallel.
        let mut e = k;
        while e < ms.len() && ms[e] + 1 < 2 * width && len >= ms[e] + 2 {
            e += 1;
        }
        let (hi, lo) = (&hi, &lo);
        let vals: Vec<Option<(f64, usize)>> = ms[k..e]
            .par_iter()
            .map(|&m| {
                let w = m + 1;
                let windows = len - m;
                let s = w - width;
                let pp = widest(
                    &hi[..windows],
                    &hi[s..s + windows],
                    &lo[..windows],
                    &lo[s..s + windows],
                );
                Some((pp * pp, windows))
            })
            .collect();
        out.extend(vals);
        k = e;
    }
    out
}

/// `max_i (max(a[i], b[i]) - min(c[i], d[i]))` (0 for none), in eight independent
/// lanes so that it vectorizes.
fn widest(a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> f64 {
    const L: usize = 8;
    let pick = |p: f64, q: f64| if p > q { p } else { q };
    let low = |p: f64, q: f64| if p < q { p } else { q };
    let mut acc = [0.0f64; L];
    let n = a.len() / L * L;
    for j in (0..n).step_by(L) {
        for l in 0..L {
            let i = j + l;
            acc[l] = pick(acc[l], pick(a[i], b[i]) - low(c[i], d[i]));
        }
    }
    let mut best = acc.iter().copied().fold(0.0, pick);
    for i in n..a.len() {
        best = pick(best, pick(a[i], b[i]) - low(c[i], d[i]));
    }
    best
}

/// RMS time interval error (NIST SP 1065 §5.2.17 eq. 35):
///
/// `TIE rms(tau) = sqrt( 1/(N - m) * sum_{i=1}^{N-m} (x_{i+m} - x_i)^2 )`
///
/// over `N` phase points. Returns (TIE rms^2, number of terms `N - m`).
pub fn tierms(x: &[f64], _tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    let len = x.len();
    if m == 0 || len < m + 2 {
        return None;
    }
    let terms = len - m;
    let mut acc = [0.0f64; 4];
    let chunks = terms / 4;
    for k in 0..chunks {
        for (l, a) in acc.iter_mut().enumerate() {
            let i = 4 * k + l;
            let d = x[i + m] - x[i];
            *a += d * d;
        }
    }
    let mut tail = 0.0;
    for i in 4 * chunks..terms {
        let d = x[i + m] - x[i];
        tail += d * d;
    }
    let s = (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail;
    Some((s / terms as f64, terms))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prec::FAST_VS_NAIVE_REL;
    use crate::testutil::{assert_rel, phase_from_rate, white};

    fn naive_mtie(x: &[f64], m: usize) -> (f64, usize) {
        let mut best = 0.0f64;
        let mut count = 0;
        for i in 0..x.len() - m {
            let win = &x[i..=i + m];
            let hi = win.iter().cloned().fold(f64::MIN, f64::max);
            let lo = win.iter().cloned().fold(f64::MAX, f64::min);
            best = best.max(hi - lo);
            count += 1;
        }
        (best, count)
    }

    fn naive_tierms(x: &[f64], m: usize) -> (f64, usize) {
        let d: Vec<f64> = (0..x.len() - m).map(|i| x[i + m] - x[i]).collect();
        (
            (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt(),
            d.len(),
        )
    }

    #[test]
    fn fast_matches_naive() {
        for seed in 0..4u64 {
            for &n in &[1usize, 2, 5, 16, 100, 333] {
                let y: Vec<f64> = white(n, seed).iter().map(|v| v + 0.2).collect();
                let x = phase_from_rate(&y, 1.0);
                for m in 1..n {
                    let (v, t) = mtie(&x, 1.0, m).unwrap();
                    let (vn, tn) = naive_mtie(&x, m);
                    assert_eq!(t, tn);
                    assert_rel(v.sqrt(), vn, FAST_VS_NAIVE_REL, "mtie");
                    let (v, t) = tierms(&x, 1.0, m).unwrap();
                    let (vn, tn) = naive_tierms(&x, m);
                    assert_eq!(t, tn);
                    assert_rel(v.sqrt(), vn, FAST_VS_NAIVE_REL, "tierms");
                }
                assert!(mtie(&x, 1.0, n).is_none());
                let ms: Vec<usize> = (1..=n + 1).collect();
                let many = mtie_many(&x, &ms);
                for (&m, v) in ms.iter().zip(&many) {
                    let one = mtie(&x, 1.0, m);
                    assert_eq!(
                        v.map(|(v, t)| (v.to_bits(), t)),
                        one.map(|(v, t)| (v.to_bits(), t)),
                        "m={m}"
                    );
                    if let Some((v, _)) = v {
                        let naive = naive_mtie(&x, m).0;
                        assert_eq!(v.to_bits(), (naive * naive).to_bits(), "m={m}");
                    }
                }
                // A sparse grid (octave factors) from the same table.
                let octave: Vec<usize> = (0..12).map(|j| 1usize << j).filter(|&m| m < n).collect();
                let sparse = mtie_many(&x, &octave);
                for (&m, v) in octave.iter().zip(&sparse) {
                    assert_eq!(*v, mtie(&x, 1.0, m), "m={m}");
                }
            }
        }
    }
}
