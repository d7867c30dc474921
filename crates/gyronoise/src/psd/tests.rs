use super::*;
use crate::testutil::{assert_rel, white};

fn series(rate: &[f64], tau0: f64) -> Series {
    Series::from_rate(rate, tau0, SeriesUnit::DegPerHour).unwrap()
}

/// The Welch average written from its definition: a direct DFT of every mean-removed,
/// Hann-windowed segment (Welch 1967, eq. 3-5), no FFT.
fn naive_welch(y: &[f64], l: usize, tau0: f64) -> Vec<f64> {
    let s = l / 2;
    let k = (y.len() - l) / s + 1;
    let w: Vec<f64> = (0..l)
        .map(|t| 0.5 * (1.0 - (2.0 * std::f64::consts::PI * t as f64 / l as f64).cos()))
        .collect();
    let ww: f64 = w.iter().map(|x| x * x).sum();
    (1..=(l - 1) / 2)
        .map(|j| {
            let mut acc = 0.0;
            for seg in 0..k {
                let x = &y[seg * s..seg * s + l];
                let mean = x.iter().sum::<f64>() / l as f64;
                let (mut re, mut im) = (0.0, 0.0);
                for t in 0..l {
                    let a = -2.0 * std::f64::consts::PI * (j * t) as f64 / l as f64;
                    re += (x[t] - mean) * w[t] * a.cos();
                    im += (x[t] - mean) * w[t] * a.sin();
                }
                acc += re * re + im * im;
            }
            2.0 * tau0 * acc / (ww * k as f64)
        })
        .collect()
}

#[test]
fn matches_the_naive_periodogram_average() {
    for (n, l) in [(300, 64), (1000, 100), (517, 33)] {
        let y: Vec<f64> = white(n, 7 + n as u64)
            .iter()
            .map(|v| 3.0 + 2.0 * v)
            .collect();
        let p = welch(
            &series(&y, 0.02),
            &PsdOptions {
                segment_len: Some(l),
                ..PsdOptions::default()
            },
        )
        .unwrap();
        let naive = naive_welch(&y, l, 0.02);
        assert_eq!(p.psd.len(), naive.len());
        for (j, (a, b)) in p.psd.iter().zip(&naive).enumerate() {
            assert_rel(*a, *b, 1e-9, &format!("n {n} l {l} bin {j}"));
            assert_rel(
                p.frequency_hz[j],
                (j + 1) as f64 / (l as f64 * 0.02),
                1e-12,
                "f",
            );
        }
    }
}

#[test]
fn hann_dof_is_percival_walden_292c() {
    for k in [2usize, 5, 31, 200] {
        let l = 256;
        let nu = welch_dof(&hann(l), k, l / 2);
        let kf = k as f64;
        assert_rel(nu, 36.0 * kf * kf / (19.0 * kf - 1.0), 1e-12, "nu");
    }
    let w = hann(128);
    assert_rel(bin_correlation(&w, 1), 4.0 / 9.0, 1e-12, "r1");
    assert_rel(bin_correlation(&w, 2), 1.0 / 36.0, 1e-12, "r2");
    assert!(bin_correlation(&w, 3) < 1e-20);
}

#[test]
fn white_noise_level_is_two_sigma_squared_tau0() {
    // sigma = 0.5 deg/h at 100 Hz: one-sided 2 sigma^2 tau0 = 0.005 (deg/h)^2/Hz,
    // noise density sigma sqrt(tau0) = 0.05 deg/h/sqrt(Hz), N = 0.05/60 deg/sqrt(h).
    let (sigma, tau0) = (0.5, 0.01);
    let mut covered = 0;
    let runs = 40;
    for seed in 0..runs {
        let y: Vec<f64> = white(1 << 16, 100 + seed)
            .iter()
            .map(|v| sigma * v)
            .collect();
        let p = welch(
            &series(&y, tau0),
            &PsdOptions {
                segment_len: None,
                confidence: 0.95,
            },
        )
        .unwrap();
        let w = p.white.expect("white noise has a white level");
        let truth = 2.0 * sigma * sigma * tau0;
        assert_rel(w.psd.value, truth, 0.05, "level");
        if w.psd.low <= truth && truth <= w.psd.high {
            covered += 1;
        }
        // The plateau is the whole spectrum but for the lowest octaves' few bins.
        assert!(w.f_high_hz > 0.45 / tau0, "{}", w.f_high_hz);
        assert!(w.n_bins > p.psd.len() / 2);
        let arw = w.arw_deg_per_sqrt_h.unwrap();
        assert_rel(arw.value, sigma * tau0.sqrt() / 60.0, 0.03, "N");
        assert!(
            p.lines.is_empty(),
            "seed {seed}: spurious lines {:?}",
            p.lines
        );
        // Bands: 95 % of the bins hold the truth.
        let inside = p
            .psd_low
            .iter()
            .zip(&p.psd_high)
            .filter(|(lo, hi)| **lo <= truth && truth <= **hi)
            .count() as f64
            / p.psd.len() as f64;
        assert!((inside - 0.95).abs() < 0.03, "seed {seed}: {inside}");
    }
    // 40 runs at 95 %: at least 33 with probability > 0.99.
    assert!(covered >= 33, "{covered} of {runs}");
}

#[test]
fn finds_a_sinusoid_with_its_amplitude() {
    let (tau0, n) = (0.01, 1 << 17);
    let (amp, f0) = (0.8, 7.31);
    let y: Vec<f64> = white(n, 5)
        .iter()
        .enumerate()
        .map(|(k, v)| v + amp * (2.0 * std::f64::consts::PI * f0 * k as f64 * tau0).sin())
        .collect();
    let p = welch(&series(&y, tau0), &PsdOptions::default()).unwrap();
    assert_eq!(p.lines.len(), 1, "{:?}", p.lines);
    let line = p.lines[0];
    let df = 1.0 / (p.segment_len as f64 * tau0);
    assert!((line.frequency_hz - f0).abs() < df, "{line:?}");
    assert_rel(line.amplitude, amp, 0.05, "amplitude");
    // The line does not move the white level.
    let w = p.white.unwrap();
    assert_rel(w.psd.value, 2.0 * tau0, 0.05, "level");
}

#[test]
fn a_sloping_spectrum_has_no_white_level() {
    // A random walk of the rate: S ~ f^-2 everywhere.
    let y = crate::testutil::cumsum(&white(1 << 15, 9));
    let p = welch(&series(&y, 1.0), &PsdOptions::default()).unwrap();
    assert!(p.white.is_none(), "{:?}", p.white);
}

#[test]
fn refuses_what_it_cannot_estimate() {
    let y = white(100, 1);
    let s = series(&y, 1.0);
    let short = PsdOptions {
        segment_len: Some(8),
        ..PsdOptions::default()
    };
    assert!(matches!(
        welch(&s, &short),
        Err(Error::InvalidParameter { .. })
    ));
    let long = PsdOptions {
        segment_len: Some(80),
        ..PsdOptions::default()
    };
    assert!(matches!(welch(&s, &long), Err(Error::TooFewSamples { .. })));
    let bad = PsdOptions {
        confidence: 1.5,
        ..PsdOptions::default()
    };
    assert!(welch(&s, &bad).is_err());
    assert_eq!(default_segment_len(10), MIN_SEGMENT_LEN);
    assert_eq!(default_segment_len(324_000), 16_384);
    assert_eq!(default_segment_len(usize::MAX / 2), MAX_DEFAULT_SEGMENT_LEN);
}
