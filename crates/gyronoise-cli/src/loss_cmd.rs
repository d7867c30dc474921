//! `gyronoise theory loss`: eq. 9 turned around (docs/theory-loss.md). Arguments, their
//! checks (named by this command's own flags) and the printers.

use crate::args_shared::OutputArgs;
use crate::output::{emit, style};
use crate::render::{csv, json_string, Style, JSON_SCHEMA_VERSION};
use anyhow::Result;
use clap::Args;
use gyronoise::theory::frequency_from_wavelength_nm;
use gyronoise::theory::loss::{loss_from_b1, reach_target, LossCavity, LossEstimate, TargetReach};
use gyronoise::{Error, Param};
use serde_json::json;

/// `gyronoise theory loss`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples (the paper's gyro 1):\n  gyronoise theory loss --b1 1.313 --k4 1.38e5 --length-m 0.26 --wavelength-nm 632.5\n  gyronoise theory loss --target-arw 2.56e-4 --power-w 0.2 --k4 1.38e5 --length-m 0.26 --wavelength-nm 632.5"
)]
pub struct LossArgs {
    /// The sweep's quantum coefficient b1 of a1 = b0 + b1/P with P in watts per mode,
    /// in 1e-8 deg^2/h W: gives the round-trip loss Gamma.
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "target_arw"
    )]
    pub b1: Option<f64>,
    /// Standard error of b1 (same unit): gives Gamma's interval (`low`, `high`).
    #[arg(long, allow_negative_numbers = true, requires = "b1")]
    pub b1_stderr: Option<f64>,
    /// Confidence level of Gamma's interval (normal, b1 +- z se).
    #[arg(long, default_value_t = 0.95, allow_negative_numbers = true)]
    pub confidence: f64,
    /// Scale factor K4 (K for --modes 2), pulses per radian.
    #[arg(long, allow_negative_numbers = true)]
    pub k4: f64,
    /// Round-trip optical path length L, m.
    #[arg(long, allow_negative_numbers = true)]
    pub length_m: f64,
    /// Laser vacuum wavelength, nm (632.8 for He-Ne).
    #[arg(long, allow_negative_numbers = true)]
    pub wavelength_nm: f64,
    /// Number of modes: 4 (eq. 8) or 2 (eq. 6).
    #[arg(long, default_value_t = 4)]
    pub modes: u32,
    /// The reverse: a target ARW N, deg/sqrt(h). With --power-w: the loss at which the
    /// quantum part alone is N; with --b1: the intensity at which it is N (and with --b0,
    /// the intensity at which b0 + b1/P is N).
    #[arg(long, allow_negative_numbers = true)]
    pub target_arw: Option<f64>,
    /// Power per mode P0, W (with --target-arw).
    #[arg(long, allow_negative_numbers = true, requires = "target_arw")]
    pub power_w: Option<f64>,
    /// The sweep's non-quantum part b0, 1e-8 deg^2/h (with --target-arw and --b1).
    #[arg(long, allow_negative_numbers = true, requires_all = ["target_arw", "b1"])]
    pub b0: Option<f64>,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
}

fn positive(flag: &'static str, v: f64, what: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(Param::Named(flag), v, &format!("{what} must be positive")).into())
    }
}

/// Checks the flags (by their names here), then the library's loss and target.
pub fn run(a: &LossArgs) -> Result<()> {
    positive("--k4", a.k4, "the scale factor")?;
    positive("--length-m", a.length_m, "the path length")?;
    positive("--wavelength-nm", a.wavelength_nm, "the wavelength")?;
    if let Some(b1) = a.b1 {
        positive("--b1", b1, "b1")?;
    }
    if let Some(n) = a.target_arw {
        positive("--target-arw", n, "the target ARW")?;
    }
    if let Some(p) = a.power_w {
        positive("--power-w", p, "the power per mode")?;
    }
    if let Some(se) = a.b1_stderr {
        if !(se.is_finite() && se >= 0.0) {
            return Err(Error::invalid(
                Param::Named("--b1-stderr"),
                se,
                "the standard error must be finite and >= 0",
            )
            .into());
        }
    }
    if a.target_arw.is_some() && a.power_w.is_none() && a.b1.is_none() {
        return Err(Error::invalid(
            Param::Named("--target-arw"),
            a.target_arw.unwrap_or_default(),
            "needs --power-w (the loss that reaches it) or --b1 (the intensity)",
        )
        .into());
    }
    let cavity = LossCavity {
        modes: a.modes,
        scale_factor_per_rad: a.k4,
        path_length_m: a.length_m,
        frequency_hz: frequency_from_wavelength_nm(a.wavelength_nm),
    };
    let loss = match a.b1 {
        Some(b1) => Some(loss_from_b1(&cavity, b1, a.b1_stderr, a.confidence)?),
        None => None,
    };
    let target = match a.target_arw {
        Some(n) => Some(reach_target(&cavity, n, a.power_w, a.b1, a.b0)?),
        None => None,
    };
    emit(
        &a.out,
        &render(a, &cavity, loss.as_ref(), target.as_ref(), style(&a.out)),
    )
}

