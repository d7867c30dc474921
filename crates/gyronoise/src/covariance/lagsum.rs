//! The lag sum `sum_l c(l) [R(l)^2 + 2 R(l) R_det(l)]` over all `M1 + M2 - 1` lags in
//! O(log N) evaluations: exact sums at and next to every kink of `c` or `R`, composite
//! Gauss–Legendre with the Euler–Maclaurin end correction on the smooth stretches between
//! them, and, for a sinusoid's oscillating cross term on long stretches, summation by
//! parts (see the parent module for the error analysis).

use super::terms::Pair;
use std::sync::OnceLock;

/// Points summed directly next to each kink.
const EDGE: i64 = 16;
/// Gauss–Legendre order per panel.
const GL_N: usize = 12;

/// Gauss–Legendre nodes and weights on `[-1, 1]` (Newton on the Legendre recursion).
fn gl() -> &'static [(f64, f64)] {
    static NODES: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    NODES.get_or_init(|| {
        let n = GL_N;
        let mut v = Vec::with_capacity(n);
        for i in 0..n {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let kf = k as f64;
                    let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            v.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
        }
        v
    })
}

/// `c(l)`: number of index pairs `0 <= i < n1`, `0 <= k < n2` with `k - i = l`,
/// continued linearly between its kinks (0 and `n2 - n1`).
fn count(n1: f64, n2: f64, l: f64) -> f64 {
    (n1.min(n2 - l) - 0f64.max(-l)).max(0.0)
}

/// Sum of `h` over the integers `lo..=hi`, `h` analytic on `(sa, sb)` with `sa < lo`,
/// `hi < sb` (its nearest singularities), panels no longer than `max_panel`.
fn sum_range(h: &dyn Fn(f64) -> f64, lo: i64, hi: i64, sa: i64, sb: i64, max_panel: f64) -> f64 {
    if hi < lo {
        return 0.0;
    }
    if hi - lo < 2 * EDGE + 8 {
        return (lo..=hi).map(|l| h(l as f64)).sum();
    }
    let mut s: f64 = (lo..lo + EDGE).map(|l| h(l as f64)).sum();
    s += (hi - EDGE + 1..=hi).map(|l| h(l as f64)).sum::<f64>();
    let (a, b) = ((lo + EDGE) as f64, (hi - EDGE) as f64);
    // Euler–Maclaurin: sum_{l=a}^{b} h(l) = int_a^b h + (h(a) + h(b)) / 2
    // + (h'(b) - h'(a)) / 12 - (h'''(b) - h'''(a)) / 720 + ...; h' and h''' from
    // five-point differences (all points inside the range). The next term,
    // (h^(5)(b) - h^(5)(a)) / 30240, is ~1e-7 of h / EDGE^3 at a log singularity EDGE
    // away.
    let d1 = |x: f64| (h(x - 2.0) - 8.0 * h(x - 1.0) + 8.0 * h(x + 1.0) - h(x + 2.0)) / 12.0;
    let d3 = |x: f64| (h(x + 2.0) - 2.0 * h(x + 1.0) + 2.0 * h(x - 1.0) - h(x - 2.0)) / 2.0;
    s += (h(a) + h(b)) / 2.0 + (d1(b) - d1(a)) / 12.0 - (d3(b) - d3(a)) / 720.0;
    // Panels graded so that each one's centre is at least three half-widths from the
    // nearest singularity: the Gauss–Legendre error is then below rho^(-2n) with
    // rho = 3 + sqrt(8), 4e-19 for n = 12.
    let (sa, sb) = (sa as f64, sb as f64);
    let nodes = gl();
    let mut pos = a;
    while pos < b {
        let len = (pos - sa).min((sb - pos) / 2.0).min(max_panel).min(b - pos);
        let (c, hw) = (pos + len / 2.0, len / 2.0);
        let mut p = 0.0;
        for &(x, w) in nodes {
            p += w * h(c + hw * x);
        }
        s += p * hw;
        pos += len;
    }
    s
}

