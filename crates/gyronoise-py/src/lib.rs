//! Python bindings of gyronoise: the extension module `gyronoise._native`, wrapped by
//! the pure-Python package in `python/gyronoise` (which holds the public API, the
//! allantools-compatible functions and the result types).
//!
//! Every function here is a thin call into the library: arguments are parsed by the
//! library's own `FromStr` implementations (so a bad value gives the CLI's message), the
//! computation runs with the GIL released and inside `guarded`, which turns a library
//! error into `ValueError` / `OSError` and a panic into `RuntimeError`. Arrays come in as
//! read-only NumPy views (no copy for contiguous `float64`) and go out as new arrays.

use gyronoise::analysis::AnalysisRequest;
use gyronoise::confidence::{check_confidence, DEFAULT_CONFIDENCE};
use gyronoise::manifest::{analyze, sweep_runs, AnalysisOptions, Manifest};
use gyronoise::model::{FitOptions, Term, TermSet, Weighting};
use gyronoise::read::{Column, Format, InputKind, ReadOptions};
use gyronoise::sim::{GyroParams, OutputKind, Simulator, WhiteRate, K4_PULSES_PER_RAD};
use gyronoise::sweep::{fit_sweep, read_sweep_csv, SweepOptions, SweepRun};
use gyronoise::uncertainty::{
    BootstrapOptions, DEFAULT_MAX_WORK, DEFAULT_REPLICATES, DEFAULT_SEED,
};
use gyronoise::{Curve, Error, Estimator, Series, TauGrid};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{
    PyFileNotFoundError, PyOSError, PyPermissionError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::json;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// A library error as the Python exception a user expects: `OSError` (its
/// `FileNotFoundError` / `PermissionError` subclasses where they apply) for I/O, else
/// `ValueError` (bad input, too few samples, a fit the data do not allow). The message
/// is the library's, as the CLI prints it after `gyronoise: error:`.
fn to_py_err(e: Error) -> PyErr {
    let msg = match &e {
        Error::InvalidParameter {
            param,
            value,
            reason,
        } => format!("invalid {} = {value}: {reason}", keyword(*param)),
        e => e.to_string(),
    };
    let msg = respell(&msg);
    match &e {
        Error::Io { source, .. } => match source.kind() {
            std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
            std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(msg),
            _ => PyOSError::new_err(msg),
        },
        _ => PyValueError::new_err(msg),
    }
}

/// The keyword argument of this module that sets `p` (`tau0`, `arw`), or the library's
/// neutral name where the keyword is that name.
fn keyword(p: gyronoise::Param) -> &'static str {
    use gyronoise::Param::*;
    match p {
        Tau0 => "tau0",
        Samples => "n_samples",
        SimOutputKind => "output",
        Arw => "arw",
        B0 => "b0",
        B1 => "b1",
        Intensities => "intensity",
        Bias => "bias",
        BiasInstability => "bias_instability",
        Rrw => "rrw",
        Ramp => "ramp",
        TauMin => "tau_min",
        TauMax => "tau_max",
        p => p.name(),
    }
}

/// This module's spelling of the parameters the library's messages mention: keywords,
/// and a setting as a keyword argument (`outliers="remove"`).
struct Keywords;

impl gyronoise::error::Spelling for Keywords {
    fn param(&self, p: gyronoise::Param) -> String {
        keyword(p).to_string()
    }
    fn setting(&self, p: gyronoise::Param, value: &str) -> String {
        format!("{}=\"{value}\"", keyword(p))
    }
}

/// A library message with the parameters it mentions spelled as keywords.
fn respell(text: &str) -> String {
    gyronoise::error::respell(text, &Keywords)
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_string()
    }
}

/// Runs `f` with the GIL released, mapping its error with [`to_py_err`] and a panic
/// (also one on a rayon worker, which rayon re-raises here) to `RuntimeError`, so no
/// panic unwinds into the interpreter and `except Exception` catches everything.
fn guarded<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> gyronoise::Result<T> + Send,
{
    match py.detach(|| catch_unwind(AssertUnwindSafe(f))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_py_err(e)),
        Err(payload) => Err(PyRuntimeError::new_err(format!(
            "internal error in gyronoise (a bug, please report it): {}",
            panic_message(payload.as_ref())
        ))),
    }
}

