//! Allan variance (overlapping and not) and the classical variance.

use super::kernels::{oavar_sums, sum_sq_second_diff};

/// Overlapping Allan variance at `tau = m * tau0` (NIST SP 1065 eq. 11, phase form):
///
/// `AVAR(tau) = 1 / (2 tau^2 (N - 2m + 1)) * sum_{i=0}^{N-2m} (x_{i+2m} - 2 x_{i+m} + x_i)^2`
///
/// on the `N + 1` angle points `x`. O(N) per tau: the angle array is the running sum of
/// the rate, so every term costs three loads. Returns (variance, number of terms).
pub fn oavar(x: &[f64], tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    let n = x.len().checked_sub(1)?;
    if m == 0 || n < 2 * m {
        return None;
    }
    let terms = n - 2 * m + 1;
    let a = &x[..terms];
    let b = &x[m..m + terms];
    let c = &x[2 * m..2 * m + terms];
    let sum = sum_sq_second_diff(a, b, c);
    let tau = m as f64 * tau0_s;
    Some((sum / (2.0 * tau * tau * terms as f64), terms))
}

/// [`oavar`] at several factors (any order), as [`oavar`] would return each (the same
/// bits), from one cache-blocked pass over the array (`oavar_sums`). Measured on
/// 1e7 samples, octave grid, one thread: 0.16–0.18 s in one pass against 0.20–0.27 s
/// with the factors above 2^16 in a pass each (their `x_{i+m}` and `x_{i+2m}` streams
/// are shared between neighbouring octaves, so one pass reads each once).
pub fn oavar_fused(x: &[f64], tau0_s: f64, ms: &[usize]) -> Vec<Option<(f64, usize)>> {
    let n = x.len().saturating_sub(1);
    let valid: Vec<usize> = ms
        .iter()
        .copied()
        .filter(|&m| m > 0 && n >= 2 * m)
        .collect();
    let mut sums = oavar_sums(x, &valid).into_iter();
    ms.iter()
        .map(|&m| {
            if m == 0 || n < 2 * m {
                return None;
            }
            let sum = sums.next().expect("one sum per valid factor");
            let terms = n - 2 * m + 1;
            let tau = m as f64 * tau0_s;
            Some((sum / (2.0 * tau * tau * terms as f64), terms))
        })
        .collect()
}

/// Gap-tolerant overlapping Allan variance. `missing` is the series' gap prefix count
/// ([`crate::Series::missing_prefix`]: `missing[k]` missing rate samples among
/// `y_0 .. y_{k-1}`).
///
/// Rule (after NIST SP 1065 §6.4 on gaps: a statistic should skip, not bridge, the
/// missing data): the term `i` of SP 1065 eq. 11 spans the rate samples
/// `y_i .. y_{i+2m-1}`; it is used only when none of them is missing
/// (`missing[i + 2m] == missing[i]`), and the variance is the mean over the used terms.
/// The reported number of terms is the number used. A missing angle point makes both
/// rate samples next to it missing. Returns `None` when no term is usable. O(N) per tau.
pub fn oavar_gaps(x: &[f64], missing: &[u32], tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    let n = x.len().checked_sub(1)?;
    if m == 0 || n < 2 * m || missing.len() != x.len() {
        return None;
    }
    let mut sum = 0.0;
    let mut used = 0usize;
    for i in 0..=(n - 2 * m) {
        if missing[i + 2 * m] == missing[i] {
            let d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
            sum += d * d;
            used += 1;
        }
    }
    if used == 0 {
        return None;
    }
    let tau = m as f64 * tau0_s;
    Some((sum / (2.0 * tau * tau * used as f64), used))
}

/// Non-overlapping Allan variance (NIST SP 1065 eq. 7 in phase form): the overlapping
/// sum with the start index stepped by m. Returns (variance, number of terms).
pub fn avar(x: &[f64], tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    let n = x.len().checked_sub(1)?;
    if m == 0 || n < 2 * m {
        return None;
    }
    let terms = (n - 2 * m) / m + 1;
    let mut sum = 0.0;
    for j in 0..terms {
        let i = j * m;
        let d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
        sum += d * d;
    }
    let tau = m as f64 * tau0_s;
    Some((sum / (2.0 * tau * tau * terms as f64), terms))
}