/// The sums for one pair of points.
pub(super) struct PairSum<'a> {
    pub pair: Pair<'a>,
    pub n1: i64,
    pub n2: i64,
}

impl PairSum<'_> {
    /// `c(l) [R_o^2 + 2 R_o R_w + 2 (R_w + R_o) R_ramp]` at real `l` inside a smooth
    /// stretch (no white-PM lag there); `R_w^2` is in the white closed form.
    fn f_real(&self, l: f64) -> f64 {
        let p = &self.pair;
        let c = count(self.n1 as f64, self.n2 as f64, l);
        let (ro, rw) = (p.r_other(l), p.r_fm(l));
        c * (ro * ro + 2.0 * ro * rw + 2.0 * (rw + ro) * p.ramp())
    }

    /// [`Self::f_real`] at an integer lag, white PM included.
    fn f_int(&self, l: i64) -> f64 {
        let p = &self.pair;
        let c = count(self.n1 as f64, self.n2 as f64, l as f64);
        let lf = l as f64;
        let ro = p.r_other(lf);
        let rw = p.r_fm(lf) + p.r_pm(l);
        c * (ro * ro + 2.0 * ro * rw + 2.0 * (rw + ro) * p.ramp())
    }

    /// `2 c(l) (R_w + R_o)(l)`, the factor multiplying each sinusoid's `R_s(l)`.
    fn g_real(&self, l: f64) -> f64 {
        let p = &self.pair;
        2.0 * count(self.n1 as f64, self.n2 as f64, l) * (p.r_fm(l) + p.r_other(l))
    }

    fn g_int(&self, l: i64) -> f64 {
        let p = &self.pair;
        let lf = l as f64;
        2.0 * count(self.n1 as f64, self.n2 as f64, lf) * (p.r_fm(lf) + p.r_pm(l) + p.r_other(lf))
    }

    /// All lags where `c` or `R` has a kink, with the ends of the sum, sorted.
    fn breaks(&self) -> Vec<i64> {
        let (lo, hi) = (-(self.n1 - 1), self.n2 - 1);
        let mut v = self.pair.r_breaks();
        v.extend([0, self.n2 - self.n1]);
        v.retain(|&l| l > lo && l < hi);
        v.extend([lo, hi]);
        v.sort_unstable();
        v.dedup();
        v
    }

    /// `sum_l f(l) + sum_j sum_l g(l) B_j cos(nu_j (l + delta))` over every lag, fast.
    pub fn fast(&self) -> f64 {
        let bp = self.breaks();
        let mut s = 0.0;
        let has_sines = !self.pair.sine_b.is_empty();
        for &l in &bp {
            s += self.f_int(l);
            if has_sines {
                let g = self.g_int(l);
                for (j, sn) in self.pair.model.sines.iter().enumerate() {
                    s += g * self.pair.sine_b[j] * (sn.nu * (l + self.pair.delta) as f64).cos();
                }
            }
        }
        for w in bp.windows(2) {
            let (a, b) = (w[0], w[1]);
            s += sum_range(&|x| self.f_real(x), a + 1, b - 1, a, b, f64::INFINITY);
            for (j, sn) in self.pair.model.sines.iter().enumerate() {
                let bj = self.pair.sine_b[j];
                if bj != 0.0 {
                    s += bj * self.osc(sn.nu, a, b);
                }
            }
        }
        s
    }

    /// `sum_{a < l < b} g(l) cos(nu (l + delta))` with `g` analytic on `(a, b)`.
    fn osc(&self, nu: f64, a: i64, b: i64) -> f64 {
        use std::f64::consts::PI;
        let delta = self.pair.delta as f64;
        // Only integer lags are summed: nu matters modulo 2 pi, and cos is even.
        let nu = {
            let r = nu.rem_euclid(2.0 * PI);
            if r > PI {
                2.0 * PI - r
            } else {
                r
            }
        };
        let h = |x: f64| self.g_real(x) * (nu * (x + delta)).cos();
        let (lo, hi) = (a + 1, b - 1);
        let n = hi - lo + 1;
        if n <= 0 {
            return 0.0;
        }
        // Euler–Maclaurin on the panels needs a period of 64 samples or more.
        let slow = nu <= 2.0 * PI / 64.0;
        let max_panel = if nu > 0.0 {
            PI / (2.0 * nu)
        } else {
            f64::INFINITY
        };
        if slow && (n as f64) * nu <= 400.0 * PI / 2.0 {
            return sum_range(&h, lo, hi, a, b, max_panel);
        }
        // Summation by parts needs g smooth on a scale well above 1 / |1 - e^{i nu}|.
        let one_minus_z = 2.0 * (nu / 2.0).sin();
        let edge = EDGE.max((20.0 / one_minus_z).ceil() as i64);
        let part = |lo: i64, hi: i64| {
            if slow {
                sum_range(&h, lo, hi, a, b, max_panel)
            } else {
                (lo..=hi).map(|l| h(l as f64)).sum()
            }
        };
        if n <= 2 * edge + 16 {
            return part(lo, hi);
        }
        let mut s = part(lo, lo + edge - 1) + part(hi - edge + 1, hi);
        let (na, nb) = (lo + edge, hi - edge);
        s += self.by_parts(nu, na) - self.by_parts(nu, nb + 1);
        s
    }

    /// `Re sum_{l >= a} g(l) e^{i nu (l + delta)}` as the asymptotic series of repeated
    /// summation by parts, `z^a / (1 - z) sum_k (z / (1 - z))^k Delta^k g(a)`,
    /// `z = e^{i nu}`, truncated at its smallest term.
    fn by_parts(&self, nu: f64, a: i64) -> f64 {
        const K: usize = 10;
        let mut d: Vec<f64> = (0..=K as i64)
            .map(|k| self.g_real((a + k) as f64))
            .collect();
        let (cz, sz) = (nu.cos(), nu.sin());
        // w = z / (1 - z), 1 / (1 - z) as complex numbers.
        let (dre, dim) = (1.0 - cz, -sz);
        let den = dre * dre + dim * dim;
        let (ire, iim) = (dre / den, -dim / den);
        let (wre, wim) = (cz * ire - sz * iim, cz * iim + sz * ire);
        let (mut pre, mut pim) = (1.0, 0.0);
        let (mut sre, mut sim) = (0.0, 0.0);
        let mut last = f64::INFINITY;
        for k in 0..=K {
            let t = d[0];
            let (tre, tim) = (pre * t, pim * t);
            let mag = tre.hypot(tim);
            // An asymptotic series: stop where the terms start to grow (not before the
            // third, so that a g passing through zero at a does not stop it early).
            if k >= 3 && mag > last {
                break;
            }
            sre += tre;
            sim += tim;
            if mag <= 1e-17 * sre.hypot(sim) {
                break;
            }
            last = mag;
            for i in 0..K - k {
                d[i] = d[i + 1] - d[i];
            }
            let (nre, nim) = (pre * wre - pim * wim, pre * wim + pim * wre);
            pre = nre;
            pim = nim;
        }
        let ph = nu * (a as f64 + self.pair.delta as f64);
        let (zre, zim) = (ph.cos(), ph.sin());
        // Re[z^a / (1 - z) * sum].
        let (qre, qim) = (zre * ire - zim * iim, zre * iim + zim * ire);
        qre * sre - qim * sim
    }

    /// The same sum lag by lag: the naive O(N) reference.
    pub fn direct(&self) -> f64 {
        let mut s = 0.0;
        for l in -(self.n1 - 1)..=self.n2 - 1 {
            s += self.f_int(l);
            if !self.pair.sine_b.is_empty() {
                let g = self.g_int(l);
                for (j, sn) in self.pair.model.sines.iter().enumerate() {
                    s += g * self.pair.sine_b[j] * (sn.nu * (l + self.pair.delta) as f64).cos();
                }
            }
        }
        s
    }
}
