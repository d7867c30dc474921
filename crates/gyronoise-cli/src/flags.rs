//! How the command line spells the library's parameters ([`Param`]): the one place that
//! maps them to flags, so that the library's errors speak of what a parameter is and the
//! CLI's speak of the flag the user typed.

use gyronoise::{Error, Param};

/// The flag of `p` (`--tau0`), or for a parameter that is no flag (a sweep table's
/// column, a manifest key) its neutral name.
pub fn flag(p: Param) -> &'static str {
    use Param::*;
    match p {
        AccelUnit => "--accel-unit",
        Alpha => "--alpha",
        Arw => "--arw",
        B0 => "--b0",
        B1 => "--b1",
        BootstrapReplicates => "--bootstrap-replicates",
        Bandwidth => "--bandwidth",
        Bias => "--bias",
        BiasInstability => "--bias-instability",
        Campaign => "--campaign",
        Column => "--column",
        Columns => "--columns",
        TimeColumn => "--time-column",
        TimeUnit => "--time-unit",
        RateHz => "--rate-hz",
        Confidence => "--confidence",
        CrossingAcceleration => "--crossing-acceleration",
        Currents => "--currents",
        DecimalComma => "--decimal-comma",
        Decimation => "--decimation",
        DitherAmplitude => "--dither-amplitude",
        DitherFrequency => "--dither-frequency",
        Estimator => "--estimator",
        Format => "--format",
        Frequency => "--frequency",
        Input => "--input",
        Intensities => "--intensities",
        LockInThreshold => "--lock-in-threshold",
        Loss => "--loss",
        Lsb => "--lsb",
        Markov => "--markov",
        Modes => "--modes",
        MovingAverage => "--moving-average",
        Outliers => "--outliers",
        Output => "--output",
        OutputUnit => "--output-unit",
        PathLength => "--path-length",
        Plot => "--plot",
        Power => "--power",
        QFactor => "--q-factor",
        Quantization => "--quantization",
        Ramp => "--ramp",
        Range => "--range",
        Resolution => "--resolution",
        Rrw => "--rrw",
        Samples => "--samples",
        ScaleFactor => "--scale-factor",
        Sensor => "--sensor",
        SimOutput => "--out",
        SimOutputKind => "--output",
        Sine => "--sine",
        Spikes => "--spikes",
        Tau0 => "--tau0",
        TauMax => "--tau-max",
        TauMin => "--tau-min",
        Taus => "--taus",
        Terms => "--terms",
        Uncertainty => "--uncertainty",
        Unit => "--unit",
        Weighting => "--weighting",
        other => other.name(),
    }
}

/// The CLI's spelling of the parameters the library's messages mention: flags, and a
/// setting as the flag and its value (`--outliers remove`).
pub(crate) struct Flags;

impl gyronoise::error::Spelling for Flags {
    fn param(&self, p: Param) -> String {
        flag(p).to_string()
    }
    fn setting(&self, p: Param, value: &str) -> String {
        format!("{} {value}", flag(p))
    }
}

/// A library message (an error's, a warning's) with the parameters it mentions spelled
/// as flags: `` `tau_min_s` `` becomes `--tau-min`, `` `range = full` `` `--range full`.
pub fn respell(text: &str) -> String {
    gyronoise::error::respell(text, &Flags)
}

/// The library error behind `cause`, when it is one (also inside the IMU crate's error).
fn core_error<'a>(cause: &'a (dyn std::error::Error + 'static)) -> Option<&'a Error> {
    if let Some(e) = cause.downcast_ref::<Error>() {
        return Some(e);
    }
    match cause.downcast_ref::<gyronoise_imu::ImuError>() {
        Some(gyronoise_imu::ImuError::Core(e)) => Some(e),
        _ => None,
    }
}

/// `text` (a message built from `cause` and what wraps it) with the library's words for
/// an invalid parameter, `invalid tau0_s = -1: ...`, in the CLI's: `invalid --tau0 = -1: ...`.
pub fn with_flags(text: String, cause: &(dyn std::error::Error + 'static)) -> String {
    match core_error(cause) {
        Some(e @ Error::InvalidParameter { param, .. }) if flag(*param) != param.name() => {
            let library = e.to_string();
            let cli = library.replacen(
                &format!("invalid {} = ", param.name()),
                &format!("invalid {} = ", flag(*param)),
                1,
            );
            text.replace(&library, &cli)
        }
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_parameters_name_the_flag() {
        let e = Error::invalid(Param::Tau0, -1, "the sample interval must be positive");
        assert_eq!(
            e.to_string(),
            "invalid tau0_s = -1: the sample interval must be positive"
        );
        let wrapped = format!("run 1: {e}");
        assert_eq!(
            with_flags(wrapped, &e),
            "run 1: invalid --tau0 = -1: the sample interval must be positive"
        );
        assert_eq!(flag(Param::SimOutputKind), "--output");
        assert_eq!(flag(Param::Intensity), "intensity");
        assert_eq!(flag(Param::Named("--size")), "--size");
    }

    #[test]
    fn mentions_become_flags() {
        let text = format!(
            "{} sets the start, {} keeps every point; `other` stays",
            Param::TauMin.mention(),
            Param::Range.mention_setting("full")
        );
        assert_eq!(
            respell(&text),
            "--tau-min sets the start, --range full keeps every point; `other` stays"
        );
    }
}
