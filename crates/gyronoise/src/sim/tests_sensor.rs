//! The sensor-like components and output stages checked against their analytic Allan
//! curves ([`super::analytic`]), as `sim::tests` checks the eq. 1 components: the
//! seed-averaged overlapping Allan variance at every octave within `Z_BOUND` standard
//! deviations of a chi-squared estimate (SP 1065 edf), fixed seeds.

use super::analytic::{lsb_avar, markov_avar, sine_avar, spikes_avar, WhiteChain};
use super::tests::{base, check_curve, edf_rw_fm, edf_white_fm, octaves};
use super::*;
use crate::variance::oavar;

fn rates(p: &GyroParams, s: &SensorStages) -> Vec<f64> {
    Simulator::with_stages(p, s)
        .unwrap()
        .ideal_rates_deg_per_h()
        .collect()
}

fn oavar_of_rates(r: &[f64], tau0_s: f64, m: usize) -> f64 {
    let mut b = PhaseBuilder::new(tau0_s, r.len());
    for &x in r {
        b.push_rate(x);
    }
    let s = b.finish(SeriesUnit::DegPerHour).unwrap();
    oavar(s.phase(), tau0_s, m).unwrap().0
}

fn mean_oavar(p: &GyroParams, s: &SensorStages, seeds: &[u64], ms: &[usize]) -> Vec<f64> {
    let mut acc = vec![0.0; ms.len()];
    for &seed in seeds {
        let r = rates(&GyroParams { seed, ..p.clone() }, s);
        for (a, &m) in acc.iter_mut().zip(ms) {
            *a += oavar_of_rates(&r, p.tau0_s, m);
        }
    }
    acc.iter().map(|a| a / seeds.len() as f64).collect()
}

/// 100 Hz output, N = 0.3 deg/sqrt(h) (180 deg/h per sample, a MEMS part's level).
fn mems(n: u64) -> GyroParams {
    GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 0.3,
        },
        tau0_s: 0.01,
        ..base(n)
    }
}

/// Checks white noise through `stages`' filters against [`WhiteChain`].
#[track_caller]
fn check_white_chain(what: &str, stages: &SensorStages) {
    let n = 1 << 16;
    let p = mems(n);
    let ms: Vec<usize> = octaves(n as usize / 8).collect();
    let seeds = [1, 2, 3, 4];
    let est = mean_oavar(&p, stages, &seeds, &ms);
    let chain = WhiteChain {
        arw_deg_per_sqrt_h: 0.3,
        tau0_s: p.tau0_s,
        lowpass_tc_s: stages.lowpass_tc_s(),
        taps: stages.taps(),
        decimation: stages.decimation(),
    };
    let r = check_curve(
        what,
        &p,
        &ms,
        &est,
        |tau| chain.avar((tau / p.tau0_s).round() as u64),
        edf_white_fm,
        seeds.len(),
        0.0,
    );
    // The filter shapes the first octaves: at tau0 the curve is well below N^2 / tau.
    let white = 0.09 / (p.tau0_s / S_PER_H);
    assert!(chain.avar(1) < 0.9 * white, "{what}: the filter must show");
    assert!(r.iter().all(|x| x.is_finite()));
}

#[test]
fn lowpass_on_white_is_its_exact_discrete_curve() {
    // Bandwidth a quarter of the sample rate, as the MEMS records of issue 11.
    check_white_chain(
        "low-pass 25 Hz at 100 Hz",
        &SensorStages {
            lowpass_bandwidth_hz: Some(25.0),
            ..SensorStages::none()
        },
    );
    // A slower filter: T_c = 8 samples.
    check_white_chain(
        "low-pass 2 Hz at 100 Hz",
        &SensorStages {
            lowpass_bandwidth_hz: Some(1.0 / (2.0 * std::f64::consts::PI * 0.08)),
            ..SensorStages::none()
        },
    );
}

#[test]
fn moving_average_and_decimation_are_their_exact_curve() {
    // Internal 400 Hz: low-pass at 25 Hz, boxcar of the 4 internal samples.
    check_white_chain(
        "low-pass 25 Hz at 400 Hz, MA 4, decimation 4",
        &SensorStages {
            lowpass_bandwidth_hz: Some(25.0),
            decimation: 4,
            ..SensorStages::none()
        },
    );
    // Overlapping windows: 8 taps, every 4th internal sample.
    check_white_chain(
        "MA 8, decimation 4",
        &SensorStages {
            moving_average_taps: Some(8),
            decimation: 4,
            ..SensorStages::none()
        },
    );
    // A moving average without decimation.
    check_white_chain(
        "MA 3",
        &SensorStages {
            moving_average_taps: Some(3),
            ..SensorStages::none()
        },
    );
}

