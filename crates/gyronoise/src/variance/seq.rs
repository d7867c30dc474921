//! Sequences derived from the phase (detrended, or the detrended running sum of the
//! detrended phase) generated piece by piece, so that the all-factors-at-once sums
//! ([`super::bands`]) need no copy of the whole derived array next to the phase.
//!
//! Every value is computed by the same floating-point operations, in the same order,
//! as a loop over the whole array would (detrending, compensated running sum), whatever
//! piece it is generated in: a piece starting at `k` gives `w_k` bit for bit (tested
//! against the array forms).

use crate::sum::Neumaier;

/// A sequence `w_0 .. w_{len-1}` that can be generated in pieces.
pub(crate) trait Seq: Sync {
    /// Number of values.
    fn len(&self) -> usize;
    /// Writes `w[start .. start + out.len()]` into `out`, with 0 past the end.
    fn fill(&self, start: usize, out: &mut [f64]);
}

/// The least-squares polynomial of degree 0, 1 or 2 of a sequence of `n` values on the
/// orthogonal basis `1, t, t^2 - mean(t^2)` (`t = k - (n - 1)/2`), fitted one coefficient
/// after the other (the three are mutually orthogonal on the symmetric grid).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PolyFit {
    deg: usize,
    n: usize,
    kbar: f64,
    mean: f64,
    slope: f64,
    quad: f64,
    t2bar: f64,
}

impl PolyFit {
    /// Fits `values()` (called once per coefficient, each time the whole sequence in
    /// order, `n` values).
    pub(crate) fn fit<I: Iterator<Item = f64>>(
        n: usize,
        deg: usize,
        values: impl Fn() -> I,
    ) -> PolyFit {
        let nf = n as f64;
        let kbar = (nf - 1.0) / 2.0;
        let t2bar = (nf * nf - 1.0) / 12.0;
        let mut f = PolyFit {
            deg,
            n,
            kbar,
            mean: 0.0,
            slope: 0.0,
            quad: 0.0,
            t2bar,
        };
        if n == 0 {
            return f;
        }
        f.mean = values().sum::<f64>() / nf;
        if deg >= 1 && n > 1 {
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (k, v) in values().enumerate() {
                let a = v - f.mean;
                let t = k as f64 - kbar;
                sxy += t * a;
                sxx += t * t;
            }
            f.slope = sxy / sxx;
        }
        if deg >= 2 && n > 2 {
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (k, v) in values().enumerate() {
                let a = (v - f.mean) - f.slope * (k as f64 - kbar);
                let p = f.p2(k);
                sxy += p * a;
                sxx += p * p;
            }
            f.quad = sxy / sxx;
        }
        f
    }

    fn p2(&self, k: usize) -> f64 {
        let t = k as f64 - self.kbar;
        t * t - self.t2bar
    }

    /// `v` (the value at index `k`) less the polynomial.
    #[inline]
    pub(crate) fn apply(&self, k: usize, v: f64) -> f64 {
        let mut a = v - self.mean;
        if self.deg >= 1 && self.n > 1 {
            a -= self.slope * (k as f64 - self.kbar);
        }
        if self.deg >= 2 && self.n > 2 {
            a -= self.quad * self.p2(k);
        }
        a
    }
}

/// `x` less its least-squares polynomial of degree `deg` ([`PolyFit`]).
#[derive(Clone, Copy)]
pub(crate) struct Detrended<'a> {
    x: &'a [f64],
    fit: PolyFit,
}

impl<'a> Detrended<'a> {
    pub(crate) fn new(x: &'a [f64], deg: usize) -> Self {
        Detrended {
            x,
            fit: PolyFit::fit(x.len(), deg, || x.iter().copied()),
        }
    }

    /// The largest `|x_k|`.
    pub(crate) fn x_max(&self) -> f64 {
        self.x.iter().fold(0.0f64, |a, &v| a.max(v.abs()))
    }
}

impl Seq for Detrended<'_> {
    fn len(&self) -> usize {
        self.x.len()
    }

    fn fill(&self, start: usize, out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            let k = start + j;
            *o = match self.x.get(k) {
                Some(&v) => self.fit.apply(k, v),
                None => 0.0,
            };
        }
    }
}

/// The first `n` values of a sequence, as a sequence.
pub(crate) struct Prefix<S: Seq> {
    pub(crate) inner: S,
    pub(crate) n: usize,
}

