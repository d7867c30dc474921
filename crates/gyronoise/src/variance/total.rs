//! The total-variance family: TOTVAR, MTOTVAR, TTOTVAR, HTOTVAR (NIST SP 1065 §5.2.11–5.2.14).
//!
//! These extend the data by reflection at the ends so that long-tau estimates use every
//! sample. All are returned **without** bias correction, as Stable32 prints them; the
//! noise-dependent factors of SP 1065 are in [`crate::variance::bias_factor`].
//!
//! Cost per tau: TOTVAR is O(N). MTOTVAR, TTOTVAR and HTOTVAR (SP 1065 eqs. 28, 29, 31)
//! detrend and reflect each of the `N - 3m + 1` windows of `3m` points separately, so the
//! literal definition is O(N m^2) and a term-by-term evaluation from running sums O(N m)
//! (the direct kernel, kept for `m <= 32`, for few windows, and as the fallback). For
//! larger `m` they are O(N log N) per tau: each window's sum of `6m` squares is a
//! quadratic form in the window (the filter runs around a periodic even extension, so
//! the form is Toeplitz plus Hankel, with a rank-two correction for the detrend), and
//! its sum over all windows reduces to lag products of the whole series and of its first
//! and last `3m` points, evaluated by a dozen real FFTs of size about `N + 3m` and `6m`
//! with exact integer weights (see `fast_sum` in the source). A rounding bound is
//! computed with every fast evaluation; where it exceeds 1e-10 of the result (a strong
//! drift at small m, PM noise in HTOT at large m, the largest m with very few windows)
//! the direct O(N m) kernel is used instead.

use super::hadamard::ohvar;
use super::kernels::fastsum::{dd_sub, norm2, window_sums, window_sums_dd, Neumaier, Spectra};

/// Total variance (NIST SP 1065 §5.2.11 eq. 25, the doubly reflected TOTVAR):
///
/// `Totvar(tau) = 1 / (2 tau^2 (N - 2)) * sum_{i=2}^{N-1} (x*_{i-m} - 2 x*_i + x*_{i+m})^2`
///
/// over `N` phase points, where `x*` extends `x` by odd (inverted) reflection about both
/// end points: `x*_{1-j} = 2 x_1 - x_{1+j}`, `x*_{N+j} = 2 x_N - x_{N-j}`, `1 <= j <= N-2`.
/// O(N) per tau. Returns (variance, number of terms `N - 2`).
#[allow(clippy::needless_range_loop)] // the edge loops index x and the reflection alike
pub fn totvar(x: &[f64], tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    let len = x.len();
    if m == 0 || len < 3 || m > len - 1 {
        return None;
    }
    let last = len - 1;
    let (x0, xl) = (x[0], x[last]);
    // 0-based: x*(-j) = 2 x_0 - x_j, x*(last + j) = 2 x_last - x_{last - j}.
    let ext = |k: isize| -> f64 {
        if k < 0 {
            2.0 * x0 - x[(-k) as usize]
        } else if k as usize > last {
            2.0 * xl - x[2 * last - k as usize]
        } else {
            x[k as usize]
        }
    };
    let mi = m as isize;
    let mut sum = 0.0;
    // Interior terms (no reflection) in a tight loop, the edges through `ext`.
    let lo = m.max(1);
    let hi = (last - 1).min(last.saturating_sub(m)); // i + m <= last
    for i in 1..lo.min(last) {
        let ii = i as isize;
        let d = ext(ii - mi) - 2.0 * x[i] + ext(ii + mi);
        sum += d * d;
    }
    if lo <= hi {
        for i in lo..=hi {
            let d = x[i - m] - 2.0 * x[i] + x[i + m];
            sum += d * d;
        }
    }
    for i in (hi + 1).max(lo)..last {
        let ii = i as isize;
        let d = ext(ii - mi) - 2.0 * x[i] + ext(ii + mi);
        sum += d * d;
    }
    let terms = len - 2;
    let tau = m as f64 * tau0_s;
    Some((sum / (2.0 * tau * tau * terms as f64), terms))
}