/// Classical variance: the sample variance (divisor n - 1) of the `floor(N/m)`
/// non-overlapping m-sample means of the rate (docs/conventions.md §3). Returns (variance, number of
/// means).
pub fn classical(x: &[f64], tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    let n = x.len().checked_sub(1)?;
    if m == 0 || n < 2 * m {
        return None;
    }
    let blocks = n / m;
    let tau = m as f64 * tau0_s;
    let mean_of = |j: usize| (x[(j + 1) * m] - x[j * m]) / tau;
    let grand = (x[blocks * m] - x[0]) / (blocks as f64 * tau);
    let mut ss = 0.0;
    for j in 0..blocks {
        let d = mean_of(j) - grand;
        ss += d * d;
    }
    Some((ss / (blocks - 1) as f64, blocks))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::prec::{FAST_VS_NAIVE_REL, PUBLISHED_REL};
    use crate::testutil::{assert_rel, nbs14_1000, phase_from_rate, white};

    /// Naive OAVAR straight from the rate form (SP 1065 eq. 10): averages of m rate
    /// samples, overlapping, no angle array.
    fn naive_oavar(y: &[f64], m: usize) -> (f64, usize) {
        let n = y.len();
        let mean = |s: usize| y[s..s + m].iter().sum::<f64>() / m as f64;
        let mut sum = 0.0;
        let mut count = 0;
        for i in 0..=(n - 2 * m) {
            let d = mean(i + m) - mean(i);
            sum += d * d;
            count += 1;
        }
        (sum / (2.0 * count as f64), count)
    }

    fn naive_avar(y: &[f64], m: usize) -> (f64, usize) {
        let means: Vec<f64> = y
            .chunks_exact(m)
            .map(|c| c.iter().sum::<f64>() / m as f64)
            .collect();
        let mut sum = 0.0;
        for w in means.windows(2) {
            sum += (w[1] - w[0]).powi(2);
        }
        (sum / (2.0 * (means.len() - 1) as f64), means.len() - 1)
    }

    fn naive_classical(y: &[f64], m: usize) -> (f64, usize) {
        let means: Vec<f64> = y
            .chunks_exact(m)
            .map(|c| c.iter().sum::<f64>() / m as f64)
            .collect();
        let mu = means.iter().sum::<f64>() / means.len() as f64;
        let ss: f64 = means.iter().map(|v| (v - mu).powi(2)).sum();
        (ss / (means.len() - 1) as f64, means.len())
    }

    #[test]
    fn fast_matches_naive_over_many_n_and_m() {
        for seed in 0..6u64 {
            for &n in &[4usize, 5, 7, 16, 33, 100, 257, 1000] {
                // An offset makes the angle grow, which stresses cancellation.
                let y: Vec<f64> = white(n, seed).iter().map(|v| v + 10.0).collect();
                let tau0 = 0.25;
                let x = phase_from_rate(&y, tau0);
                for m in 1..=n / 2 {
                    let (v, t) = oavar(&x, tau0, m).unwrap();
                    let (vn, tn) = naive_oavar(&y, m);
                    assert_eq!(t, tn);
                    assert_rel(v, vn, FAST_VS_NAIVE_REL, "oavar");
                    let (v, t) = avar(&x, tau0, m).unwrap();
                    let (vn, tn) = naive_avar(&y, m);
                    assert_eq!(t, tn, "avar terms n={n} m={m}");
                    assert_rel(v, vn, FAST_VS_NAIVE_REL, "avar");
                    let (v, t) = classical(&x, tau0, m).unwrap();
                    let (vn, tn) = naive_classical(&y, m);
                    assert_eq!(t, tn);
                    assert_rel(v, vn, FAST_VS_NAIVE_REL, "classical");
                }
                assert!(oavar(&x, tau0, n / 2 + 1).is_none());
            }
        }
    }

    #[test]
    fn nbs14_published_values() {
        // NIST SP 1065 p. 108, NBS14 1000-point set (refdata/allantools/nbs14_reference_values.txt).
        let y = nbs14_1000();
        let x = phase_from_rate(&y, 1.0);
        let adev = [(1, 2.922319e-01), (10, 9.965736e-02), (100, 3.897804e-02)];
        let oadev = [(1, 2.922319e-01), (10, 9.159953e-02), (100, 3.241343e-02)];
        for (m, v) in adev {
            assert_rel(avar(&x, 1.0, m).unwrap().0.sqrt(), v, PUBLISHED_REL, "adev");
        }
        for (m, v) in oadev {
            assert_rel(
                oavar(&x, 1.0, m).unwrap().0.sqrt(),
                v,
                PUBLISHED_REL,
                "oadev",
            );
        }
        // NBS14 10-point set.
        let y10 = [
            892.0, 809.0, 823.0, 798.0, 671.0, 644.0, 883.0, 903.0, 677.0,
        ];
        let x10 = phase_from_rate(&y10, 1.0);
        assert_rel(
            avar(&x10, 1.0, 1).unwrap().0.sqrt(),
            91.22945,
            PUBLISHED_REL,
            "adev10",
        );
        assert_rel(
            avar(&x10, 1.0, 2).unwrap().0.sqrt(),
            115.8082,
            PUBLISHED_REL,
            "adev10",
        );
        assert_rel(
            oavar(&x10, 1.0, 2).unwrap().0.sqrt(),
            85.95287,
            PUBLISHED_REL,
            "oadev10",
        );
    }

    /// Naive gap-tolerant OAVAR on rate samples with NaN for missing ones.
    fn naive_oavar_gaps(y: &[f64], m: usize) -> Option<(f64, usize)> {
        let mean = |s: usize| y[s..s + m].iter().sum::<f64>() / m as f64;
        let mut sum = 0.0;
        let mut count = 0;
        for i in 0..=(y.len() - 2 * m) {
            let d = mean(i + m) - mean(i);
            if d.is_finite() {
                sum += d * d;
                count += 1;
            }
        }
        (count > 0).then(|| (sum / (2.0 * count as f64), count))
    }

    #[test]
    fn gaps_match_naive() {
        use crate::series::PhaseBuilder;
        for seed in 0..4u64 {
            let n = 300;
            let mut y = white(n, seed);
            let mark = white(n, seed + 100);
            for (v, r) in y.iter_mut().zip(&mark) {
                if *r > 1.6 {
                    *v = f64::NAN;
                }
            }
            let mut b = PhaseBuilder::new(0.5, n);
            for &v in &y {
                if v.is_nan() {
                    b.push_missing();
                } else {
                    b.push_rate(v);
                }
            }
            let s = b.finish(crate::SeriesUnit::None).unwrap();
            let miss = s.missing_prefix().unwrap();
            for m in 1..=n / 2 {
                let fast = oavar_gaps(s.phase(), miss, 0.5, m);
                let naive = naive_oavar_gaps(&y, m);
                match (fast, naive) {
                    (Some((v, t)), Some((vn, tn))) => {
                        assert_eq!(t, tn, "terms m={m}");
                        assert_rel(v, vn, FAST_VS_NAIVE_REL, "oavar_gaps");
                    }
                    (None, None) => {}
                    other => panic!("m={m}: {other:?}"),
                }
            }
        }
    }

    #[test]
    fn invariants() {
        let y = white(512, 3);
        let x = phase_from_rate(&y, 1.0);
        // Constant rate: zero.
        let xc = phase_from_rate(&[5.0; 64], 1.0);
        assert!(oavar(&xc, 1.0, 4).unwrap().0.abs() < crate::prec::ZERO_VARIANCE_ABS);
        // Scaling by c scales AVAR by c^2.
        let y3: Vec<f64> = y.iter().map(|v| 3.0 * v).collect();
        let x3 = phase_from_rate(&y3, 1.0);
        for m in [1, 3, 17] {
            assert_rel(
                oavar(&x3, 1.0, m).unwrap().0,
                9.0 * oavar(&x, 1.0, m).unwrap().0,
                1e-12,
                "scale",
            );
        }
        // White rate noise of unit variance: AVAR(m) ~ 1/m.
        let y = white(200_000, 9);
        let x = phase_from_rate(&y, 1.0);
        for m in [1, 4, 16] {
            let v = oavar(&x, 1.0, m).unwrap().0 * m as f64;
            assert!((v - 1.0).abs() < 0.05, "white m={m}: {v}");
        }
    }
}
