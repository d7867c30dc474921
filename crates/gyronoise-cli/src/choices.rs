//! The values of the CLI's choice flags, as `clap::ValueEnum`s so that `--help` lists them
//! and clap refuses any other (exit 2, naming the flag and the value). Each maps onto the
//! library's enum with `From`; the library keeps its own `FromStr` (for manifests and the
//! Python binding) and knows nothing of clap. The test below checks that every name here
//! parses, in the library, to the value it maps to, so the two spellings cannot drift.

use clap::ValueEnum;
use gyronoise::model::{Quantization, RangeChoice, UncertaintyMethod, Weighting};
use gyronoise::outliers::OutlierPolicy;
use gyronoise::read::{Format, SampleKind};
use gyronoise::sim::OutputKind;
use gyronoise::Estimator;

/// A CLI choice enum and its `From` into the library's enum.
macro_rules! choice {
    ($(#[$m:meta])* $name:ident => $lib:ty {
        $($(#[$vm:meta])* $v:ident => $lv:expr),+ $(,)?
    }) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
        pub enum $name {
            $($(#[$vm])* $v),+
        }

        impl From<$name> for $lib {
            fn from(c: $name) -> Self {
                match c {
                    $($name::$v => $lv),+
                }
            }
        }
    };
}

choice! {
    /// `--format`.
    FormatArg => Format {
        /// Delimited text.
        #[value(name = "text")]
        Text => Format::Text,
        /// Little-endian IEEE 754 double, no header.
        #[value(name = "f64")]
        F64 => Format::F64,
        /// Little-endian IEEE 754 single, no header.
        #[value(name = "f32")]
        F32 => Format::F32,
        /// Little-endian 32-bit signed integer, no header.
        #[value(name = "i32")]
        I32 => Format::I32,
        /// Little-endian 64-bit signed integer, no header.
        #[value(name = "i64")]
        I64 => Format::I64,
    }
}

choice! {
    /// `--input`.
    InputArg => SampleKind {
        /// Pulse counts per sample interval (needs --scale-factor).
        Counts => SampleKind::Counts,
        /// Angular rate in --unit.
        Rate => SampleKind::Rate,
        /// Accumulated angle in --unit.
        Angle => SampleKind::Angle,
    }
}

choice! {
    /// `--estimator` (case does not matter; the variance and deviation names both work).
    EstimatorArg => Estimator {
        /// Overlapping Allan variance (accepts NaN samples as gaps).
        #[value(alias = "oadev")]
        Oavar => Estimator::Oavar,
        /// Non-overlapping Allan variance.
        #[value(alias = "adev")]
        Avar => Estimator::Avar,
        /// Classical variance of non-overlapping means.
        Classical => Estimator::Classical,
        /// Modified Allan deviation.
        #[value(aliases = ["mvar", "modadev", "modavar"])]
        Mdev => Estimator::Mdev,
        /// Time deviation.
        #[value(alias = "tvar")]
        Tdev => Estimator::Tdev,
        /// Hadamard deviation.
        #[value(alias = "hvar")]
        Hdev => Estimator::Hdev,
        /// Overlapping Hadamard deviation.
        #[value(alias = "ohvar")]
        Ohdev => Estimator::Ohdev,
        /// Total deviation.
        #[value(alias = "totvar")]
        Totdev => Estimator::Totdev,
        /// Modified total deviation.
        #[value(alias = "mtotvar")]
        Mtotdev => Estimator::Mtotdev,
        /// Time total deviation.
        #[value(alias = "ttotvar")]
        Ttotdev => Estimator::Ttotdev,
        /// Hadamard total deviation.
        #[value(alias = "htotvar")]
        Htotdev => Estimator::Htotdev,
        /// Thêo1 (tau = 0.75 m tau0).
        #[value(name = "theo1")]
        Theo1 => Estimator::Theo1,
        /// Maximum time interval error.
        Mtie => Estimator::Mtie,
        /// RMS time interval error.
        #[value(aliases = ["tie-rms", "tie_rms"])]
        Tierms => Estimator::Tierms,
    }
}

choice! {
    /// `--outliers`.
    OutliersArg => OutlierPolicy {
        /// Report them; a fit also fits the record without them and resolves no term they move beyond its error.
        Flag => OutlierPolicy::Flag,
        /// Replace them by the line between their neighbours, then analyse.
        Remove => OutlierPolicy::Remove,
        /// Report them, analyse the record as it is.
        Keep => OutlierPolicy::Keep,
    }
}

choice! {
    /// `--weighting`.
    WeightingArg => Weighting {
        /// Generalized least squares with the covariance of the overlapping Allan
        /// variance points.
        Gls => Weighting::Gls,
        /// Each point's own variance, the points taken as independent.
        Uncertainty => Weighting::Uncertainty,
        /// Ordinary least squares.
        None => Weighting::None,
    }
}

choice! {
    /// `--quantization`.
    QuantizationArg => Quantization {
        /// Held at the counting error q^2/4 of one count, the fit starting where that
        /// error is white (counts input).
        Counting => Quantization::Counting,
        /// Fitted like the other coefficients.
        Fit => Quantization::Fit,
    }
}

choice! {
    /// `--range`.
    RangeArg => RangeChoice {
        /// When the model is rejected over the whole range, the shortest-tau points a
        /// sensor filter or readout shapes are left out until it is adequate.
        Auto => RangeChoice::Auto,
        /// Every point of the range.
        Full => RangeChoice::Full,
    }
}

choice! {
    /// `--uncertainty`.
    UncertaintyArg => UncertaintyMethod {
        /// A seeded parametric bootstrap of the whole fit, calibrated; above
        /// --bootstrap-max-work the analytic errors.
        Bootstrap => UncertaintyMethod::Bootstrap,
        /// From the covariance of the Allan points at the fitted model, every term
        /// included: fast at any length.
        Analytic => UncertaintyMethod::Analytic,
        /// The fit's least-squares covariance: with --weighting gls only the white-noise
        /// covariance of the Allan points, with uncertainty the points taken as
        /// independent (it understates the error).
        Independent => UncertaintyMethod::Independent,
    }
}

choice! {
    /// `simulate --output`.
    SimOutputArg => OutputKind {
        /// Integer counts per sample.
        Counts => OutputKind::Counts,
        /// The rate of the counts, deg/h.
        Rate => OutputKind::Rate,
        /// The rate before counting, deg/h: the sensor's output rate when sensor stages
        /// are given.
        IdealRate => OutputKind::IdealRate,
    }
}

/// `imu --time-unit`: the unit of a CSV log's time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TimeUnitArg {
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
    /// Microseconds.
    #[value(alias = "µs")]
    Us,
    /// Nanoseconds.
    Ns,
}

impl TimeUnitArg {
    /// Seconds per unit.
    pub fn seconds(self) -> f64 {
        match self {
            TimeUnitArg::S => 1.0,
            TimeUnitArg::Ms => 1e-3,
            TimeUnitArg::Us => 1e-6,
            TimeUnitArg::Ns => 1e-9,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fmt::Debug;
    use std::str::FromStr;

    /// Every name and alias of `C` parses in the library to the value `C` maps to.
    fn agrees<C, L>()
    where
        C: ValueEnum + Copy + Debug + Into<L>,
        L: FromStr + PartialEq + Debug,
        <L as FromStr>::Err: Debug,
    {
        for c in C::value_variants() {
            let pv = c.to_possible_value().expect("no skipped variants");
            for name in pv.get_name_and_aliases() {
                assert_eq!(
                    name.parse::<L>().unwrap(),
                    Into::<L>::into(*c),
                    "{c:?} spelled {name}"
                );
            }
        }
    }

    #[test]
    fn names_agree_with_the_library() {
        agrees::<FormatArg, Format>();
        agrees::<InputArg, SampleKind>();
        agrees::<EstimatorArg, Estimator>();
        agrees::<OutliersArg, OutlierPolicy>();
        agrees::<WeightingArg, Weighting>();
        agrees::<QuantizationArg, Quantization>();
        agrees::<RangeArg, RangeChoice>();
        agrees::<UncertaintyArg, UncertaintyMethod>();
        agrees::<SimOutputArg, OutputKind>();
    }

    #[test]
    fn every_estimator_is_offered() {
        for e in gyronoise::variance::ALL_ESTIMATORS {
            assert!(
                EstimatorArg::value_variants()
                    .iter()
                    .any(|c| Estimator::from(*c) == e),
                "{e:?}"
            );
        }
    }
}