/// `sum_{i=lo}^{hi-1} (pre[i+3m] - 3 pre[i+2m] + 3 pre[i+m] - pre[i])^2`, in four lanes.
fn sq_terms(pre: &[f64], m: usize, lo: usize, hi: usize) -> f64 {
    let n = hi.saturating_sub(lo);
    let a0 = &pre[lo..lo + n];
    let a1 = &pre[lo + m..lo + m + n];
    let a2 = &pre[lo + 2 * m..lo + 2 * m + n];
    let a3 = &pre[lo + 3 * m..lo + 3 * m + n];
    let mut acc = [0.0f64; 4];
    let chunks = n / 4;
    for k in 0..chunks {
        for (l, a) in acc.iter_mut().enumerate() {
            let i = 4 * k + l;
            let t = a3[i] - 3.0 * a2[i] + 3.0 * a1[i] - a0[i];
            *a += t * t;
        }
    }
    let mut tail = 0.0;
    for i in 4 * chunks..n {
        let t = a3[i] - 3.0 * a2[i] + 3.0 * a1[i] - a0[i];
        tail += t * t;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// The direct O(N m) form of [`reflected_window_sum`] (and its fallback): for each window of
/// `3m` points of `v`, detrend by the half-average slope (SP 1065 §5.2.12: the difference of the means of the first and last
/// `floor(3m/2)` points over the distance of their centres), extend to `9m` points by
/// uninverted even reflection (`[rev(z), z, rev(z)]`), and add
/// `(1/(6m)) sum_{i=0}^{6m-1} (A_{i+2m} - 2 A_{i+m} + A_i)^2` where `A_p` is the sum of the
/// `m` extended points from `p`. Returns (total, windows).
///
/// Per window the only serial work is one running sum `V(q)` over the `3m` raw points:
/// the slope comes from `V`, the detrended prefix sums are `Z(q) = V(q) - c q(q-1)/2`, and
/// the prefix sums of the reflected `9m` sequence follow in closed form (`Zt - Z(3m-p)`,
/// `Zt + Z(p-3m)`, `3 Zt - Z(9m-p)`), so each of the `6m` terms costs O(1).
fn reflected_window_sum_direct(v: &[f64], m: usize) -> Option<(f64, usize)> {
    let len = v.len();
    if m == 0 || len < 3 * m {
        return None;
    }
    let windows = len - 3 * m + 1;
    let w = 3 * m;
    let h = w / 2;
    let ramp: Vec<f64> = (0..=w)
        .map(|q| (q * q.saturating_sub(1) / 2) as f64)
        .collect();
    let mut vp = vec![0.0; w + 1];
    let mut zp = vec![0.0; w + 1];
    let mut pre = vec![0.0; 3 * w + 1];
    let mut total = 0.0;
    for n in 0..windows {
        let win = &v[n..n + w];
        let base = win[0];
        let mut s = 0.0;
        for (o, &t) in vp[1..].iter_mut().zip(win) {
            s += t - base;
            *o = s;
        }
        let c = ((vp[w] - vp[w - h]) - vp[h]) / h as f64 / (w - h) as f64;
        for ((z, &a), &r) in zp.iter_mut().zip(&vp).zip(&ramp) {
            *z = a - c * r;
        }
        let zt = zp[w];
        let (p0, rest) = pre.split_at_mut(w + 1);
        let (p1, p2) = rest.split_at_mut(w);
        for (o, &z) in p0.iter_mut().zip(zp.iter().rev()) {
            *o = zt - z;
        }
        for (o, &z) in p1.iter_mut().zip(&zp[1..]) {
            *o = zt + z;
        }
        for (o, &z) in p2.iter_mut().zip(zp[..w].iter().rev()) {
            *o = 3.0 * zt - z;
        }
        // term_i = A_{i+2m} - 2 A_{i+m} + A_i with A_p = pre[p+m] - pre[p]. The extended
        // sequence is 6m-periodic and mirror-symmetric (e_j = e_{-1-j}) and the kernel is
        // symmetric, so term_i = term_{3m-i (mod 6m)}: half the terms, counted twice, plus
        // the fixed points i = 1.5m and 4.5m when m is even.
        let mut q = 2.0
            * (sq_terms(&pre, m, 0, (w - 1) / 2 + 1)
                + sq_terms(&pre, m, w + 1, (3 * w - 1) / 2 + 1));
        if m.is_multiple_of(2) {
            q += sq_terms(&pre, m, w / 2, w / 2 + 1) + sq_terms(&pre, m, 3 * w / 2, 3 * w / 2 + 1);
        }
        total += q / (6 * m) as f64;
    }
    Some((total, windows))
}

/// Up to this averaging factor the direct O(N m) kernel is used: it is cheap there, and
/// free of the fast form's cancellation.
const DIRECT_MAX_M: usize = 32;

/// The fast form is tried only when the direct kernel would sum more than this many
/// terms per point and per `log2 N` (`windows * 3m / (N log2 N)`): below that the dozen
/// FFTs of size about `N + 3m` of the fast form cost more than the direct sums
/// (measured crossover about 50 terms per point at N = 1e4 and 1e5).
const FAST_MIN_TERMS_PER_POINT_LOG2: f64 = 4.0;

use crate::prec::TOTAL_FAST_MAX_REL as FAST_MAX_REL;

/// The largest averaging factor for which the fast form's integer weights fit in `i128`
/// (they grow like `m^5`); above it the direct kernel is used.
const FAST_MAX_M: usize = 1 << 23;

/// Shared kernel of MTOT and HTOT: `(sum_n S_n / (6m), windows)` where, for each of the
/// `N - 3m + 1` windows of `3m` points of `v` (`N = v.len()`), `S_n` is the sum of the
/// `6m` squared terms of SP 1065 eq. 28 / 31 on the window detrended by its half-average
/// slope and extended by uninverted even reflection (see
/// [`reflected_window_sum_direct`] for the definition as implemented term by term).
///
/// Cost per tau: for `m <= 32`, or where the direct kernel's `windows * 3m` terms are
/// few (under `4 log2 N` per point), the direct O(N m) kernel. Otherwise the O(N log N) form
/// [`fast_sum`] (in the domain of `v` or of its first differences, see [`Domain`]),
/// kept when its rounding bound is below `1e-10` of the result; when neither domain's
/// bound passes, the direct kernel. So O(N log N) per tau on data the bound accepts (in
/// the tests: the five power-law noises as MTOT phase, and as HTOT rate all but PM
/// noise at large m), O(N m) otherwise.
fn reflected_window_sum(v: &[f64], m: usize) -> Option<(f64, usize)> {
    reflected_window_sum_guarded(v, m, FAST_MAX_REL).map(|(total, windows, _)| (total, windows))
}

/// Which kernel evaluated a reflected-window sum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Path {
    Direct,
    Fast(Domain),
}

/// [`reflected_window_sum`] with the guard's threshold `max_rel` as a parameter, also
/// returning the kernel that produced the result.
fn reflected_window_sum_guarded(v: &[f64], m: usize, max_rel: f64) -> Option<(f64, usize, Path)> {
    let len = v.len();
    if m == 0 || len < 3 * m {
        return None;
    }
    let windows = len - 3 * m + 1;
    let work = windows as f64 * (3 * m) as f64;
    let fast_min = FAST_MIN_TERMS_PER_POINT_LOG2 * (len as f64).log2() * len as f64;
    if m > DIRECT_MAX_M && m <= FAST_MAX_M && work > fast_min {
        for domain in Domain::order(v, m) {
            if let Some((total, bound)) = fast_reflected_sum(v, m, domain) {
                if total > 0.0 && bound <= max_rel * total {
                    return Some((total / (6 * m) as f64, windows, Path::Fast(domain)));
                }
            }
        }
    }
    reflected_window_sum_direct(v, m).map(|(total, windows)| (total, windows, Path::Direct))
}

/// The sequence whose windows the fast form reads.
///
/// `Level`: the windows of `v` itself (`D = 3m` points; the detrend subtracts
/// `c_n * j`). `Increment`: the windows of its first differences `a_k = v_{k+1} - v_k`
/// (`D = 3m - 1` points; the detrend subtracts the constant `c_n`). The two give the same
/// sum in exact arithmetic; their rounding differs. The guard's bound is relative to the
/// spectral density of the read sequence in the estimator's pass band, so white-PM-like
/// `v` (flat spectrum) is best read as levels and random-walk-like `v` (white-FM phase,
/// or a random-walk rate for HTOT) as increments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Domain {
    Level,
    Increment,
}

impl Domain {
    /// Both domains, the one expected to round less at factor `m` first. The bound is
    /// about `||a|| / |A(f)|` at the pass band, `f ~ n / (2m)` of `n` bins, and the
    /// increments' spectrum is the levels' times `|2 sin(pi f / n)|^2 ~ (pi / m)^2` there:
    /// levels when `sum (v_{k+1} - v_k)^2 >= (pi / m)^2 sum (v_k - line)^2` (white `v`
    /// for every `m`, a random walk only for `m` of order `N`), increments otherwise.
    fn order(v: &[f64], m: usize) -> [Domain; 2] {
        let a = remove_line(v);
        let level: f64 = a.iter().map(|t| t * t).sum();
        let incr: f64 = v.windows(2).map(|p| (p[1] - p[0]) * (p[1] - p[0])).sum();
        let band = std::f64::consts::PI / m as f64;
        if incr >= band * band * level {
            [Domain::Level, Domain::Increment]
        } else {
            [Domain::Increment, Domain::Level]
        }
    }
}