/// A contiguous view of a NumPy array, or `ValueError` (the Python layer hands over
/// `numpy.ascontiguousarray(data, dtype=float)`, so this only fails when called directly).
fn slice<'a>(a: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a contiguous 1-D array")))
}

/// One run of samples: the library's `Series` (rate samples at interval tau0, stored as
/// the integrated angle) with the input kind it was read as.
#[pyclass(name = "Series", module = "gyronoise", frozen)]
struct PySeries {
    inner: Series,
    input: InputKind,
    source: String,
}

#[pymethods]
impl PySeries {
    /// Sampling interval tau0, s.
    #[getter]
    fn tau0(&self) -> f64 {
        self.inner.tau0_s()
    }
    /// Number of rate samples N (gaps included).
    #[getter]
    fn n_samples(&self) -> usize {
        self.inner.n_samples()
    }
    /// Number of missing (NaN) samples.
    #[getter]
    fn n_missing(&self) -> usize {
        self.inner.n_missing()
    }
    /// The rate unit of the series ("deg/h" or "1" for unitless data).
    #[getter]
    fn unit(&self) -> &'static str {
        self.inner.unit().rate_label()
    }
    /// Where the samples came from (a path, or "<array>").
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }
    /// The rate samples (a gap reads as 0), as a new array.
    fn rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.rates().collect::<Vec<f64>>().into_pyarray(py)
    }
    /// The integrated angle, N + 1 points (rate unit times s), as a new array.
    fn phase<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        // As given: the rate offset removed before integrating is added back.
        PyArray1::from_slice(py, &self.inner.phase_as_given())
    }
    /// The mean rate.
    fn mean_rate(&self) -> f64 {
        self.inner.mean_rate()
    }
    fn __len__(&self) -> usize {
        self.inner.n_samples()
    }
    fn __repr__(&self) -> String {
        format!(
            "Series(source={:?}, n_samples={}, tau0={} s, unit={:?}, n_missing={})",
            self.source,
            self.inner.n_samples(),
            self.inner.tau0_s(),
            self.inner.unit().rate_label(),
            self.inner.n_missing()
        )
    }
}

/// A series from samples in memory, converted as the reader converts a file's column.
#[pyfunction]
#[pyo3(signature = (data, tau0, input="rate", unit=None, scale_factor=None, allow_gaps=false))]
fn series_from_samples(
    py: Python<'_>,
    data: PyReadonlyArray1<'_, f64>,
    tau0: f64,
    input: &str,
    unit: Option<&str>,
    scale_factor: Option<f64>,
    allow_gaps: bool,
) -> PyResult<PySeries> {
    let x = slice(&data, "data")?;
    let (inner, kind) = guarded(py, || {
        let kind = InputKind::from_parts(input, unit, scale_factor)?;
        let opts = ReadOptions {
            format: Format::Text,
            input: kind,
            tau0_s: tau0,
            column: Column::default(),
            allow_gaps,
            decimal_comma: false,
        };
        Ok((gyronoise::read::series_from_samples(x, &opts)?, kind))
    })?;
    Ok(PySeries {
        inner,
        input: kind,
        source: "<array>".into(),
    })
}

/// Reads one run from a file, as `gyronoise allan FILE --format ... --input ...` does.
#[pyfunction]
#[pyo3(signature = (path, format="text", input="rate", unit=None, scale_factor=None, tau0=1.0, column="1", allow_gaps=false))]
#[allow(clippy::too_many_arguments)]
fn read(
    py: Python<'_>,
    path: PathBuf,
    format: &str,
    input: &str,
    unit: Option<&str>,
    scale_factor: Option<f64>,
    tau0: f64,
    column: &str,
    allow_gaps: bool,
) -> PyResult<PySeries> {
    let source = path.display().to_string();
    let (inner, kind) = guarded(py, || {
        let opts = ReadOptions {
            format: format.parse::<Format>()?,
            input: InputKind::from_parts(input, unit, scale_factor)?,
            tau0_s: tau0,
            column: column.parse::<Column>()?,
            allow_gaps,
            decimal_comma: false,
        };
        opts.validate()?;
        Ok((gyronoise::read::read_series(&path, &opts)?, opts.input))
    })?;
    Ok(PySeries {
        inner,
        input: kind,
        source,
    })
}