/// Decimation keeps the time axis: a ramp and a sinusoid of given phase averaged over
/// the `D` internal samples are the same as simulated at `tau0` (to rounding).
#[test]
fn decimation_keeps_the_time_axis() {
    let p = GyroParams {
        ramp_deg_per_h2: 3.0e4,
        bias_deg_per_h: 10.0,
        tau0_s: 0.01,
        ..base(5000)
    };
    let sine = SensorStages {
        sines: vec![SineComponent {
            amplitude_deg_per_h: 50.0,
            frequency_hz: 3.3,
            phase_deg: Some(40.0),
        }],
        ..SensorStages::none()
    };
    let plain = rates(&p, &sine);
    let dec = rates(
        &p,
        &SensorStages {
            decimation: 8,
            ..sine.clone()
        },
    );
    for (k, (a, b)) in plain.iter().zip(&dec).enumerate() {
        assert!(
            (a - b).abs() < 1e-9 * a.abs().max(1.0),
            "sample {k}: {a} {b}"
        );
    }
}

/// The LSB's rounding error alone (the same run with and without `--lsb`: the streams
/// are the same) is white with `q^2 / 12` per sample once the noise spans a step.
#[test]
fn lsb_error_is_white_q2_over_12() {
    let n = 1 << 16;
    let p = mems(n);
    let q = p.white_sigma_deg_per_h(); // one step per sigma
    let with = SensorStages {
        lsb_deg_per_h: Some(q),
        ..SensorStages::none()
    };
    let ms: Vec<usize> = octaves(n as usize / 8).collect();
    let seeds = [1u64, 2, 3, 4];
    let mut est = vec![0.0; ms.len()];
    for &seed in &seeds {
        let ps = GyroParams { seed, ..p.clone() };
        let a = rates(&ps, &with);
        let b = rates(&ps, &SensorStages::none());
        let err: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
        assert!(err.iter().all(|e| e.abs() <= 0.5 * q * (1.0 + 1e-12)));
        assert!(a.iter().all(|x| ((x / q).round() * q - x).abs() < 1e-9 * q));
        for (e, &m) in est.iter_mut().zip(&ms) {
            *e += oavar_of_rates(&err, p.tau0_s, m) / seeds.len() as f64;
        }
    }
    check_curve(
        "LSB",
        &p,
        &ms,
        &est,
        |tau| lsb_avar(q, p.tau0_s, tau),
        edf_white_fm,
        seeds.len(),
        0.0,
    );
    // And the total: white plus the rounding's white level.
    let tot = mean_oavar(&p, &with, &seeds, &ms);
    check_curve(
        "white + LSB",
        &p,
        &ms,
        &tot,
        |tau| 0.09 / (tau / S_PER_H) + lsb_avar(q, p.tau0_s, tau),
        edf_white_fm,
        seeds.len(),
        0.0,
    );
}

#[test]
fn markov_gives_the_annex_c_curve() {
    let n = 1 << 16;
    let tau0 = 0.01;
    let p = GyroParams {
        tau0_s: tau0,
        ..base(n)
    };
    let (qc, tc) = (200.0, 0.3); // T_c = 30 samples
    let st = SensorStages {
        markov: vec![MarkovComponent {
            qc_deg_per_h_per_sqrt_h: qc,
            tc_s: tc,
        }],
        ..SensorStages::none()
    };
    let ms: Vec<usize> = octaves(n as usize / 8).collect();
    let seeds = [1, 2, 3, 4, 5, 6, 7, 8];
    let est = mean_oavar(&p, &st, &seeds, &ms);
    check_curve(
        "Markov",
        &p,
        &ms,
        &est,
        |tau| markov_avar(qc, tc, tau),
        |n, m| edf_white_fm(n, m).min(edf_rw_fm(n, m)),
        seeds.len(),
        0.0,
    );
    // The first sample is already stationary: the variance of an interval mean,
    // sigma^2 2 (x - 1 + e^-x) / x^2 with x = tau0 / T_c.
    let sigma2 = st.markov[0].sigma_deg_per_h().powi(2);
    let x = tau0 / tc;
    let want = sigma2 * 2.0 * (x - 1.0 + (-x).exp()) / (x * x);
    let k = 2000;
    let mut first = 0.0;
    for seed in 0..k {
        let r = rates(
            &GyroParams {
                seed,
                tau0_s: tau0,
                ..base(1)
            },
            &st,
        );
        first += r[0] * r[0] / k as f64;
    }
    assert!((first / want - 1.0).abs() < 4.0 * (2.0 / k as f64).sqrt());
    // A slow process with a very short interval (the series of the innovations): the
    // rate random walk limit q_c^2 tau / 3.
    let slow = SensorStages {
        markov: vec![MarkovComponent {
            qc_deg_per_h_per_sqrt_h: 10.0,
            tc_s: 1e5,
        }],
        ..SensorStages::none()
    };
    let p = GyroParams {
        tau0_s: 1e-3,
        ..base(n)
    };
    let est = mean_oavar(&p, &slow, &seeds, &ms);
    check_curve(
        "slow Markov",
        &p,
        &ms,
        &est,
        |tau| markov_avar(10.0, 1e5, tau),
        edf_rw_fm,
        seeds.len(),
        0.0,
    );
}