impl<S: Seq> Seq for Prefix<S> {
    fn len(&self) -> usize {
        self.n
    }

    fn fill(&self, start: usize, out: &mut [f64]) {
        let have = self.n.saturating_sub(start).min(out.len());
        self.inner.fill(start, &mut out[..have]);
        out[have..].fill(0.0);
    }
}

/// Values of the compensated running sum between two checkpoints.
const RUN_CHECKPOINT: usize = 1 << 12;

/// The running sum `C_k = sum_{i<k} z_i` (`k = 0 ..= len(z)`, Neumaier-compensated) of a
/// sequence `z`, less its least-squares quadratic: the sequence whose third differences
/// are the window sums of second differences of `z` (the modified Allan sums,
/// [`super::allm::Dense::mvar`]). The compensated sum's state is kept every
/// [`RUN_CHECKPOINT`] values, so a piece is generated from the nearest checkpoint.
pub(crate) struct RunningSumPoly<S: Seq> {
    z: S,
    checkpoints: Vec<(f64, f64)>,
    fit: PolyFit,
    c_max: f64,
}

/// The compensated running sums of `z` from the state `(s, comp)` at index `from`,
/// `C_from, C_from+1, ...`, `count` of them, each handed to `f`.
fn run_sums<S: Seq + ?Sized>(
    z: &S,
    from: usize,
    (mut s, mut comp): (f64, f64),
    count: usize,
    mut f: impl FnMut(usize, f64, (f64, f64)),
) {
    let n = z.len();
    let mut buf = vec![0.0; RUN_CHECKPOINT.min(count.max(1))];
    let mut k = from;
    let end = from + count;
    while k < end {
        let piece = (end - k).min(buf.len());
        // C_k needs z_0 .. z_{k-1}; the next value needs z_k.
        let take = piece.min(n.saturating_sub(k));
        z.fill(k, &mut buf[..take]);
        for j in 0..piece {
            let cur = if k == 0 { 0.0 } else { s + comp };
            f(k, cur, (s, comp));
            if j < take {
                let mut acc = Neumaier { sum: s, comp };
                acc.add(buf[j]);
                (s, comp) = (acc.sum, acc.comp);
            }
            k += 1;
        }
    }
}

impl<S: Seq> RunningSumPoly<S> {
    pub(crate) fn new(z: S) -> Self {
        let len = z.len() + 1;
        let mut checkpoints = Vec::with_capacity(len / RUN_CHECKPOINT + 1);
        let mut c_max = 0.0f64;
        run_sums(&z, 0, (0.0, 0.0), len, |k, c, state| {
            if k % RUN_CHECKPOINT == 0 {
                checkpoints.push(state);
            }
            c_max = c_max.max(c.abs());
        });
        let values = || RunIter::new(&z, len);
        let fit = PolyFit::fit(len, 2, values);
        RunningSumPoly {
            z,
            checkpoints,
            fit,
            c_max,
        }
    }

    /// The largest `|C_k|`.
    pub(crate) fn c_max(&self) -> f64 {
        self.c_max
    }
}

impl<S: Seq> Seq for RunningSumPoly<S> {
    fn len(&self) -> usize {
        self.z.len() + 1
    }

    fn fill(&self, start: usize, out: &mut [f64]) {
        let len = self.len();
        let have = len.saturating_sub(start).min(out.len());
        out[have..].fill(0.0);
        if have == 0 {
            return;
        }
        let ck = start / RUN_CHECKPOINT;
        let from = ck * RUN_CHECKPOINT;
        let fit = self.fit;
        run_sums(
            &self.z,
            from,
            self.checkpoints[ck],
            start + have - from,
            |k, c, _| {
                if k >= start {
                    out[k - start] = fit.apply(k, c);
                }
            },
        );
    }
}

/// The compensated running sums of `z`, `C_0 .. C_{len-1}`, in order (for the fit).
struct RunIter<'a, S: Seq + ?Sized> {
    z: &'a S,
    len: usize,
    k: usize,
    state: (f64, f64),
    buf: Vec<f64>,
    buf_start: usize,
}

impl<'a, S: Seq + ?Sized> RunIter<'a, S> {
    fn new(z: &'a S, len: usize) -> Self {
        RunIter {
            z,
            len,
            k: 0,
            state: (0.0, 0.0),
            buf: Vec::new(),
            buf_start: 0,
        }
    }
}