fn curve_dict<'py>(py: Python<'py>, c: &Curve) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: &dyn Fn(&gyronoise::CurvePoint) -> f64| -> Vec<f64> {
        c.points.iter().map(f).collect()
    };
    d.set_item("estimator", c.estimator.name())?;
    d.set_item("tau0_s", c.tau0_s)?;
    d.set_item("n_samples", c.n_samples)?;
    d.set_item("unit", c.unit.rate_label())?;
    d.set_item(
        "m",
        c.points
            .iter()
            .map(|p| p.m as u64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("tau", col(&|p| p.tau_s).into_pyarray(py))?;
    d.set_item("variance", col(&|p| p.variance).into_pyarray(py))?;
    d.set_item("dev", col(&|p| p.deviation).into_pyarray(py))?;
    d.set_item(
        "n",
        c.points
            .iter()
            .map(|p| p.n_terms as u64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("edf", col(&|p| p.edf.unwrap_or(f64::NAN)).into_pyarray(py))?;
    d.set_item(
        "alpha",
        col(&|p| p.alpha.map_or(f64::NAN, f64::from)).into_pyarray(py),
    )?;
    d.set_item(
        "ci_low",
        col(&|p| p.ci_low.unwrap_or(f64::NAN)).into_pyarray(py),
    )?;
    d.set_item(
        "ci_high",
        col(&|p| p.ci_high.unwrap_or(f64::NAN)).into_pyarray(py),
    )?;
    Ok(d)
}

/// The stability curve of one series, as `gyronoise allan` computes it.
#[pyfunction]
#[pyo3(signature = (series, estimator="oavar", taus="octave", confidence=DEFAULT_CONFIDENCE, bias_correction=false, outliers="flag"))]
fn allan<'py>(
    py: Python<'py>,
    series: &PySeries,
    estimator: &str,
    taus: &str,
    confidence: f64,
    bias_correction: bool,
    outliers: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let s = &series.inner;
    let curve = guarded(py, || {
        let estimator: Estimator = estimator.parse()?;
        let grid: TauGrid = taus.parse()?;
        check_confidence(confidence)?;
        use Estimator as E;
        if bias_correction
            && !matches!(
                estimator,
                E::Totdev | E::Mtotdev | E::Ttotdev | E::Htotdev | E::Theo1
            )
        {
            return Err(Error::invalid(
                "bias_correction",
                estimator.name(),
                "bias correction applies to totdev, mtotdev, ttotdev, htotdev and theo1",
            ));
        }
        let req = AnalysisRequest {
            confidence,
            bias_correction,
            outliers: outliers.parse()?,
            ..AnalysisRequest::curve(estimator, grid)
        };
        Ok(gyronoise::analysis::run(s.clone(), series.input, &req)?.curve)
    })?;
    let d = curve_dict(py, &curve)?;
    d.set_item("confidence", confidence)?;
    d.set_item("bias_corrected", bias_correction)?;
    Ok(d)
}

/// The estimator a noise-model fit accepts (the CLI's rule).
fn fit_estimator(name: &str) -> gyronoise::Result<Estimator> {
    let e: Estimator = name.parse()?;
    match e {
        Estimator::Oavar | Estimator::Avar | Estimator::Classical => Ok(e),
        _ => Err(Error::invalid(
            gyronoise::Param::Estimator,
            name,
            "the noise model (eq. 1) describes the Allan variance (oavar, avar) or the classical variance",
        )),
    }
}

/// The fit flags of the CLI, as keyword arguments.
struct FitArgs<'a> {
    weighting: &'a str,
    quantization: &'a str,
    nonneg: bool,
    terms: &'a str,
    tau_min: Option<f64>,
    tau_max: Option<f64>,
    uncertainty: &'a str,
    replicates: usize,
    seed: u64,
    max_work: u64,
}

impl FitArgs<'_> {
    fn options(&self) -> gyronoise::Result<FitOptions> {
        BootstrapOptions::check_replicates(self.replicates)?;
        Ok(FitOptions {
            weighting: self.weighting.parse::<Weighting>()?,
            nonneg: self.nonneg,
            terms: self.terms.parse::<TermSet>()?,
            tau_min_s: self.tau_min,
            tau_max_s: self.tau_max,
            uncertainty: self.uncertainty.parse()?,
            bootstrap: BootstrapOptions {
                replicates: self.replicates,
                seed: self.seed,
                max_work: self.max_work,
            },
            counting: None,
            quantization: self.quantization.parse()?,
            range: Default::default(),
            // Found in the record by the analysis (gyronoise::analysis::run).
            spectral_lines: None,
        })
    }
}