/// `v` less its least-squares line. The reflected-window sum is exactly invariant to a
/// line added to `v` (each window's half-average slope absorbs its slope, and the
/// filter annihilates constants), and removing it keeps the fast form's lag sums from
/// cancelling against an offset or a frequency offset.
fn remove_line(v: &[f64]) -> Vec<f64> {
    let n = v.len() as f64;
    let kbar = (n - 1.0) / 2.0;
    let mut mean = Neumaier::default();
    for &t in v {
        mean.add(t);
    }
    let vbar = mean.value() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, &t) in v.iter().enumerate() {
        let dk = k as f64 - kbar;
        sxy += dk * (t - vbar);
        sxx += dk * dk;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    v.iter()
        .enumerate()
        .map(|(k, &t)| (t - vbar) - slope * (k as f64 - kbar))
        .collect()
}

/// The fast form of `sum_n S_n` in one domain: `(sum, rounding bound)`, or `None` when
/// the averaging factor is outside the fast form's range.
fn fast_reflected_sum(v: &[f64], m: usize, domain: Domain) -> Option<(f64, f64)> {
    let mm = 3 * m;
    if m == 0 || v.len() < mm || m > FAST_MAX_M {
        return None;
    }
    let w = Weights::new(m, domain)?;
    let h = mm / 2;
    let scale = 1.0 / (h as f64 * (mm - h) as f64);
    let windows = v.len() - mm + 1;
    let eps = f64::EPSILON;
    let (a, c, c_abs_err) = match domain {
        Domain::Level => {
            // c_n = (sum of the last h points - sum of the first h) / (h (3m - h)).
            let a = remove_line(v);
            let wh = window_sums(&a, h);
            let c: Vec<f64> = (0..windows)
                .map(|n| {
                    let d = dd_sub(wh[n + mm - h], wh[n]);
                    (d.0 + d.1) * scale
                })
                .collect();
            let abs1: f64 = a.iter().map(|t| t.abs()).sum();
            let err = 8.0 * a.len() as f64 * eps * eps * abs1 * scale;
            (a, c, err)
        }
        Domain::Increment => {
            // The same slope from the increments: sum_{i<h} sum_{k=i}^{i+3m-h-1} a_{n+k},
            // a box of width 3m - h followed by a box of width h.
            let mut a: Vec<f64> = v.windows(2).map(|p| p[1] - p[0]).collect();
            let mut mean = Neumaier::default();
            for &t in &a {
                mean.add(t);
            }
            let mu = mean.value() / a.len().max(1) as f64;
            for t in &mut a {
                *t -= mu;
            }
            let s1 = window_sums(&a, mm - h);
            let s2 = window_sums_dd(&s1, h);
            let c: Vec<f64> = s2.iter().map(|d| (d.0 + d.1) * scale).collect();
            let abs1: f64 = a.iter().map(|t| t.abs()).sum();
            let err = 16.0 * a.len() as f64 * eps * eps * (mm - h + 1) as f64 * abs1 * scale;
            (a, c, err)
        }
    };
    debug_assert_eq!(c.len(), windows);
    Some(fast_sum(&a, &c, c_abs_err, &w))
}

/// The integer weights of the fast form for one averaging factor and domain (see
/// [`fast_sum`] for what each is), converted to `f64`.
struct Weights {
    /// Window length `D`.
    d: usize,
    /// `Omega(L)`, `L < D`: weights of the whole series' lag products.
    full: Vec<f64>,
    /// `L < D - 1`: weights of the lag products of an end segment.
    head_a: Vec<f64>,
    /// `L < D - 1`: weights of its `(p + 1)`-weighted lag products (one-sided lags).
    head_b: Vec<f64>,
    /// `s <= 2D - 4`: weights of its self-convolution.
    head_c: Vec<f64>,
    /// `beta = G zeta`, `D` values.
    beta: Vec<f64>,
    /// `gamma = zeta^T G zeta`.
    gamma: f64,
}

/// `sigma(t)`, `t >= 0`: the autocorrelation of four impulses `1, -3, 3, -1` spaced `m`
/// apart (the third difference, at lag `m`, of a unit impulse).
fn sigma(t: usize, m: usize) -> i128 {
    if t == 0 {
        20
    } else if t == m {
        -15
    } else if t == 2 * m {
        6
    } else if t == 3 * m {
        -1
    } else {
        0
    }
}

/// `rho(L) = sum_j g_j g_{j+L}`, `L < 3m`, for the filter `g` = `m` ones, `m` minus twos,
/// `m` ones (`T_i = sum_j g_j e_{i+j}` is a term of eq. 28). Its second difference is
/// `-sigma(L + 1)` (the first difference of `g` is the four impulses), so it follows
/// exactly, in integers, from `rho(L) = 0` for `L >= 3m`.
fn rho_level(m: usize) -> Vec<i128> {
    let d = 3 * m;
    let mut r = vec![0i128; d + 2];
    for l in (0..d).rev() {
        r[l] = -sigma(l + 1, m) - r[l + 2] + 2 * r[l + 1];
    }
    r.truncate(d);
    r
}

/// `rho(L) = sum_j H_j H_{j+L}`, `L < 3m - 1`, for the running sum `H_j = sum_{k<=j} g_k`
/// of the filter of [`rho_level`] (zero from `j = 3m - 1` on, since `g` sums to zero).
/// Its fourth difference is `sigma(L + 2)` (the second difference of `H` is the four
/// impulses), so it too follows exactly from `rho(L) = 0` for `L >= 3m - 1`.
fn rho_increment(m: usize) -> Vec<i128> {
    let d = 3 * m - 1;
    let mut r = vec![0i128; d + 4];
    for l in (0..d).rev() {
        r[l] = sigma(l + 2, m) - r[l + 4] + 4 * r[l + 3] - 6 * r[l + 2] + 4 * r[l + 1];
    }
    r.truncate(d);
    r
}

