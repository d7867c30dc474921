//! The simulator checked against theory (issue 4, item 2).
//!
//! Each noise component alone must give the overlapping Allan variance its analytic
//! curve predicts. The estimate averaged over `S` seeds is compared with the theory at
//! every octave tau, inside `Z_BOUND` standard deviations of a chi-squared estimate with
//! `S * edf` degrees of freedom (relative standard deviation `sqrt(2 / (S edf))`), edf
//! from the simple approximations for the overlapping Allan variance of NIST SP 1065
//! (Table 5, after Howe, Allan & Barnes), plus a stated systematic allowance where the
//! simulator is only approximately that noise (flicker).
//!
//! The default suite runs in seconds; the heavier versions are `#[ignore]`d:
//! `cargo test -p gyronoise --release sim::tests -- --ignored --nocapture`.

use super::*;
use crate::variance::oavar;

/// Standard deviations allowed between the seed-averaged estimate and the theory. The
/// seeds are fixed, so the tests are deterministic; 4 sigma leaves room for the
/// approximation of the edf formulas over some 15 taus per test.
pub(super) const Z_BOUND: f64 = 4.0;

/// Flicker: allowance for the generator's exact expected Allan variance departing from
/// the plateau — under 1.5 % at tau0 and 2 tau0, under 0.6 % from 4 tau0
/// (`flicker::tests::fast_pole_weights_flatten_the_short_tau_end`), under 1.5 % up to
/// N tau0 / 2 (the band's upper edge) — with some room.
const FLICKER_SYSTEMATIC_REL: f64 = 0.02;

/// SP 1065 simple edf approximations for OAVAR, `n` rate samples, factor `m`.
pub(super) fn edf_white_fm(n: usize, m: usize) -> f64 {
    let (n, m) = (n as f64, m as f64);
    (3.0 * (n - 1.0) / (2.0 * m) - 2.0 * (n - 2.0) / n) * 4.0 * m * m / (4.0 * m * m + 5.0)
}
fn edf_flicker_fm(n: usize, m: usize) -> f64 {
    let (n, m) = (n as f64, m as f64);
    if m == 1.0 {
        2.0 * (n - 2.0) / (2.3 * n - 4.9)
    } else {
        5.0 * n * n / (4.0 * m * (n + 3.0 * m))
    }
}
pub(super) fn edf_rw_fm(n: usize, m: usize) -> f64 {
    let (n, m) = (n as f64, m as f64);
    (n - 2.0) / m * ((n - 1.0).powi(2) - 3.0 * m * (n - 1.0) + 4.0 * m * m) / (n - 3.0).powi(2)
}

pub(super) fn octaves(max_m: usize) -> impl Iterator<Item = usize> {
    std::iter::successors(Some(1usize), |m| Some(m * 2)).take_while(move |&m| m <= max_m)
}

/// The OAVAR at factors `ms` of `kind`'s series for `params`, averaged over `seeds`.
fn mean_oavar(params: &GyroParams, kind: OutputKind, seeds: &[u64], ms: &[usize]) -> Vec<f64> {
    let mut acc = vec![0.0; ms.len()];
    for &seed in seeds {
        let p = GyroParams {
            seed,
            ..params.clone()
        };
        let s = Simulator::new(&p).unwrap().into_series(kind).unwrap();
        for (a, &m) in acc.iter_mut().zip(ms) {
            *a += oavar(s.phase(), s.tau0_s(), m).unwrap().0;
        }
    }
    acc.iter().map(|a| a / seeds.len() as f64).collect()
}