/// The noise-model fit of one series, as `gyronoise fit` computes it: (fit JSON, curve).
#[pyfunction]
#[pyo3(signature = (series, estimator="oavar", taus="octave", weighting="gls", quantization="counting", nonneg=true, terms="auto", tau_min=None, tau_max=None, uncertainty="bootstrap", bootstrap_replicates=DEFAULT_REPLICATES, bootstrap_seed=DEFAULT_SEED, bootstrap_max_work=DEFAULT_MAX_WORK, outliers="flag"))]
#[allow(clippy::too_many_arguments)]
fn fit<'py>(
    py: Python<'py>,
    series: &PySeries,
    estimator: &str,
    taus: &str,
    weighting: &str,
    quantization: &str,
    nonneg: bool,
    terms: &str,
    tau_min: Option<f64>,
    tau_max: Option<f64>,
    uncertainty: &str,
    bootstrap_replicates: usize,
    bootstrap_seed: u64,
    bootstrap_max_work: u64,
    outliers: &str,
) -> PyResult<(String, Bound<'py, PyDict>)> {
    let s = &series.inner;
    let input = series.input;
    let args = FitArgs {
        weighting,
        quantization,
        nonneg,
        terms,
        tau_min,
        tau_max,
        uncertainty,
        replicates: bootstrap_replicates,
        seed: bootstrap_seed,
        max_work: bootstrap_max_work,
    };
    let (json, curve) = guarded(py, || {
        let estimator = fit_estimator(estimator)?;
        let grid: TauGrid = taus.parse()?;
        // The analysis of `gyronoise fit` (gyronoise::analysis::run): screen, curve,
        // intervals, counting readout, fit, outlier verdict.
        let req = AnalysisRequest::fitted(estimator, grid, args.options()?, outliers.parse()?);
        let a = gyronoise::analysis::run(s.clone(), input, &req)?;
        let (curve, f) = match a.fit {
            Some(f) => (a.curve, f),
            None => {
                return Err(Error::Numerical(
                    "the analysis of a fit request returned no fit".into(),
                ))
            }
        };
        let json = serde_json::to_string(&json!({
            // The library's fit (coefficients as a list, the covariance, the typed
            // warnings) for `raw`, `predict` and the coefficient objects.
            "fit": f,
            // `gyronoise fit --json`'s document, built by the same function
            // (gyronoise::json::fit), its warnings spelled with this module's keywords.
            "document": gyronoise::json::fit(&f, &curve, &Keywords),
        }))
        .map_err(|e| Error::Numerical(format!("serialising the fit: {e}")))?;
        Ok((json, curve))
    })?;
    Ok((json, curve_dict(py, &curve)?))
}