impl<S: Seq + ?Sized> Iterator for RunIter<'_, S> {
    type Item = f64;

    fn next(&mut self) -> Option<f64> {
        if self.k >= self.len {
            return None;
        }
        let (s, comp) = self.state;
        let cur = if self.k == 0 { 0.0 } else { s + comp };
        let n = self.z.len();
        if self.k < n {
            if self.buf.is_empty() || self.k >= self.buf_start + self.buf.len() {
                let piece = RUN_CHECKPOINT.min(n - self.k);
                self.buf.resize(piece, 0.0);
                self.buf_start = self.k;
                self.z.fill(self.k, &mut self.buf);
            }
            let mut acc = Neumaier { sum: s, comp };
            acc.add(self.buf[self.k - self.buf_start]);
            self.state = (acc.sum, acc.comp);
        }
        self.k += 1;
        Some(cur)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{phase_from_rate, white};
    use crate::variance::allm::remove_poly;

    /// The array form of the detrending, written out as a loop over the whole array:
    /// the reference the pieces must reproduce bit for bit.
    fn reference_remove_poly(v: &[f64], deg: usize) -> Vec<f64> {
        let n = v.len();
        if n == 0 {
            return Vec::new();
        }
        let nf = n as f64;
        let kbar = (nf - 1.0) / 2.0;
        let mean = v.iter().sum::<f64>() / nf;
        let mut out: Vec<f64> = v.iter().map(|&a| a - mean).collect();
        if deg >= 1 && n > 1 {
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (k, &a) in out.iter().enumerate() {
                let t = k as f64 - kbar;
                sxy += t * a;
                sxx += t * t;
            }
            let slope = sxy / sxx;
            for (k, a) in out.iter_mut().enumerate() {
                *a -= slope * (k as f64 - kbar);
            }
        }
        if deg >= 2 && n > 2 {
            let t2bar = (nf * nf - 1.0) / 12.0;
            let p2 = |k: usize| {
                let t = k as f64 - kbar;
                t * t - t2bar
            };
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (k, &a) in out.iter().enumerate() {
                let p = p2(k);
                sxy += p * a;
                sxx += p * p;
            }
            let c = sxy / sxx;
            for (k, a) in out.iter_mut().enumerate() {
                *a -= c * p2(k);
            }
        }
        out
    }

    fn collect<S: Seq + ?Sized>(s: &S, piece: usize) -> Vec<f64> {
        let mut out = vec![0.0; s.len()];
        for (j, chunk) in out.chunks_mut(piece).enumerate() {
            s.fill(j * piece, chunk);
        }
        out
    }

    #[test]
    fn pieces_give_the_arrays_bits() {
        let x = phase_from_rate(&white(10_007, 3), 0.5);
        for deg in [0usize, 1, 2] {
            let want = reference_remove_poly(&x, deg);
            let arr = remove_poly(&x, deg);
            assert!(arr
                .iter()
                .zip(&want)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            let d = Detrended::new(&x, deg);
            for piece in [1usize, 7, 4096, 20_000] {
                let got = collect(&d, piece);
                assert!(got
                    .iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits()));
            }
        }
        // The running sum of the detrended phase, less a quadratic: as
        // `window_second_diff_sums` builds it.
        let z = reference_remove_poly(&x, 1);
        let mut cs = Vec::with_capacity(z.len() + 1);
        let mut acc = Neumaier::default();
        cs.push(0.0);
        for &v in &z {
            acc.add(v);
            cs.push(acc.value());
        }
        let want = reference_remove_poly(&cs, 2);
        let zd = Detrended::new(&x, 1);
        let r = RunningSumPoly::new(zd);
        assert_eq!(r.len(), want.len());
        for piece in [1usize, 999, 4096, 5000, 30_000] {
            let got = collect(&r, piece);
            assert!(
                got.iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "piece {piece}"
            );
        }
        let cmax = cs.iter().fold(0.0f64, |a, &v| a.max(v.abs()));
        assert_eq!(r.c_max().to_bits(), cmax.to_bits());
        // A prefix of the detrended phase.
        let p = Prefix { inner: zd, n: 100 };
        let got = collect(&p, 33);
        assert!(got
            .iter()
            .zip(&z[..100])
            .all(|(a, b)| a.to_bits() == b.to_bits()));
    }
}