/// Checks `est[i]` against `theory(tau_s)` with `edf(n, m)` per seed; returns the ratios.
#[track_caller]
#[allow(clippy::too_many_arguments)]
pub(super) fn check_curve(
    what: &str,
    params: &GyroParams,
    ms: &[usize],
    est: &[f64],
    theory: impl Fn(f64) -> f64,
    edf: impl Fn(usize, usize) -> f64,
    n_seeds: usize,
    systematic_rel: f64,
) -> Vec<f64> {
    let n = params.n_samples as usize;
    let mut ratios = Vec::new();
    for (&m, &e) in ms.iter().zip(est) {
        let tau = m as f64 * params.tau0_s;
        let t = theory(tau);
        let sd = (2.0 / (n_seeds as f64 * edf(n, m))).sqrt();
        let r = e / t;
        ratios.push(r);
        assert!(
            (r - 1.0).abs() <= Z_BOUND * sd + systematic_rel,
            "{what}: m = {m}: estimate/theory = {r:.4}, allowed ±{:.4}",
            Z_BOUND * sd + systematic_rel
        );
    }
    ratios
}

pub(super) fn base(n: u64) -> GyroParams {
    GyroParams {
        n_samples: n,
        ..GyroParams::default()
    }
}

#[test]
fn white_rate_gives_a1_over_tau() {
    let n = 1 << 16;
    let p = GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 0.01,
        },
        tau0_s: 0.5,
        ..base(n)
    };
    let ms: Vec<usize> = octaves(n as usize / 8).collect();
    let seeds = [1, 2, 3, 4];
    let est = mean_oavar(&p, OutputKind::IdealRate, &seeds, &ms);
    let a1 = p.model_truth().a1;
    assert_eq!(a1, 1e-4);
    check_curve(
        "white",
        &p,
        &ms,
        &est,
        |tau_s| a1 / (tau_s / 3600.0),
        edf_white_fm,
        seeds.len(),
        0.0,
    );
}

#[test]
fn split_a1_is_b0_plus_b1_over_p() {
    let w = WhiteRate::Split {
        b0_1e8_deg2_per_h: 14.0,
        b1_1e8_deg2_per_h_v: 3.8,
        intensity_v: 0.2,
    };
    assert!((w.a1_deg2_per_h() - 33e-8).abs() < 1e-20);
    // The paper's gyro 1: a1 = 20e-8 deg^2/h is an ARW of 4.47e-4 deg/sqrt(h).
    let w = WhiteRate::Split {
        b0_1e8_deg2_per_h: 20.0,
        b1_1e8_deg2_per_h_v: 0.0,
        intensity_v: 1.0,
    };
    assert!((w.arw_deg_per_sqrt_h() - 4.4721e-4).abs() < crate::prec::QUOTED_E4_ABS);
    // And the simulation follows it: OAVAR(tau0) = a1 / tau0_h.
    let p = GyroParams {
        white: WhiteRate::Split {
            b0_1e8_deg2_per_h: 14.0,
            b1_1e8_deg2_per_h_v: 3.8,
            intensity_v: 0.2,
        },
        ..base(1 << 16)
    };
    let est = mean_oavar(&p, OutputKind::IdealRate, &[5], &[1]);
    let t = 33e-8 * 3600.0;
    let sd = (2.0 / edf_white_fm(1 << 16, 1)).sqrt();
    assert!((est[0] / t - 1.0).abs() < Z_BOUND * sd, "{}", est[0] / t);
}