/// The a1 = b0 + b1/P split of a sweep table (CSV) or manifest (TOML), as `gyronoise
/// sweep` computes it: JSON of the campaign fits and, for a manifest, the runs.
#[pyfunction]
#[pyo3(signature = (path, weight_by_a1=false, estimator="oavar", taus="octave", weighting="gls", quantization="counting", nonneg=true, terms="auto", tau_min=None, tau_max=None, uncertainty="bootstrap", bootstrap_replicates=DEFAULT_REPLICATES, bootstrap_seed=DEFAULT_SEED, bootstrap_max_work=DEFAULT_MAX_WORK))]
#[allow(clippy::too_many_arguments)]
fn sweep_file(
    py: Python<'_>,
    path: PathBuf,
    weight_by_a1: bool,
    estimator: &str,
    taus: &str,
    weighting: &str,
    quantization: &str,
    nonneg: bool,
    terms: &str,
    tau_min: Option<f64>,
    tau_max: Option<f64>,
    uncertainty: &str,
    bootstrap_replicates: usize,
    bootstrap_seed: u64,
    bootstrap_max_work: u64,
) -> PyResult<String> {
    let args = FitArgs {
        weighting,
        quantization,
        nonneg,
        terms,
        tau_min,
        tau_max,
        uncertainty,
        replicates: bootstrap_replicates,
        seed: bootstrap_seed,
        max_work: bootstrap_max_work,
    };
    guarded(py, || {
        let sopts = SweepOptions {
            weight_by_a1_uncertainty: weight_by_a1,
        };
        let v = if path.extension().is_some_and(|e| e == "toml") {
            let manifest = Manifest::load(&path)?;
            let aopts = AnalysisOptions {
                estimator: fit_estimator(estimator)?,
                grid: taus.parse()?,
                fit: args.options()?,
            };
            let analyses = analyze(&manifest, &aopts)?;
            let fits = fit_sweep(&sweep_runs(&analyses), sopts)?;
            let runs: Vec<_> = analyses
                .iter()
                .map(|a| {
                    json!({
                        "campaign": a.run.campaign,
                        "file": a.run.file_as_written.display().to_string(),
                        "n_samples": a.n_samples,
                        "fit": a.fit,
                    })
                })
                .collect();
            json!({"campaigns": fits, "runs": runs})
        } else {
            let fits = fit_sweep(&read_sweep_csv(&path)?, sopts)?;
            json!({"campaigns": fits, "runs": null})
        };
        serde_json::to_string(&v).map_err(|e| Error::Numerical(format!("serialising: {e}")))
    })
}

/// The a1 = b0 + b1/P split of runs given as columns: JSON of the campaign fits.
#[pyfunction]
#[pyo3(signature = (campaign, current_ma, intensity, a1, a1_stderr=None, weight_by_a1=false))]
fn sweep_table(
    py: Python<'_>,
    campaign: Vec<String>,
    current_ma: Vec<f64>,
    intensity: Vec<f64>,
    a1: Vec<f64>,
    a1_stderr: Option<Vec<f64>>,
    weight_by_a1: bool,
) -> PyResult<String> {
    let n = campaign.len();
    if current_ma.len() != n
        || intensity.len() != n
        || a1.len() != n
        || a1_stderr.as_ref().is_some_and(|s| s.len() != n)
    {
        return Err(PyValueError::new_err(
            "campaign, current_ma, intensity, a1 (and a1_stderr) must have the same length",
        ));
    }
    guarded(py, || {
        let runs: Vec<SweepRun> = (0..n)
            .map(|i| SweepRun {
                campaign: campaign[i].clone(),
                current_ma: current_ma[i],
                intensity: intensity[i],
                a1: a1[i],
                a1_stderr: a1_stderr.as_ref().map(|s| s[i]),
            })
            .collect();
        let fits = fit_sweep(
            &runs,
            SweepOptions {
                weight_by_a1_uncertainty: weight_by_a1,
            },
        )?;
        serde_json::to_string(&json!({"campaigns": fits, "runs": null}))
            .map_err(|e| Error::Numerical(format!("serialising: {e}")))
    })
}

