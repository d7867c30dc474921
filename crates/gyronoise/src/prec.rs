//! Every numerical tolerance of the library, in one place, with the reason for its value
//! (after statrs' `prec` module).

/// How far an explicit tau may be from a whole multiple of tau0 (relative), to absorb the
/// decimal rounding of a typed tau such as `0.3` with tau0 = `0.1`.
pub const TAU_MULTIPLE_REL: f64 = 1e-6;

/// Relative tolerance for comparing a fast estimator with its naive reference: both sum
/// the same squared differences in a different order, so they agree to a few hundred ulps.
pub const FAST_VS_NAIVE_REL: f64 = 1e-9;

/// Relative tolerance for published reference values (Stable32, NIST SP 1065 tables):
/// they are printed with 5 significant digits.
pub const PUBLISHED_REL: f64 = 1e-4;

/// Relative tolerance for Stable32's confidence bounds (printed to 4–5 digits).
pub const PUBLISHED_CI_REL: f64 = 1e-3;

/// Relative tolerance on the bounds for the rows where Stable32's total-family edf is
/// known to differ from SP 1065's published formulas (documented in
/// `tests/confidence.rs` and `confidence`): modified/time total for m >= 10 (Stable32
/// uses an edf about 1.2–1.4 times SP 1065 the MTOTVAR table) and the flicker-PM total variance
/// at T/tau < 4. The largest such difference in the reference tables is 6.5 % on an
/// upper bound (MTOT, m = 200 of 1000 points, edf about 5); this bound only guards
/// against regressions in those rows and is not used anywhere else.
pub const STABLE32_TOTAL_EDF_DIFF_REL: f64 = 7e-2;
/// Relative accuracy of SP 1065's fitted bias formulas (Thêo1's `a + b/tau^c`): an
/// empirical three-parameter fit quoted to two or three digits; against the exact white-PM
/// ratio it is off by 1.4 % at m = 20 and 2.7 % at m = 400, so 3 %.
pub const BIAS_FIT_REL: f64 = 3e-2;

/// Relative slack when a tau computed one way (`m tau0`) is compared with a bound computed
/// another (a given smallest tau, a fit's range, `1024 tau0`): the two differ by rounding
/// only, a few ulps, while distinct averaging factors m differ by at least 1/m, so 1e-9
/// separates rounding from a real difference for any m below 1e9.
pub const TAU_MATCH_REL: f64 = 1e-9;

/// Singular values below this fraction of the largest are dropped in the least-squares
/// solve of the fit: the design is column-normalised, so this is a relative condition
/// limit, a few thousand ulps above f64's rounding of the normal equations' columns.
pub const LSQ_RCOND: f64 = 1e-12;

/// Ridge added to the diagonal of the correlation matrix of the Allan points in the GLS
/// fit: numerical safety against round-off in nearly collinear neighbours (the diagonal
/// is 1, so this is a relative change of the matrix at the 1e-10 level).
pub const GLS_RIDGE: f64 = 1e-10;

/// Floor of a point's working variance in the GLS fit, as a fraction of its edf-based
/// variance at the measured value, so that no point's weight becomes unbounded.
pub const GLS_FLOOR: f64 = 1e-6;

/// The FFT form of the total family is kept only when its rounding bound is below this
/// fraction of the result (otherwise the other domain is tried, then the direct kernel):
/// ten digits, far beyond the statistical accuracy of any variance estimate, and tighter
/// than the agreement the tests ask of fast and naive forms ([`FAST_VS_NAIVE_REL`]).
pub const TOTAL_FAST_MAX_REL: f64 = 1e-10;

/// Thêo1's lag-sum form is kept only when its rounding bound is below this fraction of
/// the result (otherwise the direct sum is used); as [`TOTAL_FAST_MAX_REL`].
pub const THEO_LAGSUM_MAX_REL: f64 = 1e-10;

/// Relative margin around the R(n) noise-identification boundary (NIST SP 1065)
/// inside which the batched evaluation leaves the verdict to the direct one: on top of
/// the batched sums' own rounding bounds, so a verdict is taken from them only when no
/// rounding of either evaluation could flip it.
pub const RN_MANY_MARGIN: f64 = 1e-6;

