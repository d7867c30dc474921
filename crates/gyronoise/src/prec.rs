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