/// Simulated gyro output, as `gyronoise simulate run` writes it: rate (deg/h) of the
/// counts, the ideal rate before counting, or the counts themselves.
#[pyfunction]
#[pyo3(signature = (n_samples, tau0=1.0, arw=0.0, bias_instability=0.0, rrw=0.0, ramp=0.0, bias=0.0, scale_factor=K4_PULSES_PER_RAD, resolution=1, seed=0, output="rate", b0=None, b1=None, intensity=None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    n_samples: u64,
    tau0: f64,
    arw: f64,
    bias_instability: f64,
    rrw: f64,
    ramp: f64,
    bias: f64,
    scale_factor: f64,
    resolution: u32,
    seed: u64,
    output: &str,
    b0: Option<f64>,
    b1: Option<f64>,
    intensity: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    enum Out {
        F(Vec<f64>),
        I(Vec<i64>),
    }
    let out = guarded(py, || {
        let white = match (b0, b1, intensity) {
            (None, None, None) => WhiteRate::Arw {
                arw_deg_per_sqrt_h: arw,
            },
            (Some(b0), Some(b1), Some(p)) if arw == 0.0 => WhiteRate::Split {
                b0_1e8_deg2_per_h: b0,
                b1_1e8_deg2_per_h_v: b1,
                intensity_v: p,
            },
            _ => {
                return Err(Error::invalid(
                    "b0/b1/intensity",
                    format!("{b0:?}/{b1:?}/{intensity:?}"),
                    "give all three of b0, b1 and intensity (and no arw), or none",
                ))
            }
        };
        let params = GyroParams {
            white,
            bias_instability_deg_per_h: bias_instability,
            rrw_deg_per_h_per_sqrt_h: rrw,
            ramp_deg_per_h2: ramp,
            bias_deg_per_h: bias,
            scale_factor_pulses_per_rad: scale_factor,
            resolution,
            tau0_s: tau0,
            n_samples,
            seed,
        };
        let kind: OutputKind = output.parse()?;
        let sim = Simulator::new(&params)?;
        Ok(match kind {
            OutputKind::Counts => Out::I(sim.counts().collect()),
            OutputKind::Rate => Out::F(sim.rates_deg_per_h().collect()),
            OutputKind::IdealRate => Out::F(sim.ideal_rates_deg_per_h().collect()),
        })
    })?;
    Ok(match out {
        Out::F(v) => v.into_pyarray(py).into_any(),
        Out::I(v) => v.into_pyarray(py).into_any(),
    })
}

/// `ValueError` naming the first sample that is NaN or infinite (one vectorised pass;
/// the position is searched only when there is one).
fn check_finite(x: &[f64]) -> gyronoise::Result<()> {
    if x.iter().fold(true, |ok, v| ok & v.is_finite()) {
        return Ok(());
    }
    let i = x.iter().position(|v| !v.is_finite()).unwrap_or(0);
    Err(Error::invalid(
        "data",
        format!("[{i}] = {}", x[i]),
        "NaN and infinity are not allowed here",
    ))
}

/// Variances and term counts, one per averaging factor.
type VarianceAndTerms<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<u64>>);

/// The estimator `name` at each averaging factor of `ms` on phase points `phase`
/// (tau0 s apart): (variance, number of terms) arrays, NaN and 0 where the data do not
/// reach a factor; `ValueError` for a phase point that is not finite. The allantools-compatible layer builds on this.
#[pyfunction]
fn evaluate<'py>(
    py: Python<'py>,
    name: &str,
    phase: PyReadonlyArray1<'py, f64>,
    tau0: f64,
    ms: Vec<usize>,
) -> PyResult<VarianceAndTerms<'py>> {
    let x = slice(&phase, "phase")?;
    let r = guarded(py, || {
        let e: Estimator = name.parse()?;
        gyronoise::series::check_tau0(tau0)?;
        check_finite(x)?;
        Ok(gyronoise::variance::evaluate_many(e, x, tau0, &ms))
    })?;
    let var: Vec<f64> = r.iter().map(|v| v.map_or(f64::NAN, |v| v.0)).collect();
    let n: Vec<u64> = r.iter().map(|v| v.map_or(0, |v| v.1 as u64)).collect();
    Ok((var.into_pyarray(py), n.into_pyarray(py)))
}

/// allantools' phase of fractional-frequency data: `x_0 = 0`, `x_k = tau0 * sum_{j<k}
/// (y_j - mean(y))` (the mean removed first, so TIE and MTIE see the same phase).
#[pyfunction]
fn freq_to_phase<'py>(
    py: Python<'py>,
    freq: PyReadonlyArray1<'py, f64>,
    tau0: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let y = slice(&freq, "data")?;
    let x = guarded(py, || {
        check_finite(y)?;
        let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
        let mut x = Vec::with_capacity(y.len() + 1);
        x.push(0.0);
        let mut acc = 0.0;
        for &v in y {
            acc += v - mean;
            x.push(acc * tau0);
        }
        Ok(x)
    })?;
    Ok(x.into_pyarray(py))
}