/// Noise per sample of about one count or more: the counting error is independent and
/// uniform, and adds `3 Q^2 / tau^2` (white phase noise) to the white rate's `a1 / tau`.
#[test]
fn counting_adds_3q2_over_tau2_when_noise_exceeds_a_count() {
    let n = 1 << 16;
    // tau0 = 1 s, K = 1.38e5, plain counting: q = 4.15e-4 deg; sigma = 1 count per sample.
    let mut p = GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 0.0,
        },
        bias_deg_per_h: 2.0,
        ..base(n)
    };
    let q = p.count_deg();
    assert!(
        (q - 4.1519e-4).abs() < crate::prec::QUOTED_E4_ABS,
        "one pulse of K4 is 4.1519e-4 deg"
    );
    p.white = WhiteRate::Arw {
        arw_deg_per_sqrt_h: q * 60.0,
    };
    assert!((p.white_sigma_counts() - 1.0).abs() < crate::prec::EXACT_F64_REL);
    let t = p.model_truth();
    assert!((t.a2 - 3.0 * (q / 12f64.sqrt()).powi(2)).abs() < 1e-20);
    let ms: Vec<usize> = octaves(n as usize / 8).collect();
    let seeds = [11, 12, 13, 14];
    let est = mean_oavar(&p, OutputKind::Counts, &seeds, &ms);
    let ratios = check_curve(
        "white + counting",
        &p,
        &ms,
        &est,
        |tau_s| t.avar(tau_s),
        edf_white_fm,
        seeds.len(),
        0.0,
    );
    // The quantization term is resolved: without it the m = 1 ratio would be 1.25.
    let without_q = est[0] / (t.a1 / (1.0 / 3600.0));
    assert!((without_q - 1.25).abs() < 0.02, "{without_q}");
    assert!((ratios[0] - 1.0).abs() < 0.01);

    // Same realisation, counted and not: the difference of the two Allan variances is
    // the counting term alone, which is white phase noise, q^2 / (4 tau^2).
    let mut diffs = vec![Vec::new(); 4];
    for &seed in &seeds {
        let p = GyroParams { seed, ..p.clone() };
        let c = Simulator::new(&p)
            .unwrap()
            .into_series(OutputKind::Counts)
            .unwrap();
        let i = Simulator::new(&p)
            .unwrap()
            .into_series(OutputKind::IdealRate)
            .unwrap();
        for (j, m) in [1usize, 2, 4, 8].into_iter().enumerate() {
            let d = oavar(c.phase(), 1.0, m).unwrap().0 - oavar(i.phase(), 1.0, m).unwrap().0;
            diffs[j].push(d / (t.a2 / (m as f64 / 3600.0).powi(2)));
        }
    }
    for (j, d) in diffs.iter().enumerate() {
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (d.len() - 1) as f64;
        let se = (var / d.len() as f64).sqrt();
        assert!(
            (mean - 1.0).abs() < Z_BOUND * se + 0.02,
            "m = {}: counting term / theory = {mean:.4} ± {se:.4}",
            1 << j
        );
    }
}

/// Noise per sample well below one count: the phase crosses a count boundary only now
/// and then, the counting error is strongly correlated from sample to sample, and the
/// white-phase law `3 Q^2 / tau^2` is wrong — the Allan variance of the counts is far
/// below `a1 / tau + 3 Q^2 / tau^2` at short tau and approaches it only once tau is long
/// enough for the phase to wander over many counts (here sigma = 0.05 count per sample:
/// about 400 samples per count).
#[test]
fn counting_error_is_not_white_when_noise_is_below_a_count() {
    let n = 1 << 16;
    let mut p = base(n);
    p.white = WhiteRate::Arw {
        arw_deg_per_sqrt_h: p.count_deg() * 60.0 * 0.05,
    };
    assert!((p.white_sigma_counts() - 0.05).abs() < crate::prec::EXACT_F64_REL);
    let t = p.model_truth();
    let ms = [1usize, 4, 16, 64, 256, 1024, 4096];
    let seeds = [21, 22, 23, 24];
    let est = mean_oavar(&p, OutputKind::Counts, &seeds, &ms);
    let ratio: Vec<f64> = ms
        .iter()
        .zip(&est)
        .map(|(&m, e)| e / t.avar(m as f64))
        .collect();
    eprintln!(
        "sigma = 0.05 count: OAVAR(counts) / (a1/tau + 3Q^2/tau^2) at m = {ms:?}: {ratio:.3?}"
    );
    assert!(ratio[0] < 0.3, "short tau: far below the white-phase law");
    assert!(ratio[1] < 0.5);
    assert!(
        (ratio[6] - 1.0).abs() < 0.35,
        "long tau: the law is approached"
    );
}