#[test]
fn sine_gives_the_annex_c_curve() {
    let n = 1 << 14;
    let tau0 = 0.01;
    let p = GyroParams {
        tau0_s: tau0,
        ..base(n)
    };
    let (amp, f) = (30.0, 1.0 / (37.3 * tau0));
    let st = SensorStages {
        sines: vec![
            SineComponent {
                amplitude_deg_per_h: amp,
                frequency_hz: f,
                phase_deg: None,
            },
            SineComponent {
                amplitude_deg_per_h: 0.5 * amp,
                frequency_hz: 7.7 * f,
                phase_deg: Some(10.0),
            },
        ],
        ..SensorStages::none()
    };
    let ms: Vec<usize> = octaves(n as usize / 8).collect();
    let est = mean_oavar(&p, &st, &[1, 2, 3, 4], &ms);
    for (&m, &e) in ms.iter().zip(&est) {
        let tau = m as f64 * tau0;
        let t = sine_avar(amp, f, tau) + sine_avar(0.5 * amp, 7.7 * f, tau);
        // A deterministic signal: the record's finite number of periods (some 440)
        // leaves an error of order period / record of the peak value.
        assert!(
            (e - t).abs() <= 0.01 * amp * amp + 0.02 * t,
            "m = {m}: {e} vs {t}"
        );
    }
    // The random phase depends on the seed; a given phase does not.
    let one = |seed, phase_deg| {
        rates(
            &GyroParams { seed, ..base(10) },
            &SensorStages {
                sines: vec![SineComponent {
                    amplitude_deg_per_h: 1.0,
                    frequency_hz: 0.01,
                    phase_deg,
                }],
                ..SensorStages::none()
            },
        )[0]
    };
    assert_ne!(one(1, None), one(2, None));
    assert_eq!(one(1, Some(30.0)), one(2, Some(30.0)));
}

#[test]
fn spikes_are_white_with_p_s2_and_only_where_drawn() {
    let n = 1 << 16;
    let p = mems(n);
    let s = 5000.0;
    let prob = 0.01;
    let st = SensorStages {
        spikes: Some(Spikes {
            size_deg_per_h: s,
            probability: prob,
        }),
        ..SensorStages::none()
    };
    let ms: Vec<usize> = octaves(n as usize / 8).collect();
    let seeds = [1u64, 2, 3, 4];
    let mut est = vec![0.0; ms.len()];
    let (mut count, mut plus) = (0usize, 0usize);
    for &seed in &seeds {
        let ps = GyroParams { seed, ..p.clone() };
        let a = rates(&ps, &st);
        let b = rates(&ps, &SensorStages::none());
        let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
        for &x in &d {
            if x.abs() > 1e-6 {
                assert!((x.abs() - s).abs() < 1e-6, "{x}");
                count += 1;
                plus += (x > 0.0) as usize;
            }
        }
        for (e, &m) in est.iter_mut().zip(&ms) {
            *e += oavar_of_rates(&d, p.tau0_s, m) / seeds.len() as f64;
        }
    }
    let total = (n as usize * seeds.len()) as f64;
    let want = prob * total;
    assert!((count as f64 - want).abs() < 4.0 * want.sqrt(), "{count}");
    assert!((2.0 * plus as f64 - count as f64).abs() < 4.0 * (count as f64).sqrt());
    // Spikes are far from Gaussian: at short tau the estimate's edf is about twice the
    // number of spikes, not the white-noise edf.
    check_curve(
        "spikes",
        &p,
        &ms,
        &est,
        |tau| spikes_avar(s, prob, p.tau0_s, tau),
        |n, m| edf_white_fm(n, m).min(2.0 * prob * n as f64),
        seeds.len(),
        0.0,
    );
}