/// The model variance of a fit (JSON of the library's `ModelFit`, as [`fit`] returns it)
/// at each tau in seconds, (rate unit)^2.
#[pyfunction]
fn predict<'py>(
    py: Python<'py>,
    fit_json: &str,
    tau: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let f: gyronoise::model::ModelFit = serde_json::from_str(fit_json)
        .map_err(|e| PyValueError::new_err(format!("not a gyronoise fit: {e}")))?;
    let t = slice(&tau, "tau")?;
    let v: Vec<f64> = t.iter().map(|&t| f.predict(t)).collect();
    Ok(v.into_pyarray(py))
}

/// The one-sided Welch spectrum of a series: `gyronoise psd --json`'s document
/// ([`gyronoise::json::psd`]), as JSON text.
#[pyfunction]
#[pyo3(signature = (series, segment_len=None, confidence=DEFAULT_CONFIDENCE))]
fn psd(
    py: Python<'_>,
    series: &PySeries,
    segment_len: Option<usize>,
    confidence: f64,
) -> PyResult<String> {
    let s = &series.inner;
    guarded(py, || {
        check_confidence(confidence)?;
        let opts = gyronoise::psd::PsdOptions {
            segment_len,
            confidence,
        };
        Ok(gyronoise::json::psd(&gyronoise::psd::welch(s, &opts)?).to_string())
    })
}

/// The dynamic Allan deviation, the stationarity test and the warm-up detector:
/// `gyronoise davar --json`'s document ([`gyronoise::json::davar`]), as JSON text.
#[pyfunction]
#[pyo3(signature = (series, window=None, step=None, segments=gyronoise::davar::DEFAULT_SEGMENTS, level=gyronoise::davar::DEFAULT_LEVEL))]
fn davar(
    py: Python<'_>,
    series: &PySeries,
    window: Option<f64>,
    step: Option<f64>,
    segments: usize,
    level: f64,
) -> PyResult<String> {
    let s = &series.inner;
    guarded(py, || {
        use gyronoise::davar::samples_of_seconds;
        use gyronoise::Param::Named;
        let tau0 = s.tau0_s();
        // segments and level are checked by the library, named as these keywords are.
        let o = gyronoise::davar::DavarOptions {
            window_samples: samples_of_seconds(Named("window"), window, tau0)?,
            step_samples: samples_of_seconds(Named("step"), step, tau0)?,
            segments,
            level,
            ..Default::default()
        };
        let d = gyronoise::davar::davar(s, &o)?;
        Ok(gyronoise::json::davar(&d, s.unit().rate_label()).to_string())
    })
}

/// The test plan of a record, fitted as `gyronoise plan FILE` fits it
/// ([`gyronoise::analysis::plan_record`]): `plan --json`'s document without `source`.
#[pyfunction]
#[pyo3(signature = (series, rel_error, confidence))]
fn plan_series(
    py: Python<'_>,
    series: &PySeries,
    rel_error: f64,
    confidence: f64,
) -> PyResult<String> {
    let (s, input) = (&series.inner, series.input);
    guarded(py, || {
        let (_, _, p) = gyronoise::analysis::plan_record(s.clone(), input, rel_error, confidence)?;
        Ok(gyronoise::json::plan(&p).to_string())
    })
}

/// The test plan of a model: `ieee` the five terms in IEEE units in the fit's order
/// (B, N, Q, K, R; 0 for a term not in the model) when `coefficients` is false, else the
/// coefficients a0..a4 of eq. 1 (a fit's).
#[pyfunction]
#[pyo3(signature = (values, coefficients, tau0, rel_error, confidence))]
fn plan_model(
    py: Python<'_>,
    values: [f64; 5],
    coefficients: bool,
    tau0: f64,
    rel_error: f64,
    confidence: f64,
) -> PyResult<String> {
    guarded(py, || {
        for v in values {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    gyronoise::Param::Named("model"),
                    v,
                    "every term must be finite and >= 0",
                ));
            }
        }
        if values.iter().all(|v| *v == 0.0) {
            return Err(Error::invalid(
                gyronoise::Param::Named("model"),
                "all terms zero",
                "give at least one positive term to plan for",
            ));
        }
        let model = if coefficients {
            gyronoise::NoiseModel::from_coefficients(values)
        } else {
            gyronoise::NoiseModel::from_ieee(values)
        };
        let p = gyronoise::plan::plan(&gyronoise::plan::PlanRequest {
            model,
            tau0_s: tau0,
            rel_error,
            confidence,
        })?;
        Ok(gyronoise::json::plan(&p).to_string())
    })
}