impl Weights {
    fn new(m: usize, domain: Domain) -> Option<Weights> {
        // G_{jl} = 2 rho(j - l) + 2 s rho_c(j + l + k) on D x D, rho_c the 6m-periodic even
        // extension of rho (see `fast_sum`).
        let (d, s, k, rho) = match domain {
            Domain::Level => (3 * m, 1i128, 1usize, rho_level(m)),
            Domain::Increment => (3 * m - 1, -1i128, 2usize, rho_increment(m)),
        };
        let period = 6 * m;
        let top = 2 * d - 2 + k; // the largest argument of rho_c used below
        let rc: Vec<i128> = (0..=top)
            .map(|t| {
                let u = t.min(period - t);
                if u < d {
                    rho[u]
                } else {
                    0
                }
            })
            .collect();
        // psi(j) = rc(j) + rc(j - 2) + ... ; prefix sums of rho, t rho, rc, t rc.
        let mut psi = vec![0i128; top + 1];
        for j in 0..=top {
            psi[j] = rc[j] + if j >= 2 { psi[j - 2] } else { 0 };
        }
        let psi_at = |j: isize| if j < 0 { 0 } else { psi[j as usize] };
        let prefix = |f: &dyn Fn(usize) -> i128, n: usize| {
            let mut acc = 0i128;
            (0..n)
                .map(|t| {
                    acc += f(t);
                    acc
                })
                .collect::<Vec<i128>>()
        };
        let sr = prefix(&|t| rho[t], d);
        let s1r = prefix(&|t| t as i128 * rho[t], d);
        let sc = prefix(&|t| rc[t], top + 1);
        let s1c = prefix(&|t| t as i128 * rc[t], top + 1);
        let at = |v: &Vec<i128>, a: isize| if a < 0 { 0 } else { v[a as usize] };
        let (di, ki) = (d as isize, k as isize);
        let full: Vec<f64> = (0..d)
            .map(|l| {
                let li = l as isize;
                let t = 2 * (d - l) as i128 * rho[l]
                    + 2 * s * (psi_at(2 * di - 2 - li + ki) - psi_at(li + ki - 2));
                t as f64
            })
            .collect();
        let head_a: Vec<f64> = (0..d - 1)
            .map(|l| {
                let li = l as isize;
                (2 * (d - l) as i128 * rho[l] + 2 * s * psi_at(2 * di - 2 - li + ki)) as f64
            })
            .collect();
        let head_b: Vec<f64> = (0..d - 1)
            .map(|l| ((if l == 0 { 2 } else { 4 }) * rho[l]) as f64)
            .collect();
        let head_c: Vec<f64> = (0..2 * d - 3)
            .map(|t| (2 * s * psi[t + k]) as f64)
            .collect();
        let rho0 = rho[0];
        let mut beta_i = Vec::with_capacity(d);
        for j in 0..d {
            let (ji, last) = (j as isize, (d - 1 - j) as isize);
            let (hi, lo) = (ji + di - 1 + ki, ji + ki - 1);
            let b = match domain {
                // zeta_l = l: sum_l rho(j - l) l and sum_l rho_c(j + l + k) l.
                Domain::Level => {
                    let jj = j as i128;
                    let toe = jj * at(&sr, ji) - at(&s1r, ji)
                        + jj * (at(&sr, last) - rho0)
                        + at(&s1r, last);
                    let han = (at(&s1c, hi) - at(&s1c, lo))
                        - (jj + k as i128) * (at(&sc, hi) - at(&sc, lo));
                    2 * toe + 2 * s * han
                }
                // zeta_l = 1.
                Domain::Increment => {
                    let toe = at(&sr, ji) + at(&sr, last) - rho0;
                    let han = at(&sc, hi) - at(&sc, lo);
                    2 * toe + 2 * s * han
                }
            };
            beta_i.push(b);
        }
        let mut gamma = 0i128;
        for (j, &b) in beta_i.iter().enumerate() {
            let z = match domain {
                Domain::Level => j as i128,
                Domain::Increment => 1,
            };
            gamma = gamma.checked_add(b.checked_mul(z)?)?;
        }
        Some(Weights {
            d,
            full,
            head_a,
            head_b,
            head_c,
            beta: beta_i.iter().map(|&b| b as f64).collect(),
            gamma: gamma as f64,
        })
    }
}