#[test]
fn flicker_plateau_is_2ln2_over_pi_b2() {
    let n = 1 << 16;
    let p = GyroParams {
        bias_instability_deg_per_h: 0.01,
        ..base(n)
    };
    let ms: Vec<usize> = octaves(n as usize / 16).collect();
    let seeds = [31, 32, 33, 34, 35, 36, 37, 38];
    let est = mean_oavar(&p, OutputKind::IdealRate, &seeds, &ms);
    let plateau = p.model_truth().a0;
    assert!(
        (plateau - 2.0 * 2f64.ln() / std::f64::consts::PI * 1e-4).abs()
            < crate::prec::BIAS_INSTABILITY_A0_ABS
    );
    let r = check_curve(
        "flicker",
        &p,
        &ms,
        &est,
        |_| plateau,
        edf_flicker_fm,
        seeds.len(),
        FLICKER_SYSTEMATIC_REL,
    );
    eprintln!("flicker plateau ratio at m = {ms:?}: {r:.3?}");
}

#[test]
fn rate_random_walk_gives_k2_tau_over_3() {
    let n = 1 << 16;
    let p = GyroParams {
        rrw_deg_per_h_per_sqrt_h: 0.5,
        tau0_s: 2.0,
        ..base(n)
    };
    let ms: Vec<usize> = octaves(n as usize / 8).collect();
    let seeds = [41, 42, 43, 44, 45, 46, 47, 48];
    let est = mean_oavar(&p, OutputKind::IdealRate, &seeds, &ms);
    let a3 = p.model_truth().a3;
    assert!((a3 - 0.25 / 3.0).abs() < 1e-15);
    let r = check_curve(
        "rrw",
        &p,
        &ms,
        &est,
        |tau_s| a3 * tau_s / 3600.0,
        edf_rw_fm,
        seeds.len(),
        0.0,
    );
    // Interval averaging makes it exact down to m = 1 (point samples of a random walk
    // would give (m/3 + 1/(6m)) sigma^2: 1.5 times too much at m = 1).
    assert!((r[0] - 1.0).abs() < 0.02, "{}", r[0]);
}

#[test]
fn ramp_gives_r2_tau2_over_2_and_bias_gives_zero() {
    let n = 4096;
    let p = GyroParams {
        ramp_deg_per_h2: 100.0,
        bias_deg_per_h: 15.0,
        tau0_s: 0.1,
        ..base(n)
    };
    let s = Simulator::new(&p)
        .unwrap()
        .into_series(OutputKind::IdealRate)
        .unwrap();
    let a4 = p.model_truth().a4;
    for m in octaves(n as usize / 2) {
        let tau_h = m as f64 * 0.1 / 3600.0;
        let v = oavar(s.phase(), 0.1, m).unwrap().0;
        crate::testutil::assert_rel(v, a4 * tau_h * tau_h, 1e-6, "ramp");
    }
    let p = GyroParams {
        bias_deg_per_h: 15.0,
        ..base(n)
    };
    let s = Simulator::new(&p)
        .unwrap()
        .into_series(OutputKind::IdealRate)
        .unwrap();
    for m in octaves(n as usize / 2) {
        assert!(oavar(s.phase(), 1.0, m).unwrap().0 <= 1e-24 * 225.0);
    }
    // Counted, a steady bias leaves only the deterministic counting error: bounded by
    // the worst second difference of a phase error in [0, q), (2q)^2 / (2 tau^2).
    let q_deg_h_s = p.count_deg() * 3600.0;
    let s = Simulator::new(&p)
        .unwrap()
        .into_series(OutputKind::Counts)
        .unwrap();
    for m in octaves(n as usize / 2) {
        let tau = m as f64;
        assert!(oavar(s.phase(), 1.0, m).unwrap().0 <= 2.0 * (q_deg_h_s / tau).powi(2));
    }
}