fn render(
    a: &LossArgs,
    c: &LossCavity,
    loss: Option<&LossEstimate>,
    target: Option<&TargetReach>,
    style: Style,
) -> String {
    let inputs = json!({"b1_1e8_deg2_per_h_w": a.b1, "b1_stderr": a.b1_stderr,
        "k4_per_rad": a.k4, "length_m": a.length_m, "wavelength_nm": a.wavelength_nm,
        "frequency_hz": c.frequency_hz, "modes": a.modes, "target_arw_deg_per_sqrt_h": a.target_arw,
        "power_w": a.power_w, "b0_1e8_deg2_per_h": a.b0});
    match style {
        Style::Json => json_string(&json!({
            "schema_version": JSON_SCHEMA_VERSION,
            "model": if a.modes == 2 { "round-trip loss from b1, two-mode gyro (eq. 6)" }
                     else { "round-trip loss from b1, four-mode gyro (eqs. 8, 9)" },
            "gamma": loss.map(|l| json!({"value": l.gamma, "low": l.low, "high": l.high,
                                         "confidence": l.confidence})),
            "q_factor": loss.map(|l| l.q_factor),
            "target": target.map(|t| json!({
                "target_arw_deg_per_sqrt_h": t.target_arw_deg_per_sqrt_h,
                "loss_for_target": t.loss_for_target,
                "intensity_quantum_only": t.intensity_quantum_only,
                "intensity_with_b0": t.intensity_with_b0})),
            "inputs": inputs,
            "units": {"gamma": "fraction per round trip", "q_factor": "1",
                      "intensity_quantum_only": "the unit of P in b1 (W for b1 in 1e-8 deg^2/h W)",
                      "intensity_with_b0": "the unit of P in b1"},
        })),
        Style::Csv => {
            let f = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.6e}"));
            csv(
                &[
                    "gamma",
                    "gamma_low",
                    "gamma_high",
                    "confidence",
                    "q_factor",
                    "target_arw_deg_per_sqrt_h",
                    "loss_for_target",
                    "intensity_quantum_only",
                    "intensity_with_b0",
                ],
                &[vec![
                    f(loss.map(|l| l.gamma)),
                    f(loss.and_then(|l| l.low)),
                    f(loss.and_then(|l| l.high)),
                    loss.map_or(String::new(), |l| l.confidence.to_string()),
                    f(loss.map(|l| l.q_factor)),
                    f(a.target_arw),
                    f(target.and_then(|t| t.loss_for_target)),
                    f(target.and_then(|t| t.intensity_quantum_only)),
                    f(target.and_then(|t| t.intensity_with_b0)),
                ]],
            )
        }
        Style::Table => {
            let mut s = String::new();
            if let Some(l) = loss {
                s.push_str("# round-trip loss from b1 (eq. 9 turned around)\n");
                s.push_str(&format!("Gamma = {:.4e}", l.gamma));
                if let (Some(lo), Some(hi)) = (l.low, l.high) {
                    s.push_str(&format!(
                        "  [{lo:.4e}, {hi:.4e}] at {} %",
                        l.confidence * 100.0
                    ));
                }
                s.push_str(&format!("\nQ     = {:.4e}\n", l.q_factor));
            }
            if let Some(t) = target {
                s.push_str(&format!(
                    "# to reach ARW N = {:.4e} deg/sqrt(h)\n",
                    t.target_arw_deg_per_sqrt_h
                ));
                if a.power_w.is_some() {
                    match t.loss_for_target {
                        Some(g) => s.push_str(&format!(
                            "loss for N at P0 = {} W (quantum part alone): Gamma = {g:.4e}\n",
                            a.power_w.unwrap_or_default()
                        )),
                        None => s.push_str("no loss below 1 reaches N at this power\n"),
                    }
                }
                if let Some(p) = t.intensity_quantum_only {
                    s.push_str(&format!(
                        "intensity for N, non-quantum part removed: P = {p:.4e}\n"
                    ));
                }
                if a.b0.is_some() {
                    match t.intensity_with_b0 {
                        Some(p) => s.push_str(&format!("intensity for N with b0: P = {p:.4e}\n")),
                        None => s.push_str("b0 alone is at or above N: no intensity reaches it\n"),
                    }
                }
            }
            s
        }
    }
}