/// `sum_n S_n` by lag sums evaluated in the frequency domain, O(N log N): `(sum, bound)`.
///
/// `a` is the sequence read (length `A`), `D = w.d` the window length, `W = A - D + 1`
/// the number of windows, `c` the `W` detrend slopes (with absolute error at most
/// `2 eps |c_n| + c_abs_err`).
///
/// **The quadratic form.** Within a window the `6m` terms of SP 1065 §5.2.12 eq. 28 (and
/// of §5.2.14 eq. 31, the same kernel on rate samples) are a filter `g`
/// (`T_i = sum_j g_j e_{i+j}`) run once around the `6m`-periodic even extension
/// `[z, rev z]` of the detrended window `z`, so `S_n = sum_{a,b} p_a p_b rho_c(a - b)`
/// over one period, `rho_c` the periodic autocorrelation of `g`; folding the reflected
/// half back gives `S_n = z^T G z` with `G = 2 (Toeplitz(rho) + Hankel(rho_c(j + l + 1)))`
/// (`Level`). Summing by parts on the increments of `z` gives the same with `H`, the
/// running sum of `g`, in place of `g`, and `G = 2 (Toeplitz - Hankel(rho_c(j + l + 2)))`
/// (`Increment`). With `z = a_n - c_n zeta` (`zeta_j = j`, or `1` for increments):
/// `S_n = a_n^T G a_n - 2 c_n beta . a_n + c_n^2 gamma`, `beta = G zeta`,
/// `gamma = zeta^T G zeta`.
///
/// **The windows' sum.** `sum_n a_n^T G a_n` over all windows of the zero-padded series
/// (`n` from `1 - D` to `A - 1`) sees every pair `(p, q)` of samples in every window that
/// holds both, so it is `sum_{|L| < D} Omega(|L|) R(L)`, `R` the autocorrelation of `a`
/// and `Omega(L)` the sum of `G`'s `L`-th diagonal. The windows hanging off the left end
/// see only the first `D - 1` samples `u`: their sum is that of all windows of the
/// zero-padded `u` less those hanging off its right end, and for the latter a pair
/// `(p, q)`, `p <= q`, is weighted by the partial diagonal sum
/// `P_L(p) = 2 (p + 1) rho(L) + 2 s (psi(p + q + k) - psi(L + k - 2))`
/// (`psi(j) = rho_c(j) + rho_c(j - 2) + ...`). So the left end costs lag products of
/// `u`, `(p + 1)`-weighted lag products and the self-convolution of `u`; the right end
/// is the left end of the reversed series (`G` is persymmetric). The cross term is the
/// correlation of `c * beta` with `a`.
///
/// **Evaluation.** Every lag-product sum is a Parseval sum over bins of a few real FFTs:
/// size about `A + D` for the whole series (spectra of `a`, of the even weights `Omega`,
/// of `c` and of `beta`), about `2D` for the ends. All weights are integers, computed
/// exactly ([`Weights`]).
///
/// **Bound.** Each spectrum bin is taken to be within [`Spectra::bin_err`] of its exact
/// value, and each product of spectra to first order in those errors, plus a few ulps for
/// the products and sums. The errors of the data's spectra are summed over the bins as
/// if they all had one sign; those of the weights' spectra, a fixed pattern that does
/// not depend on the data, as independent terms ([`Spectra::hermitian_sum`]). The errors
/// of `c` enter through `sum_n b_n^2 <= (1/n) sum_f |A|^2 |B|^2`. The bound so scales
/// with `||a||` times `|A|` in the estimator's pass band, against a result of the order
/// of `|A|^2` there: small unless most of the power of `a` lies far from the pass band
/// (which the choice of [`Domain`] avoids for power-law noise), or the first and last
/// windows dominate the sum (the largest m, with few windows).
fn fast_sum(a: &[f64], c: &[f64], c_abs_err: f64, w: &Weights) -> (f64, f64) {
    let eps = f64::EPSILON;
    let d = w.d;
    let len = a.len();
    let windows = c.len();
    // Whole series: the circular autocorrelation equals the linear one for lags < D,
    // and the linear convolution c * beta (length A) does not wrap.
    let sp = Spectra::new(len + d - 1);
    let av = sp.of(a);
    let ea = sp.bin_err(norm2(a));
    let wf = sp.of_even(&w.full);
    let ewf = sp.bin_err(norm2_even(&w.full));
    let (full, full_err) = sp.hermitian_sum(|f| {
        let p = av[f].norm_sqr();
        let wr = wf[f].re;
        let wa = wf[f].norm();
        (
            wr * p,
            2.0 * wa * av[f].norm() * ea + 4.0 * eps * wa * p,
            ewf * p,
        )
    });
    let cv = sp.of(c);
    let ec = sp.bin_err(norm2(c));
    let bv = sp.of(&w.beta);
    let eb = sp.bin_err(norm2(&w.beta));
    let (cross, cross_err) = sp.hermitian_sum(|f| {
        let (x, y, z) = (av[f], cv[f], bv[f]);
        let (nx, ny, nz) = (x.norm(), y.norm(), z.norm());
        (
            (x.conj() * y * z).re,
            ea * ny * nz + nx * ec * nz + 6.0 * eps * nx * ny * nz,
            nx * ny * eb,
        )
    });
    // sum_n b_n^2 <= the energy of the whole correlation of beta with a.
    let (sb2, _) = sp.hermitian_sum(|f| (av[f].norm_sqr() * bv[f].norm_sqr(), 0.0, 0.0));
    let sb2 = sb2.max(0.0) * (1.0 + 1e-6);
    let mut sc2 = Neumaier::default();
    for &t in c {
        sc2.add(t * t);
    }
    let sc2 = sc2.value();

    // The two ends.
    let sh = Spectra::new(2 * d - 3);
    let wa = sh.of_even(&w.head_a);
    let ewa = sh.bin_err(norm2_even(&w.head_a));
    let vb = sh.of(&w.head_b);
    let evb = sh.bin_err(norm2(&w.head_b));
    let pc = sh.of(&w.head_c);
    let epc = sh.bin_err(norm2(&w.head_c));
    let mut left = [0.0f64; 2];
    let mut left_err = 0.0;
    let tail: Vec<f64> = a[len + 1 - d..].iter().rev().copied().collect();
    for (slot, u) in left.iter_mut().zip([&a[..d - 1], &tail[..]]) {
        let uv = sh.of(u);
        let eu = sh.bin_err(norm2(u));
        let pu: Vec<f64> = u
            .iter()
            .enumerate()
            .map(|(p, &t)| (p + 1) as f64 * t)
            .collect();
        let pv = sh.of(&pu);
        let ep = sh.bin_err(norm2(&pu));
        let (ta, ta_err) = sh.hermitian_sum(|f| {
            let q = uv[f].norm_sqr();
            let nw = wa[f].norm();
            (
                wa[f].re * q,
                2.0 * nw * uv[f].norm() * eu + 4.0 * eps * nw * q,
                ewa * q,
            )
        });
        let (tb, tb_err) = sh.hermitian_sum(|f| {
            let (x, y, z) = (pv[f], uv[f], vb[f]);
            let (nx, ny, nz) = (x.norm(), y.norm(), z.norm());
            (
                (x.conj() * y * z.conj()).re,
                ep * ny * nz + nx * eu * nz + 6.0 * eps * nx * ny * nz,
                nx * ny * evb,
            )
        });
        let (tc, tc_err) = sh.hermitian_sum(|f| {
            let (x, y) = (pc[f], uv[f]);
            let (nx, ny) = (x.norm(), y.norm_sqr());
            (
                (x.conj() * y * y).re,
                2.0 * nx * uv[f].norm() * eu + 6.0 * eps * nx * ny,
                epc * ny,
            )
        });
        *slot = ta - tb - tc;
        left_err += ta_err + tb_err + tc_err + 4.0 * eps * (ta.abs() + tb.abs() + tc.abs());
    }
    let gamma_term = w.gamma * sc2;
    let total = full - left[0] - left[1] - 2.0 * cross + gamma_term;
    // Errors of c: |sum dc_n b_n| <= sum |dc_n| |b_n|, and the same in gamma sum c_n^2.
    let c_err = 2.0 * (2.0 * eps * (sc2 * sb2).sqrt() + c_abs_err * (windows as f64 * sb2).sqrt())
        + w.gamma.abs()
            * (4.0 * eps * sc2
                + 2.0 * c_abs_err * (windows as f64 * sc2).sqrt()
                + windows as f64 * c_abs_err * c_abs_err);
    let bound = full_err
        + left_err
        + 2.0 * cross_err
        + c_err
        + 4.0
            * eps
            * (full.abs() + left[0].abs() + left[1].abs() + 2.0 * cross.abs() + gamma_term.abs());
    (total, bound)
}

/// The Euclidean norm of the even sequence `w_{|L|}`, `|L| < w.len()`.
fn norm2_even(w: &[f64]) -> f64 {
    let tail: f64 = w.iter().skip(1).map(|v| v * v).sum();
    (w.first().map_or(0.0, |v| v * v) + 2.0 * tail).sqrt()
}

/// Modified total variance (NIST SP 1065 §5.2.12 eq. 28):
///
/// `Mod Totvar(tau) = 1 / (2 m^2 tau^2 (N - 3m + 1)) * sum_{n=1}^{N-3m+1}
///  [ 1/(6m) sum_{i=n-3m}^{n+3m-1} ( sum_{k=i}^{i+m-1} (x#_{k+2m} - 2 x#_{k+m} + x#_k) )^2 ]`
///
/// where, for each `n`, `x#` is the `3m`-point phase subsequence starting at `x_n` with its
/// half-average frequency offset removed and extended at both ends by uninverted even
/// reflection to `9m` points. `N` phase points. Uncorrected for bias (as Stable32 prints
/// it). Returns (variance, number of windows `N - 3m + 1`).
pub fn mtotvar(x: &[f64], tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    let (total, windows) = reflected_window_sum(x, m)?;
    let tau = m as f64 * tau0_s;
    let mf = m as f64;
    Some((
        total / (2.0 * mf * mf * tau * tau * windows as f64),
        windows,
    ))
}