#[test]
fn model_truth_is_the_spec_table() {
    let p = GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 0.002,
        },
        bias_instability_deg_per_h: 0.01,
        rrw_deg_per_h_per_sqrt_h: 0.03,
        ramp_deg_per_h2: 0.2,
        resolution: 4,
        ..base(10)
    };
    let t = p.model_truth();
    let q = 180.0 / std::f64::consts::PI / (1.38e5 * 4.0);
    crate::testutil::assert_rel(t.a1, 4e-6, crate::prec::EXACT_F64_REL, "a1 = N^2");
    crate::testutil::assert_rel(
        t.a2,
        3.0 * q * q / 12.0,
        crate::prec::EXACT_F64_REL,
        "a2 = 3 Q^2",
    );
    crate::testutil::assert_rel(
        t.a0,
        2.0 * 2f64.ln() / std::f64::consts::PI * 1e-4,
        crate::prec::EXACT_F64_REL,
        "a0",
    );
    crate::testutil::assert_rel(t.a3, 9e-4 / 3.0, crate::prec::EXACT_F64_REL, "a3 = K^2 / 3");
    crate::testutil::assert_rel(t.a4, 0.02, crate::prec::EXACT_F64_REL, "a4 = R^2 / 2");
    // At tau = 1 h every term is its coefficient.
    crate::testutil::assert_rel(
        t.avar(3600.0),
        t.a0 + t.a1 + t.a2 + t.a3 + t.a4,
        crate::prec::EXACT_F64_REL,
        "avar(1 h)",
    );
    crate::testutil::assert_rel(
        p.deg_per_h_per_count(),
        q * 3600.0,
        crate::prec::EXACT_F64_REL,
        "count rate",
    );
}

#[test]
fn same_seed_same_output_and_components_have_own_streams() {
    let p = GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 0.003,
        },
        bias_instability_deg_per_h: 0.002,
        rrw_deg_per_h_per_sqrt_h: 0.001,
        bias_deg_per_h: 10.0,
        resolution: 16,
        seed: 7,
        ..base(10_000)
    };
    let a: Vec<Sample> = Simulator::new(&p).unwrap().collect();
    let b: Vec<Sample> = Simulator::new(&p).unwrap().collect();
    assert_eq!(a, b);
    let c: Vec<Sample> = Simulator::new(&GyroParams {
        seed: 8,
        ..p.clone()
    })
    .unwrap()
    .collect();
    assert_ne!(a, c);
    // Dropping the bias and the flicker leaves the white and RRW realisations as they
    // were: the ideal rates differ by exactly the dropped parts.
    let q = GyroParams {
        bias_instability_deg_per_h: 0.0,
        bias_deg_per_h: 0.0,
        ..p.clone()
    };
    let f = GyroParams {
        white: WhiteRate::default(),
        rrw_deg_per_h_per_sqrt_h: 0.0,
        bias_deg_per_h: 0.0,
        ..p.clone()
    };
    let wq: Vec<Sample> = Simulator::new(&q).unwrap().collect();
    let wf: Vec<Sample> = Simulator::new(&f).unwrap().collect();
    for ((x, y), z) in a.iter().zip(&wq).zip(&wf) {
        let d = x.ideal_rate_deg_per_h - y.ideal_rate_deg_per_h - z.ideal_rate_deg_per_h;
        assert!((d - 10.0).abs() < crate::prec::TWO_ROUTES_ABS, "{d}");
    }
}

#[test]
fn block_fill_and_iterator_agree() {
    let p = GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 0.01,
        },
        bias_instability_deg_per_h: 0.01,
        seed: 3,
        ..base(3 * BLOCK as u64 + 17)
    };
    let all: Vec<i64> = Simulator::new(&p).unwrap().counts().collect();
    assert_eq!(all.len(), 3 * BLOCK + 17);
    let mut sim = Simulator::new(&p).unwrap();
    let mut buf = vec![0i64; 1000];
    let mut got = Vec::new();
    // Mix the three access paths.
    got.push(sim.next().unwrap().counts);
    loop {
        let k = sim.fill_counts(&mut buf);
        got.extend_from_slice(&buf[..k]);
        if k < buf.len() {
            break;
        }
        if let Some(b) = sim.next_block() {
            assert_eq!(b.first_index as usize, got.len());
            got.extend_from_slice(b.counts);
        }
    }
    assert_eq!(sim.remaining(), 0);
    assert_eq!(got, all);
}