/// Differences of the rates smaller than this fraction of their typical size are
/// rounding, not readout steps: rates rebuilt from an integrated angle (every input is
/// held as one) differ by about 1e-16 of their size where the readout gave equal values.
pub const STEP_ROUNDING_REL: f64 = 1e-9;

/// The chi-squared quantile's safeguarded Newton iteration (on the log of the quantile)
/// stops when a step or the bracket is below this fraction of the iterate: about five
/// ulps, where further steps only move rounding.
pub const QUANTILE_STEP_REL: f64 = 1e-15;

/// Relative tolerance for a re-evaluation of a statrs function against statrs itself
/// (the chi-squared quantile and density in `confidence`): both evaluate the same
/// incomplete gamma function (the same bits, tested) and differ only by where an
/// iteration stops or by the order of a density's products and logarithms.
pub const VS_STATRS_REL: f64 = 1e-12;

/// [`VS_STATRS_REL`] at edf >= 1e6, where the incomplete gamma function itself is
/// accurate to about 1e-10, so that both quantiles are about 1e-12 from the exact one
/// and from each other a little more.
pub const VS_STATRS_HUGE_EDF_REL: f64 = 1e-11;

/// Relative tolerance for reference values computed with mpmath and quoted with 10
/// significant digits (rounding below 5e-10 relative), with a margin.
pub const MPMATH_QUOTED_REL: f64 = 1e-8;

// Tolerances of the unit tests' comparisons. They are defined whatever the build (a
// constant costs nothing) so that the doc comments stay beside the library's own.

/// Relative tolerance for a value against the same closed form written out in the test (a
/// model's coefficients from its parameters, a ratio of two evaluations of one formula, a
/// short exact sum of tens to hundreds of terms): a few f64 operations on each side, so
/// they agree to a few ulps; 1e-12 leaves three orders of magnitude for libm's
/// transcendental functions, while a wrong constant or exponent shows at 1e-3 or more.
/// On a value of order one (a level in counts, a bias factor) it is applied absolutely.
pub const EXACT_F64_REL: f64 = 1e-12;

/// Relative tolerance for a unit's conversion factor against the same factor written out
/// in the test: one or two f64 operations each side, so a few ulps; 1e-14 is about 50.
pub const UNIT_FACTOR_REL: f64 = 1e-14;

/// Relative tolerance (absolute below 1) for an IEEE coefficient converted to the
/// library's and back: a multiplication and a division by the same factor, at most a few
/// ulps (each 1.1e-16 relative), so 1e-15.
pub const IEEE_ROUND_TRIP_REL: f64 = 1e-15;

/// Relative tolerance for a value written as f32 and read back: f32 keeps 24 bits, so it
/// rounds to 2^-24, about 6e-8 relative.
pub const F32_ROUND_TRIP_REL: f64 = 1e-7;

/// Relative tolerance for a closed form (Greenhall's edf sums, his white-PM edf against
/// the naive edf of the difference filter, an expected Allan variance from an
/// autocovariance) against the direct sum it replaces, evaluated over many terms
/// whose signs alternate: the sum's cancellation can cost a few digits on top of its
/// length, so as loose as [`FAST_VS_NAIVE_REL`], while a wrong term shows at 1e-3 or more.
pub const CLOSED_FORM_VS_SUM_REL: f64 = 1e-9;

/// Relative tolerance for a closed or batched form (the pair-count closed form of the
/// covariance, OAVAR's all-factors evaluation) against a direct sum of 1e3 to 1e5 terms of
/// one sign: no cancellation, the direct sum's rounding grows with its length to about
/// 1e-11 relative, so 1e-10, a tenth of [`FAST_VS_NAIVE_REL`].
pub const LONG_SUM_REL: f64 = 1e-10;

/// Relative tolerance for the kernel sum of an Allan variance against its two-means
/// double-sum definition over at most 14 × 14 terms of a geometric autocovariance: the
/// double sum's rounding is a few tens of ulps, so 1e-13 (absolute below 1).
pub const KERNEL_VS_DOUBLE_SUM_REL: f64 = 1e-13;

/// Tolerance for an FFT correlation against its direct sums, relative to the sum of the
/// squares of the input (plus one) rather than to each lag's value: the FFT's rounding is
/// that scale times a few ulps times log2 of the length, far below 1e-12 for the lengths of
/// the test (at most 300 points), while the direct sums of a small lag may cancel to zero.
pub const FFT_CORRELATION_SCALE_REL: f64 = 1e-12;