/// Time total variance (NIST SP 1065 §5.2.13 eq. 29): `TTOT(tau) = tau^2 / 3 * MTOT(tau)`,
/// in (rate unit · s)^2. Returns (variance, number of windows).
pub fn ttotvar(x: &[f64], tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    let (v, t) = mtotvar(x, tau0_s, m)?;
    let tau = m as f64 * tau0_s;
    Some((tau * tau / 3.0 * v, t))
}

/// Hadamard total variance (NIST SP 1065 §5.2.14 eq. 31), on the `N` rate samples
/// `y_k = (x_{k+1} - x_k) / tau0`:
///
/// `Htotvar(tau) = 1 / (6 (N - 3m + 1)) * sum_{n=1}^{N-3m+1} [ 1/(6m) sum_{i=n-3m}^{n+3m-1} H_i(m)^2 ]`
///
/// with `H_i(m) = ybar#_{i+2m} - 2 ybar#_{i+m} + ybar#_i` the second difference of
/// m-sample averages of the `3m`-point rate subsequence from `y_n`, its half-average
/// linear drift removed and extended by uninverted even reflection to `9m` points. For
/// `m = 1` the overlapping Hadamard variance is used, as SP 1065 and Stable32 do.
/// Uncorrected for bias. Returns (variance, number of windows `N - 3m + 1`).
pub fn htotvar(x: &[f64], tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    if m == 1 {
        return ohvar(x, tau0_s, 1);
    }
    let y: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]) / tau0_s).collect();
    let (total, windows) = reflected_window_sum(&y, m)?;
    let mf = m as f64;
    Some((total / (6.0 * mf * mf * windows as f64), windows))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prec::{FAST_VS_NAIVE_REL, PUBLISHED_REL};
    use crate::testutil::{assert_rel, nbs14_1000, phase_from_rate, white};

    /// Naive TOTVAR: builds the doubly reflected array explicitly.
    fn naive_totvar(x: &[f64], tau0: f64, m: usize) -> (f64, usize) {
        let n = x.len();
        let mut ext = Vec::new();
        for j in (1..=n - 2).rev() {
            ext.push(2.0 * x[0] - x[j]);
        }
        let off = ext.len();
        ext.extend_from_slice(x);
        for j in 1..=n - 2 {
            ext.push(2.0 * x[n - 1] - x[n - 1 - j]);
        }
        let mut s = 0.0;
        for i in 1..n - 1 {
            let c = off + i;
            s += (ext[c - m] - 2.0 * ext[c] + ext[c + m]).powi(2);
        }
        let tau = m as f64 * tau0;
        (s / (2.0 * tau * tau * (n - 2) as f64), n - 2)
    }

    /// A window detrended by the half-average slope and reflected to 9m points.
    fn naive_extend(v: &[f64]) -> Vec<f64> {
        let l = v.len();
        let h = l / 2;
        let a = v[..h].iter().sum::<f64>() / h as f64;
        let b = v[l - h..].iter().sum::<f64>() / h as f64;
        let c = (b - a) / (l - h) as f64;
        let z: Vec<f64> = v
            .iter()
            .enumerate()
            .map(|(k, &t)| t - c * k as f64)
            .collect();
        let mut e: Vec<f64> = z.iter().rev().copied().collect();
        e.extend_from_slice(&z);
        e.extend(z.iter().rev());
        e
    }

    /// Naive MTOT: literal triple sum on each extended window (O(N m^2)).
    fn naive_mtotvar(x: &[f64], tau0: f64, m: usize) -> (f64, usize) {
        let windows = x.len() - 3 * m + 1;
        let mut total = 0.0;
        for n in 0..windows {
            let e = naive_extend(&x[n..n + 3 * m]);
            let mut s = 0.0;
            for i in 0..6 * m {
                let mut inner = 0.0;
                for k in i..i + m {
                    inner += e[k + 2 * m] - 2.0 * e[k + m] + e[k];
                }
                s += inner * inner;
            }
            total += s / (6 * m) as f64;
        }
        let tau = m as f64 * tau0;
        let mf = m as f64;
        (
            total / (2.0 * mf * mf * tau * tau * windows as f64),
            windows,
        )
    }

    /// Naive HTOT on rate samples with explicit averages.
    fn naive_htotvar(y: &[f64], m: usize) -> (f64, usize) {
        let windows = y.len() - 3 * m + 1;
        let mut total = 0.0;
        for n in 0..windows {
            let e = naive_extend(&y[n..n + 3 * m]);
            let mean = |s: usize| e[s..s + m].iter().sum::<f64>() / m as f64;
            let mut s = 0.0;
            for i in 0..6 * m {
                s += (mean(i + 2 * m) - 2.0 * mean(i + m) + mean(i)).powi(2);
            }
            total += s / (6 * m) as f64;
        }
        (total / (6.0 * windows as f64), windows)
    }

    #[test]
    fn fast_matches_naive() {
        for seed in 0..3u64 {
            for &n in &[3usize, 4, 7, 16, 33, 100, 211] {
                let y: Vec<f64> = white(n, seed).iter().map(|v| v + 4.0).collect();
                let tau0 = 0.5;
                let x = phase_from_rate(&y, tau0);
                for m in 1..=n / 2 {
                    let (v, t) = totvar(&x, tau0, m).unwrap();
                    let (vn, tn) = naive_totvar(&x, tau0, m);
                    assert_eq!(t, tn);
                    assert_rel(v, vn, FAST_VS_NAIVE_REL, "totvar");
                }
                for m in 1..=(n + 1) / 3 {
                    let (v, t) = mtotvar(&x, tau0, m).unwrap();
                    let (vn, tn) = naive_mtotvar(&x, tau0, m);
                    assert_eq!(t, tn);
                    assert_rel(v, vn, FAST_VS_NAIVE_REL, "mtotvar");
                    let (tv, _) = ttotvar(&x, tau0, m).unwrap();
                    let tau = m as f64 * tau0;
                    assert_rel(tv, vn * tau * tau / 3.0, FAST_VS_NAIVE_REL, "ttotvar");
                }
                for m in 2..=n / 3 {
                    let (v, t) = htotvar(&x, tau0, m).unwrap();
                    let (vn, tn) = naive_htotvar(&y, m);
                    assert_eq!(t, tn);
                    assert_rel(v, vn, FAST_VS_NAIVE_REL, "htotvar");
                }
            }
        }
    }

    /// The fast form in both domains against the direct kernel, every m on short series
    /// (windows fewer than, as many as, and more than the window length).
    #[test]
    fn fast_form_matches_direct_small() {
        for &n in &[3usize, 4, 5, 9, 17, 40, 101] {
            let y = white(n, n as u64 + 5);
            let x = phase_from_rate(&y, 1.0);
            for v in [&x[..], &y[..]] {
                for m in 1..=v.len() / 3 {
                    let (direct, _) = reflected_window_sum_direct(v, m).unwrap();
                    for domain in [Domain::Level, Domain::Increment] {
                        let (t, bound) = fast_reflected_sum(v, m, domain).unwrap();
                        let t = t / (6 * m) as f64;
                        assert!(
                            (t - direct).abs()
                                <= crate::prec::TOTAL_FAST_VS_DIRECT_REL * direct.abs().max(1e-300),
                            "n {n} m {m} {domain:?}: {t} vs {direct} (bound {bound})"
                        );
                    }
                }
            }
        }
    }

    fn cumsum(v: &[f64]) -> Vec<f64> {
        let mut s = 0.0;
        v.iter()
            .map(|t| {
                s += t;
                s
            })
            .collect()
    }

    fn flicker(n: usize, seed: u64) -> Vec<f64> {
        use rand::SeedableRng;
        let mut out = vec![0.0; n];
        crate::sim::flicker::Flicker::new(
            1.0,
            n as u64,
            rand_chacha::ChaCha8Rng::seed_from_u64(seed),
        )
        .add_to(&mut out);
        out
    }

    /// Kinds of phase noise for the fast-vs-direct tests (fixed seeds).
    fn phase_noise(kind: &str, n: usize, seed: u64) -> Vec<f64> {
        let w = white(n, seed);
        match kind {
            "white PM" => w,
            "white FM" => cumsum(&w),
            "random walk FM" => cumsum(&cumsum(&w)),
            "flicker PM" => flicker(n, seed),
            "flicker FM" => cumsum(&flicker(n, seed)),
            "white FM + drift" => cumsum(
                &w.iter()
                    .enumerate()
                    .map(|(k, v)| v + 1e-2 * k as f64)
                    .collect::<Vec<_>>(),
            ),
            _ => unreachable!(),
        }
    }

    /// The direct kernel on `v` less its line: the same sum in exact arithmetic (see
    /// [`remove_line`]), without the direct kernel's own rounding on an offset or a drift
    /// (up to a few 1e-12 relative on a strong drift). The reference for the bounds.
    fn clean_direct(v: &[f64], m: usize) -> f64 {
        reflected_window_sum_direct(&remove_line(v), m).unwrap().0
    }

    /// The fast form against the direct kernel (the reference and fallback) on longer
    /// series: prime lengths, m from just above the direct range to the largest
    /// (`3m <= N`), white PM, white FM and random walk FM phase (MTOT reads the phase,
    /// HTOT its increments). In each domain the fast form's error stays inside its own
    /// rounding bound; where that bound is below 1e-10 of the result it is within 1e-10
    /// of the direct sum; and the guarded kernel always is. (The bounds are checked
    /// against [`clean_direct`].)
    #[test]
    fn fast_path_matches_direct() {
        for &n in &[1237usize, 3001] {
            for (seed, kind) in ["white PM", "white FM", "random walk FM"]
                .iter()
                .enumerate()
            {
                let x = phase_noise(kind, n, seed as u64 + 40);
                let y: Vec<f64> = x.windows(2).map(|p| p[1] - p[0]).collect();
                for (what, v) in [("mtot", &x[..]), ("htot", &y[..])] {
                    let mut fast_used = 0;
                    let max_m = v.len() / 3;
                    for m in [33, 47, 64, 100, max_m / 2, max_m - 1, max_m] {
                        let (direct, windows) = reflected_window_sum_direct(v, m).unwrap();
                        let clean = clean_direct(v, m);
                        let case = format!("{what} {kind} n {n} m {m}");
                        for domain in [Domain::Level, Domain::Increment] {
                            let (t, bound) = fast_reflected_sum(v, m, domain).unwrap();
                            let (t, bound) = (t / (6 * m) as f64, bound / (6 * m) as f64);
                            let err = (t - clean).abs();
                            assert!(
                                err <= bound + 1e-13 * clean,
                                "{case} {domain:?}: {t} vs {clean}, bound {bound}"
                            );
                            if bound <= FAST_MAX_REL * t {
                                assert_rel(t, direct, FAST_MAX_REL, &case);
                            }
                        }
                        let (t, w, path) =
                            reflected_window_sum_guarded(v, m, FAST_MAX_REL).unwrap();
                        assert_eq!(w, windows);
                        assert_rel(t, direct, FAST_MAX_REL, &case);
                        if matches!(path, Path::Fast(_)) {
                            fast_used += 1;
                        }
                    }
                    assert!(
                        fast_used >= 3,
                        "{what} {kind} n {n}: fast path used {fast_used} times"
                    );
                }
            }
        }
    }

    /// Heavy: as [`fast_path_matches_direct`] at N = 30011 over octave m, with flicker
    /// PM and FM and a drift as well. Run with `cargo test -p gyronoise --lib -- --ignored`.
    #[test]
    #[ignore]
    fn fast_path_matches_direct_large() {
        let n = 30011;
        let kinds = [
            "white PM",
            "flicker PM",
            "white FM",
            "flicker FM",
            "random walk FM",
            "white FM + drift",
        ];
        for (seed, kind) in kinds.iter().enumerate() {
            let x = phase_noise(kind, n, seed as u64 + 70);
            let y: Vec<f64> = x.windows(2).map(|p| p[1] - p[0]).collect();
            for (what, v) in [("mtot", &x[..]), ("htot", &y[..])] {
                let max_m = v.len() / 3;
                let ms = (5..14).map(|e| 1usize << e).chain([max_m / 2, max_m]);
                for m in ms {
                    let (direct, _) = reflected_window_sum_direct(v, m).unwrap();
                    let clean = clean_direct(v, m);
                    let case = format!("{what} {kind} m {m}");
                    for domain in [Domain::Level, Domain::Increment] {
                        let (t, bound) = fast_reflected_sum(v, m, domain).unwrap();
                        let (t, bound) = (t / (6 * m) as f64, bound / (6 * m) as f64);
                        assert!(
                            (t - clean).abs() <= bound + 1e-13 * clean,
                            "{case} {domain:?}: {t} vs {clean}, bound {bound}"
                        );
                    }
                    let (t, _, path) = reflected_window_sum_guarded(v, m, FAST_MAX_REL).unwrap();
                    println!("{case}: {path:?}");
                    assert_rel(t, direct, FAST_MAX_REL, &case);
                }
            }
        }
    }

    /// The guard's fallback: white FM phase on a strong frequency drift. At m = 40 the
    /// drift's power, far below the pass band, dominates both domains' rounding bounds, so
    /// the direct kernel gives the result (bit for bit); at m = 400 the fast form passes.
    #[test]
    fn guard_falls_back_to_direct() {
        let n = 10007;
        let y: Vec<f64> = white(n, 9)
            .iter()
            .enumerate()
            .map(|(k, v)| v + 0.1 * k as f64)
            .collect();
        let x = phase_from_rate(&y, 1.0);
        let m = 40;
        let (direct, _) = reflected_window_sum_direct(&x, m).unwrap();
        for domain in [Domain::Level, Domain::Increment] {
            let (t, bound) = fast_reflected_sum(&x, m, domain).unwrap();
            assert!(bound > FAST_MAX_REL * t, "{domain:?}: bound {bound} of {t}");
        }
        let (t, _, path) = reflected_window_sum_guarded(&x, m, FAST_MAX_REL).unwrap();
        assert_eq!(path, Path::Direct);
        assert_eq!(t.to_bits(), direct.to_bits());
        let m = 400;
        let (direct, _) = reflected_window_sum_direct(&x, m).unwrap();
        let (t, _, path) = reflected_window_sum_guarded(&x, m, FAST_MAX_REL).unwrap();
        assert_eq!(path, Path::Fast(Domain::Increment));
        assert_rel(t, direct, FAST_MAX_REL, "m 400");
        // A zero threshold always falls back.
        let (t, _, path) = reflected_window_sum_guarded(&x, m, 0.0).unwrap();
        assert_eq!(path, Path::Direct);
        assert_eq!(t.to_bits(), direct.to_bits());
    }

    /// The integer autocorrelations of the filter and of its running sum, from their
    /// difference equations, against the literal sums.
    #[test]
    fn filter_autocorrelations() {
        for m in 1..=12usize {
            let g: Vec<i128> = (0..3 * m)
                .map(|j| if j / m == 1 { -2 } else { 1 })
                .collect();
            let hs: Vec<i128> = g
                .iter()
                .scan(0i128, |acc, &v| {
                    *acc += v;
                    Some(*acc)
                })
                .take(3 * m - 1)
                .collect();
            let corr =
                |u: &[i128], l: usize| -> i128 { u.iter().zip(&u[l..]).map(|(a, b)| a * b).sum() };
            let rl = rho_level(m);
            let ri = rho_increment(m);
            for l in 0..3 * m {
                assert_eq!(rl[l], corr(&g, l), "level m {m} L {l}");
            }
            for l in 0..3 * m - 1 {
                assert_eq!(ri[l], corr(&hs, l), "increment m {m} L {l}");
            }
        }
    }

    /// Heavy: larger N and m, with a drifting rate (stresses the per-window detrend).
    /// Run with `cargo test -p gyronoise --lib -- --ignored`.
    #[test]
    #[ignore]
    fn fast_matches_naive_large() {
        let n = 1500;
        let y: Vec<f64> = white(n, 77)
            .iter()
            .enumerate()
            .map(|(k, v)| v + 1e-3 * k as f64 + 50.0)
            .collect();
        let x = phase_from_rate(&y, 1.0);
        for m in [1usize, 2, 7, 50, 251, 500] {
            let (v, t) = mtotvar(&x, 1.0, m).unwrap();
            let (vn, tn) = naive_mtotvar(&x, 1.0, m);
            assert_eq!(t, tn);
            assert_rel(v, vn, FAST_VS_NAIVE_REL, "mtotvar large");
            if m > 1 {
                let (v, t) = htotvar(&x, 1.0, m).unwrap();
                let (vn, tn) = naive_htotvar(&y, m);
                assert_eq!(t, tn);
                assert_rel(v, vn, FAST_VS_NAIVE_REL, "htotvar large");
            }
            let (v, _) = totvar(&x, 1.0, m).unwrap();
            assert_rel(
                v,
                naive_totvar(&x, 1.0, m).0,
                FAST_VS_NAIVE_REL,
                "totvar large",
            );
        }
    }

    #[test]
    fn nbs14() {
        // SP 1065 p. 108 (doubly reflected TOTVAR) and the uncorrected Stable32 values.
        let x = phase_from_rate(&nbs14_1000(), 1.0);
        for (m, v) in [(1, 2.922319e-01), (10, 9.134743e-02), (100, 3.406530e-02)] {
            assert_rel(
                totvar(&x, 1.0, m).unwrap().0.sqrt(),
                v,
                PUBLISHED_REL,
                "totdev",
            );
        }
        for (m, v) in [(1, 2.0664e-01), (10, 5.5529e-02), (100, 1.9547e-02)] {
            assert_rel(
                mtotvar(&x, 1.0, m).unwrap().0.sqrt(),
                v,
                PUBLISHED_REL,
                "mtotdev",
            );
        }
        for (m, v) in [(1, 1.1930e-01), (10, 3.2060e-01), (100, 1.1285e+00)] {
            assert_rel(
                ttotvar(&x, 1.0, m).unwrap().0.sqrt(),
                v,
                PUBLISHED_REL,
                "ttotdev",
            );
        }
        let y10 = [
            892.0, 809.0, 823.0, 798.0, 671.0, 644.0, 883.0, 903.0, 677.0,
        ];
        let x10 = phase_from_rate(&y10, 1.0);
        type Est = fn(&[f64], f64, usize) -> Option<(f64, usize)>;
        let dev = |f: Est, m| f(&x10, 1.0, m).unwrap().0.sqrt();
        assert_rel(dev(totvar, 1), 91.22945, PUBLISHED_REL, "totdev10");
        assert_rel(dev(totvar, 2), 93.90379, PUBLISHED_REL, "totdev10");
        assert_rel(dev(mtotvar, 1), 6.4509e+01, PUBLISHED_REL, "mtotdev10");
        assert_rel(dev(mtotvar, 2), 6.4794e+01, PUBLISHED_REL, "mtotdev10");
        assert_rel(dev(ttotvar, 1), 3.7244e+01, PUBLISHED_REL, "ttotdev10");
        assert_rel(dev(ttotvar, 2), 7.4818e+01, PUBLISHED_REL, "ttotdev10");
        assert_rel(dev(htotvar, 1), 70.80607, PUBLISHED_REL, "htotdev10");
        // The published 91.16396 is corrected for white FM bias (factor 0.995).
        assert_rel(
            dev(htotvar, 2),
            91.16396 * 0.995f64.sqrt(),
            PUBLISHED_REL,
            "htotdev10",
        );
    }

    #[test]
    fn htot_removes_linear_drift_and_constant_is_zero() {
        let y: Vec<f64> = (0..300).map(|k| 2.0 + 0.01 * k as f64).collect();
        let x = phase_from_rate(&y, 1.0);
        for m in [2, 5, 20] {
            assert!(htotvar(&x, 1.0, m).unwrap().0.abs() < crate::prec::ZERO_VARIANCE_ABS);
        }
        let xc = phase_from_rate(&[3.0; 90], 1.0);
        for m in [1, 4, 13] {
            assert!(totvar(&xc, 1.0, m).unwrap().0.abs() < crate::prec::ZERO_VARIANCE_ABS);
            assert!(mtotvar(&xc, 1.0, m).unwrap().0.abs() < crate::prec::ZERO_VARIANCE_ABS);
        }
    }
}