#[test]
fn memory_does_not_grow_with_n() {
    let mk = |n: u64| {
        Simulator::new(&GyroParams {
            white: WhiteRate::Arw {
                arw_deg_per_sqrt_h: 0.01,
            },
            bias_instability_deg_per_h: 0.01,
            rrw_deg_per_h_per_sqrt_h: 0.01,
            ..base(n)
        })
        .unwrap()
    };
    let small = mk(1000);
    let huge = mk(u64::MAX / 2);
    assert_eq!(small.state_bytes(), huge.state_bytes());
    assert!(small.state_bytes() < 80 * 1024, "{}", small.state_bytes());
    assert!(huge.flicker_poles() <= flicker::MAX_POLES);
    assert_eq!(mk(1_000_000_000).flicker_poles(), 22);
    // A huge run starts at once and streams: take a million samples of a 4.6e18 run.
    let mut h = huge;
    let mut buf = vec![0i64; 1 << 16];
    for _ in 0..16 {
        assert_eq!(h.fill_counts(&mut buf), buf.len());
    }
    assert_eq!(h.remaining(), u64::MAX / 2 - (1 << 20));
}

#[test]
fn counts_convert_with_k_times_resolution() {
    let p = GyroParams {
        bias_deg_per_h: 15.041,
        resolution: 4,
        tau0_s: 0.01,
        ..base(360_000)
    };
    assert_eq!(p.counts_per_rad(), 4.0 * 1.38e5);
    let sim = Simulator::new(&p).unwrap();
    assert_eq!(sim.counts_per_rad(), 5.52e5);
    let total: i64 = sim.counts().sum();
    // One hour of Earth rate: 15.041 deg = 0.26251 rad = 144907 counts (±1).
    let expect = 15.041f64.to_radians() * 5.52e5;
    assert!((total as f64 - expect).abs() <= 1.0, "{total} vs {expect}");
    let rates: Vec<f64> = Simulator::new(&p).unwrap().rates_deg_per_h().collect();
    let mean = rates.iter().sum::<f64>() / rates.len() as f64;
    assert!((mean - 15.041).abs() < 1e-4, "{mean}");
}

#[test]
fn bad_parameters_name_their_flag() {
    let flag = |p: GyroParams| match Simulator::new(&p) {
        Err(Error::InvalidParameter { param, .. }) => param,
        other => panic!("{other:?}"),
    };
    let b = base(100);
    assert_eq!(
        flag(GyroParams {
            white: WhiteRate::Arw {
                arw_deg_per_sqrt_h: -1.0
            },
            ..b.clone()
        }),
        Param::Arw
    );
    assert_eq!(
        flag(GyroParams {
            white: WhiteRate::Split {
                b0_1e8_deg2_per_h: -1.0,
                b1_1e8_deg2_per_h_v: 1.0,
                intensity_v: 1.0
            },
            ..b.clone()
        }),
        Param::B0
    );
    assert_eq!(
        flag(GyroParams {
            white: WhiteRate::Split {
                b0_1e8_deg2_per_h: 1.0,
                b1_1e8_deg2_per_h_v: f64::NAN,
                intensity_v: 1.0
            },
            ..b.clone()
        }),
        Param::B1
    );
    assert_eq!(
        flag(GyroParams {
            white: WhiteRate::Split {
                b0_1e8_deg2_per_h: 1.0,
                b1_1e8_deg2_per_h_v: 1.0,
                intensity_v: 0.0
            },
            ..b.clone()
        }),
        Param::Intensities
    );
    let cases: Vec<(GyroParams, Param)> = vec![
        (
            GyroParams {
                bias_instability_deg_per_h: -0.1,
                ..b.clone()
            },
            Param::BiasInstability,
        ),
        (
            GyroParams {
                rrw_deg_per_h_per_sqrt_h: f64::INFINITY,
                ..b.clone()
            },
            Param::Rrw,
        ),
        (
            GyroParams {
                ramp_deg_per_h2: f64::NAN,
                ..b.clone()
            },
            Param::Ramp,
        ),
        (
            GyroParams {
                bias_deg_per_h: f64::NEG_INFINITY,
                ..b.clone()
            },
            Param::Bias,
        ),
        (
            GyroParams {
                scale_factor_pulses_per_rad: 0.0,
                ..b.clone()
            },
            Param::ScaleFactor,
        ),
        (
            GyroParams {
                resolution: 0,
                ..b.clone()
            },
            Param::Resolution,
        ),
        (
            GyroParams {
                tau0_s: -1.0,
                ..b.clone()
            },
            Param::Tau0,
        ),
        (
            GyroParams {
                n_samples: 0,
                ..b.clone()
            },
            Param::Samples,
        ),
        (
            GyroParams {
                bias_deg_per_h: 1e15,
                ..b.clone()
            },
            Param::Bias,
        ),
        (
            GyroParams {
                white: WhiteRate::Arw {
                    arw_deg_per_sqrt_h: 1e12,
                },
                ..b.clone()
            },
            Param::Arw,
        ),
    ];
    for (p, name) in cases {
        assert_eq!(flag(p), name);
    }
    assert!(matches!(
        "bogus".parse::<OutputKind>(),
        Err(Error::InvalidParameter { param, .. }) if param == Param::SimOutputKind
    ));
    assert_eq!("rate".parse::<OutputKind>().unwrap(), OutputKind::Rate);
}