/// Relative tolerance for the total family's fast reflected-window sum against its direct
/// kernel on the short series of the test (at most 101 points): its rounding there is far
/// below [`TOTAL_FAST_MAX_REL`], the bound the estimator accepts; 1e-11 checks a tenth of it.
pub const TOTAL_FAST_VS_DIRECT_REL: f64 = 1e-11;

/// Relative tolerance for a flicker-PM basic sum against mpmath values printed to full f64
/// precision (17 digits): only the f64 evaluation's own rounding, a few hundred ulps over
/// its terms.
pub const MPMATH_FULL_REL: f64 = 1e-13;

/// Where a Gauss–Markov Allan variance switches from its closed form to its small-x series
/// (x = tau/T near 1e-3), the relative agreement asked of the two: the closed form cancels
/// O(1) terms down to a result of order x, losing about 1e-16 / x^2 = 1e-10 relative, and
/// the series stops at x^3 (next term about x^4 relative); 1e-6 bounds both with margin.
pub const GM_SERIES_MEETS_CLOSED_REL: f64 = 1e-6;

/// Absolute bound on an Allan, total or Thêo1 variance of a series without noise (a
/// constant rate, or a linear drift for the Hadamard total): zero in exact arithmetic;
/// the phases of these tests (rates up to 5, at most 300 samples) carry rounding near
/// 1e-13, whose squared differences are about 1e-26, while any noise in them is order one.
pub const ZERO_VARIANCE_ABS: f64 = 1e-20;

/// Absolute tolerance on a rate of a [`Series`](crate::Series), which holds every input as
/// an integrated angle and gives rates back by differencing it: the angle grows to n times
/// the rate, so a rebuilt rate carries about n × |rate| × 1e-16 of rounding, below 1e-9
/// for the records of the tests (rates to 1e5, n to 1e3, or small rates to 1e4 samples).
pub const RATE_FROM_ANGLE_ABS: f64 = 1e-9;

/// Absolute tolerance for one quantity of order 1 to 100 computed by two routes of a few
/// operations each (a t quantile of two fits of the same runs, a truth value written by
/// the simulator, a rate rebuilt from its components): they agree to about 1e-14, so 1e-9
/// only separates rounding from a real difference.
pub const TWO_ROUTES_ABS: f64 = 1e-9;

/// Absolute tolerance on the intercept and slope (of order 10) of the reweighted sweep fit
/// against ordinary least squares when all weights are equal: the same four-point normal
/// equations solved after one reweighting, so they agree to rounding (about 1e-14).
pub const EQUAL_WEIGHTS_FIT_ABS: f64 = 1e-10;

/// Relative tolerance for the coefficients of a fit to an exact model curve: the
/// least-squares solve's rounding is amplified by the design's conditioning (18 octaves
/// of tau, coefficients from 1e-9 to 1e-7) and the GLS fit carries [`GLS_RIDGE`]; set
/// loosely at 1e-6, well below any statistical error the fit reports.
pub const EXACT_CURVE_FIT_REL: f64 = 1e-6;

/// Absolute tolerance for values of order 4e-4 (an ARW in deg/sqrt(h), a count in deg)
/// quoted in a test with five significant digits: one unit in the last quoted digit.
pub const QUOTED_E4_ABS: f64 = 1e-8;

/// Absolute tolerance for the peak of a sinusoid's Allan variance (0.5252 Omega_0^2, the
/// deviation 0.7246 Omega_0, quoted to four digits) located on a grid of tau steps of
/// about 0.3 % of the peak's tau: ten units of the last quoted digit. The grid misses the
/// flat maximum by far less, so this is loose on purpose: it checks the peak's factor
/// (a wrong factor of the formula is off by tens of percent), not its fourth digit.
pub const SINE_PEAK_ABS: f64 = 1e-3;

/// Absolute tolerance on the flicker (bias-instability) coefficient a0 = (2 ln 2 / pi) B^2
/// of B = 0.01 deg/h, about 4.4e-5 deg^2/h^2, against that formula (IEEE Std 952 Table
/// C.1): 1e-18 is about 2e-14 relative, a hundred ulps of a few f64 operations.
pub const BIAS_INSTABILITY_A0_ABS: f64 = 1e-18;