/// The cavity loss from b1 and what reaches a target ARW: `gyronoise theory loss
/// --json`'s document ([`gyronoise::json::loss`]), as JSON text.
#[pyfunction]
#[pyo3(signature = (k4, length_m, wavelength_nm, b1=None, b1_stderr=None, confidence=0.95, modes=4, target_arw=None, power_w=None, b0=None))]
#[allow(clippy::too_many_arguments)]
fn loss(
    py: Python<'_>,
    k4: f64,
    length_m: f64,
    wavelength_nm: f64,
    b1: Option<f64>,
    b1_stderr: Option<f64>,
    confidence: f64,
    modes: u32,
    target_arw: Option<f64>,
    power_w: Option<f64>,
    b0: Option<f64>,
) -> PyResult<String> {
    guarded(py, || {
        use gyronoise::theory::loss::{answer, cavity, LossRequest};
        // Checked here so that the message names this function's keywords.
        let given = [
            ("k4", Some(k4), "the scale factor"),
            ("length_m", Some(length_m), "the path length"),
            ("wavelength_nm", Some(wavelength_nm), "the wavelength"),
            ("target_arw", target_arw, "the target ARW"),
            ("power_w", power_w, "the power per mode"),
        ];
        for (key, v, what) in given {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(Error::invalid(
                    gyronoise::Param::Named(key),
                    v,
                    &format!("{what} must be positive"),
                ));
            }
        }
        let a = answer(&LossRequest {
            cavity: cavity(modes, k4, length_m, wavelength_nm),
            wavelength_nm,
            b1_1e8_deg2_per_h_w: b1,
            b1_stderr,
            confidence,
            target_arw_deg_per_sqrt_h: target_arw,
            power_w,
            b0_1e8_deg2_per_h: b0,
        })?;
        Ok(gyronoise::json::loss(&a).to_string())
    })
}

/// Panics inside [`guarded`], for the test that a panic reaches Python as `RuntimeError`
/// (on the calling thread and on a rayon worker).
#[pyfunction]
fn _panic_for_test(py: Python<'_>, on_worker: bool) -> PyResult<()> {
    guarded(py, || {
        if on_worker {
            gyronoise_panic_on_worker();
        }
        panic!("deliberate test panic");
    })
}

fn gyronoise_panic_on_worker() {
    std::thread::scope(|s| {
        if let Err(p) = s
            .spawn(|| panic!("deliberate test panic on a worker thread"))
            .join()
        {
            std::panic::resume_unwind(p);
        }
    });
}

/// The extension module.
#[pymodule]
#[pyo3(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySeries>()?;
    m.add_function(wrap_pyfunction!(series_from_samples, m)?)?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(allan, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_file, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_table, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(freq_to_phase, m)?)?;
    m.add_function(wrap_pyfunction!(predict, m)?)?;
    m.add_function(wrap_pyfunction!(psd, m)?)?;
    m.add_function(wrap_pyfunction!(davar, m)?)?;
    m.add_function(wrap_pyfunction!(plan_series, m)?)?;
    m.add_function(wrap_pyfunction!(plan_model, m)?)?;
    m.add_function(wrap_pyfunction!(loss, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    // The library's one table of the model's terms, a0..a4 in order.
    let terms: Vec<_> = Term::ALL
        .iter()
        .map(|t| {
            (
                t.coefficient_name(),
                t.coefficient_unit(),
                t.symbol(),
                t.name(),
                t.ieee_key(),
                t.ieee_unit(),
            )
        })
        .collect();
    m.add("TERMS", terms)?;
    m.add("DEFAULT_CONFIDENCE", DEFAULT_CONFIDENCE)?;
    m.add("DEFAULT_REPLICATES", DEFAULT_REPLICATES)?;
    m.add("DEFAULT_SEED", DEFAULT_SEED)?;
    m.add("DEFAULT_MAX_WORK", DEFAULT_MAX_WORK)?;
    m.add("K4_PULSES_PER_RAD", K4_PULSES_PER_RAD)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