/// The heavy version of the flicker check: 2^20 samples, 32 seeds, the whole band.
/// `cargo test -p gyronoise --release sim::tests::flicker_plateau_heavy -- --ignored --nocapture`
#[test]
#[ignore]
fn flicker_plateau_heavy() {
    let n = 1 << 20;
    let p = GyroParams {
        bias_instability_deg_per_h: 1.0,
        ..base(n)
    };
    let ms: Vec<usize> = octaves(n as usize / 4).collect();
    let seeds: Vec<u64> = (100..132).collect();
    let est = mean_oavar(&p, OutputKind::IdealRate, &seeds, &ms);
    let plateau = p.model_truth().a0;
    eprintln!("m, tau/tau0, OAVAR/plateau, pole-sum theory/plateau, 1-sigma");
    for (&m, e) in ms.iter().zip(&est) {
        let th = flicker::flicker_avar_of_poles(1.0, 1.0, n, m as f64) / plateau;
        let sd = (2.0 / (seeds.len() as f64 * edf_flicker_fm(n as usize, m))).sqrt();
        eprintln!("{m:8} {:.4} {th:.4} {sd:.4}", e / plateau);
    }
    check_curve(
        "flicker (heavy)",
        &p,
        &ms,
        &est,
        |_| plateau,
        edf_flicker_fm,
        seeds.len(),
        FLICKER_SYSTEMATIC_REL,
    );
}

/// The heavy version of the white, RRW and counting checks at 2^22 samples.
/// `cargo test -p gyronoise --release sim::tests::components_heavy -- --ignored --nocapture`
#[test]
#[ignore]
fn components_heavy() {
    let n = 1 << 22;
    let seeds: Vec<u64> = (200..208).collect();
    let ms: Vec<usize> = octaves(n as usize / 8).collect();
    let mut p = base(n);
    p.white = WhiteRate::Arw {
        arw_deg_per_sqrt_h: p.count_deg() * 60.0 * 2.0,
    };
    let t = p.model_truth();
    let est = mean_oavar(&p, OutputKind::Counts, &seeds, &ms);
    let r = check_curve(
        "white + counting (heavy)",
        &p,
        &ms,
        &est,
        |tau| t.avar(tau),
        edf_white_fm,
        seeds.len(),
        0.0,
    );
    eprintln!("white + counting: {r:.4?}");
    let p = GyroParams {
        rrw_deg_per_h_per_sqrt_h: 1.0,
        ..base(n)
    };
    let a3 = p.model_truth().a3;
    let est = mean_oavar(&p, OutputKind::IdealRate, &seeds, &ms);
    let r = check_curve(
        "rrw (heavy)",
        &p,
        &ms,
        &est,
        |tau| a3 * tau / 3600.0,
        edf_rw_fm,
        seeds.len(),
        0.0,
    );
    eprintln!("rrw: {r:.4?}");
}
