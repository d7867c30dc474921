//! Curves too dense to hold: computed, annotated and handed over a chunk of points at a
//! time.
//!
//! The `all` grid has one point per averaging factor, `N/2` of them for the overlapping
//! Allan variance: at `N = 1e7` the points alone take ten times the angle array, and
//! their rendered table more. [`compute_streamed`] gives the points of
//! [`compute`](crate::compute) followed by
//! [`annotate_with`](crate::confidence::annotate_with) (and, when asked,
//! [`apply_bias_correction`](crate::variance::apply_bias_correction)) to a sink in
//! chunks, by increasing tau, holding one chunk at a time; the estimator's all-at-once
//! sums work band of factors by band of factors, in memory bounded by a fraction of the
//! series (`variance::allm`). The points are those of the one-shot path bit for bit,
//! whatever the chunk length (tested).

use crate::confidence::{AnnotateOptions, Annotator, EdfKind};
use crate::error::Error;
use crate::series::Series;
use crate::tau::TauGrid;
use crate::variance::{correct_points, for_each_chunk, Curve, CurvePoint, Estimator};

/// Points per chunk when [`StreamOptions::chunk_points`] is 0: a few hundred kilobytes.
pub const DEFAULT_CHUNK_POINTS: usize = 4096;

/// What [`compute_streamed`] does to each chunk before handing it over.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StreamOptions {
    /// Fill every point's noise type, edf and confidence interval, as
    /// [`annotate_with`](crate::confidence::annotate_with) with this family and these
    /// options does; `None` leaves them empty.
    pub annotate: Option<(EdfKind, AnnotateOptions)>,
    /// Divide by SP 1065's bias factor where the noise type is known, as
    /// [`apply_bias_correction`](crate::variance::apply_bias_correction) does (after the
    /// annotation, which it needs).
    pub bias_correction: bool,
    /// The most points handed over at once (0: [`DEFAULT_CHUNK_POINTS`]).
    pub chunk_points: usize,
}

/// What [`compute_streamed`] computed, besides the points.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamSummary {
    /// The curve's estimator, tau0, number of samples and unit, without its points.
    pub curve: Curve,
    /// Points handed over.
    pub n_points: usize,
    /// Points the bias correction changed.
    pub n_corrected: usize,
}

