//! `gyronoise theory loss`: eq. 9 turned around (docs/theory-loss.md). Arguments, their
//! checks (named by this command's own flags) and the printers.

use crate::args_shared::OutputArgs;
use crate::output::{emit, style};
use crate::render::{csv, json_string, Style};
use anyhow::Result;
use clap::Args;
use gyronoise::theory::loss::{answer, cavity, LossAnswer, LossRequest};
use gyronoise::{Error, Param};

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
    let answer = answer(&LossRequest {
        cavity: cavity(a.modes, a.k4, a.length_m, a.wavelength_nm),
        wavelength_nm: a.wavelength_nm,
        b1_1e8_deg2_per_h_w: a.b1,
        b1_stderr: a.b1_stderr,
        confidence: a.confidence,
        target_arw_deg_per_sqrt_h: a.target_arw,
        power_w: a.power_w,
        b0_1e8_deg2_per_h: a.b0,
    })?;
    emit(&a.out, &render(&answer, style(&a.out)))
}

fn render(answer: &LossAnswer, style: Style) -> String {
    let (loss, target, r) = (
        answer.loss.as_ref(),
        answer.target.as_ref(),
        &answer.request,
    );
    match style {
        Style::Json => json_string(&gyronoise::json::loss(answer)),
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
                    f(r.target_arw_deg_per_sqrt_h),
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
                if r.power_w.is_some() {
                    match t.loss_for_target {
                        Some(g) => s.push_str(&format!(
                            "loss for N at P0 = {} W (quantum part alone): Gamma = {g:.4e}\n",
                            r.power_w.unwrap_or_default()
                        )),
                        None => s.push_str("no loss below 1 reaches N at this power\n"),
                    }
                }
                if let Some(p) = t.intensity_quantum_only {
                    s.push_str(&format!(
                        "intensity for N, non-quantum part removed: P = {p:.4e}\n"
                    ));
                }
                if r.b0_1e8_deg2_per_h.is_some() {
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
