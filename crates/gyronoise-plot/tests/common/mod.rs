//! Realistic, deterministic figure inputs shared by the tests and the `figures` example.
//!
//! The gyro is gyro 1 of the RLG paper (docs/conventions.md §5, §5): tau0 = 1 s, one pulse is
//! 4.15e-4 deg, a1 about 20e-8 deg^2/h. Curves are the model of eq. (1) with a fixed,
//! tau-dependent wobble and chi-squared-like asymmetric confidence bars, so the figures
//! look like measured data and never change between runs.

#![allow(dead_code)]

use gyronoise_plot::{AllanFigure, CampaignData, CurveData, ModelOverlay, PlotPoint, SweepFigure};

/// One pulse of the paper's gyro, deg.
pub const PULSE_DEG: f64 = 4.15e-4;
/// Samples per run: N = 2^17 (> 2^15 as in the paper).
pub const N_SAMPLES: f64 = 131072.0;

/// a2 = 3 Q^2 with Q = q / sqrt(12) (docs/conventions.md §5), deg^2.
pub fn a2_quantization() -> f64 {
    let q = PULSE_DEG / 12f64.sqrt();
    3.0 * q * q
}

/// Model coefficients of a gyro-1 run with white-noise coefficient `a1` (deg^2/h):
/// bias instability B = 5e-4 deg/h, rate random walk K = 3e-4 deg/h/sqrt(h).
pub fn rlg_coefficients(a1: f64) -> [Option<f64>; 5] {
    let b = 5e-4;
    let k = 3e-4;
    [
        Some(2.0 * std::f64::consts::LN_2 / std::f64::consts::PI * b * b),
        Some(a1),
        Some(a2_quantization()),
        Some(k * k / 3.0),
        None,
    ]
}

/// sigma(tau) of eq. (1), deg/h, tau in s.
pub fn model_dev(a: &[Option<f64>; 5], tau_s: f64) -> f64 {
    let t = tau_s / 3600.0;
    let p = [0, -1, -2, 1, 2];
    let v: f64 = a
        .iter()
        .zip(p)
        .map(|(c, p)| c.map_or(0.0, |c| c * t.powi(p)))
        .sum();
    v.sqrt()
}

/// A curve at taus 1, 2, 4, ..., 16384 s following the model, wobbled by `phase`.
pub fn rlg_curve(label: &str, a: &[Option<f64>; 5], phase: f64) -> CurveData {
    let points = (0..=14)
        .map(|k| {
            let tau_s = f64::from(1u32 << k);
            // Relative 1-sigma error of an Allan deviation with about N/m - 1 terms.
            let rel = 1.0 / (2.0 * (N_SAMPLES / tau_s - 1.0)).sqrt();
            let wobble = 1.0
                + 0.8 * rel * (2.3 * f64::from(k) + phase).sin()
                + 0.01 * (1.1 * f64::from(k) + phase).cos();
            let deviation = model_dev(a, tau_s) * wobble;
            PlotPoint {
                tau_s,
                deviation,
                ci_low: Some(deviation * (1.0 - 0.85 * rel)),
                ci_high: Some(deviation * (1.0 + 1.25 * rel)),
            }
        })
        .collect();
    CurveData {
        label: label.to_string(),
        points,
    }
}

/// One gyro-1 run at a1 = 20e-8 deg^2/h with its model fitted over 1..4096 s.
pub fn allan_single() -> AllanFigure {
    let a = rlg_coefficients(20e-8);
    AllanFigure {
        title: Some("Gyro 1, run at I = 0.8 mA".into()),
        rate_unit: "deg/h".into(),
        curves: vec![rlg_curve("gyro 1, I = 0.8 mA", &a, 0.0)],
        model: Some(ModelOverlay {
            a,
            fit_range_s: (1.0, 4096.0),
            unresolved: [false; 5],
            adequacy: None,
            ..Default::default()
        }),
    }
}

/// docs/conventions.md §6 table: (campaign, [(I mA, P V, a1 1e-8 deg^2/h)]).
/// One run: (current I in mA, intensity P in V, a1 in 1e-8 deg^2/h).
pub type Run = (f64, f64, f64);

pub const CAMPAIGNS: [(&str, &[Run]); 3] = [
    (
        "experiment 1 (2008-04)",
        &[
            (0.35, 0.2189, 31.5114),
            (0.5, 0.3601, 24.5193),
            (0.6, 0.4426, 22.4913),
            (0.8, 0.5717, 20.6525),
            (1.0, 0.6808, 19.9773),
        ],
    ),
    (
        "experiment 2 (2009-02)",
        &[
            (0.4, 0.382, 27.3822),
            (0.6, 0.620, 21.6113),
            (0.8, 0.795, 20.2446),
            (1.0, 0.930, 18.8018),
        ],
    ),
    (
        "experiment 3 (2010-02)",
        &[
            (0.45, 2.0876, 25.5197),
            (0.5, 2.3823, 24.5253),
            (0.6, 2.9688, 21.9221),
            (0.7, 3.4496, 20.9050),
            (0.8, 3.8629, 20.4602),
            (0.9, 4.2324, 19.9389),
        ],
    ),
];

/// The five runs of experiment 1 overlaid (a sweep), no model.
pub fn allan_sweep() -> AllanFigure {
    let curves = CAMPAIGNS[0]
        .1
        .iter()
        .enumerate()
        .map(|(i, &(current, p, a1))| {
            let a = rlg_coefficients(a1 * 1e-8);
            rlg_curve(&format!("I = {current} mA, P = {p} V"), &a, 0.7 * i as f64)
        })
        .collect();
    AllanFigure {
        title: Some("Gyro 1, experiment 1: current sweep".into()),
        rate_unit: "deg/h".into(),
        curves,
        model: None,
    }
}

/// Ordinary least squares of y = b0 + b1 x.
pub fn ols(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let b1 = sxy / sxx;
    (my - b1 * mx, b1)
}

/// The docs/conventions.md §6 sweep, fitted by OLS (b0 = 14.13, 13.07, 14.15).
pub fn sweep_spec() -> SweepFigure {
    let campaigns = CAMPAIGNS
        .iter()
        .map(|(name, runs)| {
            let points: Vec<(f64, f64)> = runs.iter().map(|&(_, p, a1)| (1.0 / p, a1)).collect();
            let (b0, b1) = ols(&points);
            CampaignData {
                name: (*name).to_string(),
                points,
                b0,
                b1,
            }
        })
        .collect();
    SweepFigure {
        title: Some("Gyro 1: a1 = b0 + b1/P".into()),
        campaigns,
    }
}