/// The points of `estimator` on `series` over `grid`, as
/// [`compute`](crate::compute) and then `options` give them, handed to `sink` in
/// consecutive chunks of at most [`StreamOptions::chunk_points`] points by increasing
/// tau. Nothing but the current chunk (and the estimator's bounded scratch) is held.
///
/// Every check (the grid, gaps, the confidence level, a series with gaps that would need
/// noise identification) is made before the first chunk, so a sink that writes output
/// writes nothing for a run that fails; after that only the sink's own errors stop it.
///
/// # Errors
/// Those of [`compute`](crate::compute) and
/// [`annotate_with`](crate::confidence::annotate_with), and whatever `sink` returns.
///
/// # Examples
/// ```
/// use gyronoise::stream::{compute_streamed, StreamOptions};
/// use gyronoise::{compute, Estimator, Series, SeriesUnit, TauGrid};
/// let y: Vec<f64> = (0..5000u64).map(|k| ((k * 7919) % 1000) as f64 / 1000.0).collect();
/// let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
/// let mut points = Vec::new();
/// let opts = StreamOptions { chunk_points: 100, ..StreamOptions::default() };
/// let summary = compute_streamed(&s, Estimator::Oavar, &TauGrid::All, &opts, |chunk| {
///     assert!(chunk.len() <= 100);
///     points.extend_from_slice(chunk);
///     Ok::<(), gyronoise::Error>(())
/// })?;
/// assert_eq!(summary.n_points, 2500);
/// assert_eq!(points, compute(&s, Estimator::Oavar, &TauGrid::All)?.points);
/// # Ok::<(), gyronoise::Error>(())
/// ```
pub fn compute_streamed<E: From<Error>>(
    series: &Series,
    estimator: Estimator,
    grid: &TauGrid,
    options: &StreamOptions,
    mut sink: impl FnMut(&[CurvePoint]) -> Result<(), E>,
) -> Result<StreamSummary, E> {
    let mut annotator = match &options.annotate {
        Some((kind, o)) => Some(Annotator::new(series, *kind, o)?),
        None => None,
    };
    let chunk = match options.chunk_points {
        0 => DEFAULT_CHUNK_POINTS,
        c => c,
    };
    let n = series.n_samples();
    let (mut n_points, mut n_corrected) = (0, 0);
    let curve = for_each_chunk(series, estimator, grid, chunk, &mut |points| {
        if let Some(a) = annotator.as_mut() {
            a.annotate(points)?;
        }
        if options.bias_correction {
            n_corrected += correct_points(estimator, n, points);
        }
        n_points += points.len();
        sink(points)
    })?;
    Ok(StreamSummary {
        curve,
        n_points,
        n_corrected,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::confidence::{annotate_with, NoiseInput};
    use crate::testutil::{cumsum, white};
    use crate::units::SeriesUnit;
    use crate::variance::{apply_bias_correction, compute, ALL_ESTIMATORS};

    fn one_shot(
        s: &Series,
        e: Estimator,
        grid: &TauGrid,
        o: &StreamOptions,
    ) -> crate::Result<Vec<CurvePoint>> {
        let mut c = compute(s, e, grid)?;
        if let Some((kind, a)) = &o.annotate {
            annotate_with(&mut c, s, *kind, a)?;
        }
        if o.bias_correction {
            apply_bias_correction(&mut c);
        }
        Ok(c.points)
    }

    fn streamed(
        s: &Series,
        e: Estimator,
        grid: &TauGrid,
        o: &StreamOptions,
    ) -> crate::Result<Vec<CurvePoint>> {
        let mut points = Vec::new();
        let summary = compute_streamed(s, e, grid, o, |c| {
            assert!(!c.is_empty() && c.len() <= o.chunk_points.max(1));
            points.extend_from_slice(c);
            Ok::<(), Error>(())
        })?;
        assert_eq!(summary.n_points, points.len());
        assert!(summary.curve.points.is_empty());
        Ok(points)
    }

    fn same_bits(a: &[CurvePoint], b: &[CurvePoint]) -> bool {
        let bits = |v: Option<f64>| v.map(f64::to_bits);
        a.len() == b.len()
            && a.iter().zip(b).all(|(p, q)| {
                p.m == q.m
                    && p.n_terms == q.n_terms
                    && p.alpha == q.alpha
                    && p.tau_s.to_bits() == q.tau_s.to_bits()
                    && p.variance.to_bits() == q.variance.to_bits()
                    && p.deviation.to_bits() == q.deviation.to_bits()
                    && bits(p.edf) == bits(q.edf)
                    && bits(p.ci_low) == bits(q.ci_low)
                    && bits(p.ci_high) == bits(q.ci_high)
            })
    }

    /// The streamed points are the one-shot points bit for bit: every estimator on the
    /// `all` and octave grids, annotated and bias-corrected, chunks of 1 point to more
    /// than the curve, on white FM, random walk FM and white PM. OAVAR, MDEV, TDEV and
    /// OHDEV on records long enough for their all-at-once sums (checked), the others on
    /// short ones (their taus are summed one by one either way).
    #[test]
    fn streamed_points_are_the_one_shot_points() {
        let runs = |n: usize| {
            let w = white(n, 4);
            let mut wpm = vec![0.0];
            wpm.extend_from_slice(&w);
            [
                Series::from_rate(&w, 0.5, SeriesUnit::DegPerHour).unwrap(),
                Series::from_rate(&cumsum(&w), 0.5, SeriesUnit::DegPerHour).unwrap(),
                Series::from_phase(wpm, 0.5, SeriesUnit::None).unwrap(),
            ]
        };
        let (long, short) = (runs(6001), runs(501));
        let dense = [
            Estimator::Oavar,
            Estimator::Mdev,
            Estimator::Tdev,
            Estimator::Ohdev,
        ];
        for e in ALL_ESTIMATORS {
            let series = if dense.contains(&e) { &long } else { &short };
            if dense.contains(&e) {
                let x = long[0].phase();
                assert!(
                    matches!(
                        crate::variance::tests_plan(e, x),
                        crate::variance::PlanKind::Dense
                    ),
                    "{e:?} takes its all-at-once sums"
                );
            }
            for s in series {
                for grid in [TauGrid::All, TauGrid::Octave] {
                    let annotate = e.edf_kind().map(|k| {
                        (
                            k,
                            AnnotateOptions {
                                confidence: 0.9,
                                alpha: None,
                                input: NoiseInput::Phase,
                            },
                        )
                    });
                    for chunk_points in [1usize, 37, 100_000] {
                        let o = StreamOptions {
                            annotate,
                            bias_correction: true,
                            chunk_points,
                        };
                        let want = one_shot(s, e, &grid, &o).unwrap();
                        let got = streamed(s, e, &grid, &o).unwrap();
                        assert!(
                            same_bits(&got, &want),
                            "{e:?} {grid:?} chunks of {chunk_points}"
                        );
                        if grid == TauGrid::Octave {
                            break;
                        }
                    }
                }
            }
        }
    }

    /// A dense white PM grid needs the batched R(n) step in many chunks; the types are
    /// the one-shot types.
    #[test]
    fn streamed_noise_types_cross_chunks() {
        let mut x = vec![0.0];
        x.extend_from_slice(&white(20_000, 8));
        let s = Series::from_phase(x, 1.0, SeriesUnit::None).unwrap();
        let o = StreamOptions {
            annotate: Some((
                Estimator::Oavar.edf_kind().unwrap(),
                AnnotateOptions::default(),
            )),
            bias_correction: false,
            chunk_points: 700,
        };
        let want = one_shot(&s, Estimator::Oavar, &TauGrid::All, &o).unwrap();
        let got = streamed(&s, Estimator::Oavar, &TauGrid::All, &o).unwrap();
        assert!(same_bits(&got, &want));
        assert!(got.iter().filter(|p| p.alpha == Some(2)).count() > 5000);
    }

    /// Every check is made before the first chunk: nothing reaches the sink.
    #[test]
    fn errors_come_before_any_chunk() {
        let mut y = white(200, 1);
        y[10] = f64::NAN;
        let gaps = Series::from_rate(&y, 1.0, SeriesUnit::None).unwrap();
        let ok = Series::from_rate(&white(200, 1), 1.0, SeriesUnit::None).unwrap();
        let kind = Estimator::Oavar.edf_kind().unwrap();
        let auto = AnnotateOptions::default();
        let bad_level = AnnotateOptions {
            confidence: 1.5,
            ..auto
        };
        type Case<'a> = (
            &'a Series,
            Estimator,
            TauGrid,
            Option<(EdfKind, AnnotateOptions)>,
        );
        let cases: [Case; 4] = [
            (&gaps, Estimator::Oavar, TauGrid::All, Some((kind, auto))),
            (&gaps, Estimator::Mdev, TauGrid::All, None),
            (&ok, Estimator::Oavar, TauGrid::All, Some((kind, bad_level))),
            (&ok, Estimator::Oavar, TauGrid::List(vec![500.0]), None),
        ];
        for (s, e, grid, annotate) in cases {
            let o = StreamOptions {
                annotate,
                ..StreamOptions::default()
            };
            let r = compute_streamed(s, e, &grid, &o, |_| -> Result<(), Error> {
                panic!("a chunk before the error")
            });
            assert!(r.is_err());
        }
    }
}