/// The whole chain in one run: streaming in blocks gives the same samples as one by
/// one, the state does not grow with the record, the same seed gives the same output.
#[test]
fn full_chain_streams_and_is_reproducible() {
    let st = SensorStages {
        markov: vec![MarkovComponent {
            qc_deg_per_h_per_sqrt_h: 50.0,
            tc_s: 2.0,
        }],
        sines: vec![SineComponent {
            amplitude_deg_per_h: 20.0,
            frequency_hz: 0.7,
            phase_deg: None,
        }],
        lowpass_bandwidth_hz: Some(25.0),
        moving_average_taps: Some(6),
        decimation: 4,
        lsb_deg_per_h: Some(20.0),
        spikes: Some(Spikes {
            size_deg_per_h: 2000.0,
            probability: 1e-3,
        }),
    };
    let p = GyroParams {
        bias_instability_deg_per_h: 5.0,
        rrw_deg_per_h_per_sqrt_h: 10.0,
        ..mems(3 * BLOCK as u64 + 17)
    };
    let a: Vec<Sample> = Simulator::with_stages(&p, &st).unwrap().collect();
    let mut sim = Simulator::with_stages(&p, &st).unwrap();
    let mut b = Vec::new();
    while let Some(blk) = sim.next_block() {
        b.extend_from_slice(blk.ideal_rate_deg_per_h);
    }
    assert_eq!(a.len(), b.len());
    assert!(a.iter().zip(&b).all(|(x, y)| x.ideal_rate_deg_per_h == *y));
    let small = Simulator::with_stages(&mems(10), &st)
        .unwrap()
        .state_bytes();
    let big = Simulator::with_stages(&mems(1 << 40), &st)
        .unwrap()
        .state_bytes();
    assert_eq!(small, big);
    // Counts count the output rate: their rate is within a count per sample of it.
    let per = p.deg_per_h_per_count();
    let mut angle_err = 0.0;
    for s in &a {
        angle_err += s.counts as f64 - s.ideal_rate_deg_per_h / per;
        assert!(angle_err.abs() <= 1.0 + 1e-6);
    }
}

#[test]
fn bad_stage_values_name_their_flag() {
    let flag = |st: SensorStages| match Simulator::with_stages(&base(10), &st) {
        Err(Error::InvalidParameter { param, .. }) => param,
        other => panic!("{other:?}"),
    };
    let m = |q, t| SensorStages {
        markov: vec![MarkovComponent {
            qc_deg_per_h_per_sqrt_h: q,
            tc_s: t,
        }],
        ..SensorStages::none()
    };
    assert_eq!(flag(m(-1.0, 1.0)), Param::Markov);
    assert_eq!(flag(m(1.0, 0.0)), Param::Markov);
    let sine = |a, f, ph| SensorStages {
        sines: vec![SineComponent {
            amplitude_deg_per_h: a,
            frequency_hz: f,
            phase_deg: ph,
        }],
        ..SensorStages::none()
    };
    assert_eq!(flag(sine(f64::NAN, 1.0, None)), Param::Sine);
    assert_eq!(flag(sine(1.0, 0.0, None)), Param::Sine);
    assert_eq!(flag(sine(1.0, 1.0, Some(f64::INFINITY))), Param::Sine);
    for bw in [0.0, -1.0, f64::NAN, 1e-12] {
        let st = SensorStages {
            lowpass_bandwidth_hz: Some(bw),
            ..SensorStages::none()
        };
        assert_eq!(flag(st), Param::Bandwidth);
    }
    let st = SensorStages {
        moving_average_taps: Some(0),
        ..SensorStages::none()
    };
    assert_eq!(flag(st), Param::MovingAverage);
    for d in [0, MAX_TAPS_PLUS_ONE] {
        let st = SensorStages {
            decimation: d,
            ..SensorStages::none()
        };
        assert_eq!(flag(st), Param::Decimation);
    }
    for q in [0.0, -0.1, f64::INFINITY] {
        let st = SensorStages {
            lsb_deg_per_h: Some(q),
            ..SensorStages::none()
        };
        assert_eq!(flag(st), Param::Lsb);
    }
    for (s, pr) in [(-1.0, 0.1), (1.0, 1.5), (1.0, f64::NAN)] {
        let st = SensorStages {
            spikes: Some(Spikes {
                size_deg_per_h: s,
                probability: pr,
            }),
            ..SensorStages::none()
        };
        assert_eq!(flag(st), Param::Spikes);
    }
    let st = SensorStages {
        decimation: 1 << 20,
        ..SensorStages::none()
    };
    match Simulator::with_stages(&base(u64::MAX / 2), &st) {
        Err(Error::InvalidParameter { param, .. }) => assert_eq!(param, Param::Samples),
        other => panic!("{other:?}"),
    }
}

const MAX_TAPS_PLUS_ONE: u32 = sensor::MAX_TAPS + 1;
