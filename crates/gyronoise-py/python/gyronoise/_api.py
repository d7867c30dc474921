"""gyronoise's own Python API: series, curves with confidence intervals, the noise-model
fit, the a1 = b0 + b1/P sweep, and the simulator. Each call is the CLI command of the
same name (same defaults, same numbers, same error messages)."""

from __future__ import annotations

import html
import json
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import Series

ArrayLike = Union[Sequence[float], np.ndarray]
Taus = Union[str, Sequence[float], np.ndarray]
PathLike = Union[str, "os.PathLike[str]"]

DEFAULT_CONFIDENCE: float = _native.DEFAULT_CONFIDENCE

__all__ = [
    "Series",
    "AllanResult",
    "FitResult",
    "Coefficient",
    "SweepResult",
    "series",
    "read",
    "allan",
    "fit",
    "sweep",
    "simulate",
    "psd",
    "davar",
    "plan",
    "loss",
]

_MAX_ROWS = 40


def _taus_arg(taus: Taus) -> str:
    """The CLI's ``--taus`` text: a grid name or an exact comma list of seconds."""
    if isinstance(taus, str):
        return taus
    t = np.asarray(taus, dtype=np.float64).ravel()
    if t.size == 0:
        raise ValueError("invalid taus = []: give at least one tau in seconds")
    return ",".join(repr(float(v)) for v in t)


def _f64(data) -> np.ndarray:
    a = np.asarray(data, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"invalid data: expected a 1-D array, got shape {a.shape}")
    return np.ascontiguousarray(a)


def series(
    data: ArrayLike,
    tau0: float = 1.0,
    input: str = "rate",
    unit: Optional[str] = None,
    scale_factor: Optional[float] = None,
    allow_gaps: bool = False,
) -> Series:
    """A run from samples in memory, converted exactly as the reader converts a file.

    Parameters
    ----------
    data : array_like
        The samples (float64; a contiguous float64 array is read in place).
    tau0 : float
        Sample interval, s.
    input : {"rate", "angle", "counts"}
        What the samples are.
    unit : str, optional
        Rate: ``deg/h`` (default), ``deg/s``, ``rad/s``, ``arcsec/s``, ``none``; angle:
        ``deg`` (default), ``rad``, ``arcsec``, ``none``. Counts take no unit.
    scale_factor : float, optional
        K in pulses per radian (counts).
    allow_gaps : bool
        Accept NaN samples as gaps (only ``oavar`` computes on them).
    """
    return _native.series_from_samples(
        _f64(data), float(tau0), input, unit, scale_factor, bool(allow_gaps)
    )


def read(
    path: PathLike,
    *,
    format: str = "text",
    input: str = "rate",
    unit: Optional[str] = None,
    scale_factor: Optional[float] = None,
    tau0: float = 1.0,
    column: Union[int, str] = 1,
    allow_gaps: bool = False,
) -> Series:
    """Reads one run from a file, as ``gyronoise allan FILE`` does.

    ``format`` is ``text`` (CSV, TSV or whitespace columns, ``#`` comments, an optional
    header), ``f64``, ``f32``, ``i32`` or ``i64`` (binary little-endian, no header);
    ``column`` a 1-based index or a header name. Errors name the file, line and column
    (``ValueError``) or the I/O problem (``OSError``).
    """
    return _native.read(
        os.fspath(path),
        format,
        input,
        unit,
        scale_factor,
        float(tau0),
        str(column),
        bool(allow_gaps),
    )


def _fmt(v: float, digits: int = 7) -> str:
    if v is None or (isinstance(v, float) and np.isnan(v)):
        return "-"
    return f"{v:.{digits - 1}e}"


def _table_rows(columns: List[tuple], n: int):
    """Row indices to show (all, or head and tail around an ellipsis)."""
    if n <= _MAX_ROWS:
        return list(range(n)), False
    half = _MAX_ROWS // 2
    return list(range(half)) + list(range(n - half, n)), True


def _text_table(headers: List[str], cells: List[List[str]], ellipsis_at: Optional[int]) -> str:
    widths = [max(len(h), *(len(r[i]) for r in cells)) if cells else len(h) for i, h in enumerate(headers)]
    out = ["  ".join(h.rjust(w) for h, w in zip(headers, widths))]
    for k, r in enumerate(cells):
        if ellipsis_at is not None and k == ellipsis_at:
            out.append("  ".join("...".rjust(w) for w in widths))
        out.append("  ".join(c.rjust(w) for c, w in zip(r, widths)))
    return "\n".join(out)


def _html_table(caption: str, headers: List[str], cells: List[List[str]], ellipsis_at: Optional[int]) -> str:
    h = ["<table>", f"<caption>{html.escape(caption)}</caption>", "<thead><tr>"]
    h += [f"<th>{html.escape(x)}</th>" for x in headers]
    h.append("</tr></thead><tbody>")
    for k, r in enumerate(cells):
        if ellipsis_at is not None and k == ellipsis_at:
            h.append("<tr>" + "".join("<td>&hellip;</td>" for _ in headers) + "</tr>")
        h.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>")
    h.append("</tbody></table>")
    return "".join(h)


class AllanResult:
    """A stability curve: one estimator over a tau grid, with intervals.

    Attributes (NumPy arrays, one entry per tau)
    --------------------------------------------
    tau : averaging time, s (Thêo1: its effective 0.75 m tau0)
    dev : deviation, in the rate unit (TDEV, TTOT, MTIE, TIE rms: rate unit times s)
    variance : the variance-type quantity (dev squared)
    ci_low, ci_high : the confidence interval on ``dev`` at level ``confidence``
        (NaN where no edf model applies: classical, MTIE, TIE rms, data with gaps)
    edf : equivalent degrees of freedom (Greenhall & Riley), NaN where unknown
    alpha : identified noise exponent (S_y ~ f^alpha), NaN where unknown
    n : number of terms summed
    m : averaging factor

    and ``estimator``, ``tau0``, ``n_samples``, ``unit``, ``confidence``.
    """

    def __init__(self, d: Dict[str, Any]):
        self.estimator: str = d["estimator"]
        self.tau0: float = d["tau0_s"]
        self.n_samples: int = d["n_samples"]
        self.unit: str = d["unit"]
        self.confidence: Optional[float] = d.get("confidence")
        self.bias_corrected: bool = bool(d.get("bias_corrected", False))
        self.m: np.ndarray = d["m"]
        self.tau: np.ndarray = d["tau"]
        self.variance: np.ndarray = d["variance"]
        self.dev: np.ndarray = d["dev"]
        self.n: np.ndarray = d["n"]
        self.edf: np.ndarray = d["edf"]
        self.alpha: np.ndarray = d["alpha"]
        self.ci_low: np.ndarray = d["ci_low"]
        self.ci_high: np.ndarray = d["ci_high"]

    def __len__(self) -> int:
        return len(self.tau)

    def to_dict(self) -> Dict[str, Any]:
        """The curve as a dict of columns (for ``pandas.DataFrame(r.to_dict())``)."""
        return {
            "m": self.m,
            "tau": self.tau,
            "variance": self.variance,
            "dev": self.dev,
            "n": self.n,
            "edf": self.edf,
            "alpha": self.alpha,
            "ci_low": self.ci_low,
            "ci_high": self.ci_high,
        }

    def _cells(self):
        rows, cut = _table_rows([], len(self))
        headers = ["m", "tau_s", "dev", "ci_low", "ci_high", "edf", "alpha", "n"]
        cells = []
        for i in rows:
            a = self.alpha[i]
            cells.append(
                [
                    str(int(self.m[i])),
                    f"{self.tau[i]:g}",
                    _fmt(self.dev[i]),
                    _fmt(self.ci_low[i]),
                    _fmt(self.ci_high[i]),
                    "-" if np.isnan(self.edf[i]) else f"{self.edf[i]:.4g}",
                    "-" if np.isnan(a) else str(int(a)),
                    str(int(self.n[i])),
                ]
            )
        return headers, cells, (_MAX_ROWS // 2 if cut else None)

    def _caption(self) -> str:
        conf = "" if self.confidence is None else f", {self.confidence:g} intervals"
        return (
            f"{self.estimator} of {self.n_samples} samples, tau0 = {self.tau0:g} s, "
            f"rate unit {self.unit}{conf}"
        )

    def __repr__(self) -> str:
        headers, cells, cut = self._cells()
        return f"AllanResult: {self._caption()}\n" + _text_table(headers, cells, cut)

    def _repr_html_(self) -> str:
        headers, cells, cut = self._cells()
        return _html_table(self._caption(), headers, cells, cut)


def _as_series(data, tau0, input, unit, scale_factor, allow_gaps) -> Series:
    if isinstance(data, Series):
        return data
    return series(data, tau0, input, unit, scale_factor, allow_gaps)


def allan(
    data: Union[Series, ArrayLike],
    tau0: float = 1.0,
    input: str = "rate",
    unit: Optional[str] = None,
    estimator: str = "oavar",
    taus: Taus = "octave",
    confidence: float = DEFAULT_CONFIDENCE,
    *,
    scale_factor: Optional[float] = None,
    bias_correction: bool = False,
    outliers: str = "flag",
) -> AllanResult:
    """The Allan variance (or one of its family) of a run, with confidence intervals.

    Parameters
    ----------
    data : Series or array_like
        A :class:`Series` (from :func:`read` or :func:`series`), or samples read as
        ``input`` in ``unit`` at interval ``tau0`` (NaN samples are gaps for ``oavar``).
    estimator : str
        ``oavar`` (default), ``avar``, ``classical``, ``mdev``, ``tdev``, ``hdev``,
        ``ohdev``, ``totdev``, ``mtotdev``, ``ttotdev``, ``htotdev``, ``theo1``, ``mtie``,
        ``tierms`` (allantools' names such as ``oadev`` are accepted too).
    taus : str or array_like
        ``octave`` (default), ``decade``, ``per-decade:N``, ``all``, or averaging times in
        seconds (whole multiples of tau0; an error otherwise, unlike the
        allantools-compatible functions, which round).
    confidence : float
        Two-sided level of the interval on each deviation (chi-squared with the
        Greenhall & Riley edf of the identified noise type).
    bias_correction : bool
        NIST SP 1065's bias correction (total family and Thêo1).
    outliers : str
        ``flag`` (default) or ``keep``: the curve of the record as it is; ``remove``: of
        the record with each outlier run replaced by the line between its neighbours (as
        ``gyronoise allan --outliers``).
    """
    s = _as_series(data, tau0, input, unit, scale_factor, estimator in ("oavar", "oadev"))
    d = _native.allan(
        s, estimator, _taus_arg(taus), float(confidence), bool(bias_correction), outliers
    )
    return AllanResult(d)


@dataclass(frozen=True)
class Coefficient:
    """One fitted coefficient of sigma^2(tau) = a0 + a1/tau + a2/tau^2 + a3 tau + a4 tau^2
    (rate in the series' unit, tau in hours)."""

    name: str
    value: Optional[float]
    stderr: Optional[float]
    resolved: bool
    at_bound: bool
    fixed: bool
    unit: str
    meaning: str

    @property
    def fitted(self) -> bool:
        return self.value is not None


class FitResult:
    """The least-squares fit of the IEEE noise model to a run's Allan variance.

    Attributes
    ----------
    coefficients : dict name -> :class:`Coefficient` (``a0`` .. ``a4``)
    terms : dict of the noise terms with standard errors, keyed ``arw_deg_per_sqrt_h``,
        ``bias_instability_deg_per_h``, ``quantization_deg``,
        ``rate_random_walk_deg_per_h_per_sqrt_h``, ``rate_ramp_deg_per_h2``; each
        ``{"value": ..., "stderr": ..., "resolved": ...}`` (N with a filter-like Markov
        term is the white level at tau >> T_c, judged as such)
    resolved : dict name -> bool (off the bound and its 95 % interval excludes zero)
    adequacy : dict with ``reduced_chi2`` and the fit's ``warnings`` (a poor fit, an
        unresolved term, a skipped bootstrap are said there)
    covariance : 5 x 5 array of a0..a4
    curve : the :class:`AllanResult` the fit was made to
    warnings : the fit's warnings as the CLI prints them, except that a parameter a warning
        points to is named by its keyword here (``tau_min``, ``quantization="fit"``) where
        the CLI gives its flag; ``raw["warnings"]`` has each as a structured dict,
        ``{"kind": ..., ...}``, for code that acts on them
    outliers : the outlier screen's report (``outliers``, ``n_samples_flagged``,
        ``threshold_sigma``, ``policy``, ...) when the record has outliers, else ``None``
    json : the dict of ``gyronoise fit --json`` (the library builds both), its
        warnings spelled with this package's keywords
    raw : the library's fit as a dict
    """

    def __init__(self, fit_json: str, curve: AllanResult):
        d = json.loads(fit_json)
        f = d["fit"]
        self.raw: Dict[str, Any] = f
        self._fit_json = json.dumps(f)
        self.curve = curve
        self.coefficients: Dict[str, Coefficient] = {
            _native.TERMS[j][0]: Coefficient(
                _native.TERMS[j][0],
                c["value"],
                c["stderr"],
                bool(c["resolved"]),
                bool(c["at_bound"]),
                bool(c.get("fixed", False)),
                _native.TERMS[j][1],
                f"{_native.TERMS[j][3]} {_native.TERMS[j][2]}",
            )
            for j, c in enumerate(f["coefficients"])
        }
        # `gyronoise fit --json`'s document, from the same builder in the library.
        doc: Dict[str, Any] = d["document"]
        self.json: Dict[str, Any] = doc
        # Each term as the CLI's JSON `terms` gives it: value, stderr, its one verdict
        # (`resolved`, `verdict`), when unresolved its 95 % upper bound, and the record
        # length that would resolve a term the record is too short for.
        self.terms: Dict[str, Dict[str, Any]] = doc["terms"]
        self.resolved: Dict[str, bool] = {k: c.resolved for k, c in self.coefficients.items()}
        self.reduced_chi2: float = f["reduced_chi2"]
        self.warnings: List[str] = list(doc["warnings"])
        self.outliers: Optional[Dict[str, Any]] = doc.get("outliers")
        self.adequacy: Dict[str, Any] = {
            "reduced_chi2": self.reduced_chi2,
            "warnings": self.warnings,
        }
        self.tau_range_s = tuple(f["tau_range_s"])
        self.n_points: int = f["n_points"]
        self.weighting: str = f["weighting"]
        self.nonneg: bool = f["nonneg"]
        self.covariance = np.array(f["covariance"], dtype=np.float64)
        self.uncertainty: Dict[str, Any] = f["uncertainty"]
        self.uncertainty_method: str = doc["uncertainty_method"]
        a1 = doc["a1_1e8_deg2_per_h"]
        self.a1_1e8_deg2_per_h = (a1["value"], a1["stderr"])

    def predict(self, tau: ArrayLike) -> np.ndarray:
        """The model variance at averaging times ``tau`` in seconds."""
        return _native.predict(self._fit_json, _f64(np.atleast_1d(tau)))

    def _rows(self):
        rows = []
        for (_, _, sym, meaning, key, unit), (name, c) in zip(
            _native.TERMS, self.coefficients.items()
        ):
            t = self.terms.get(key, {})
            state = (
                "not fitted"
                if not c.fitted
                else "fixed"
                if c.fixed
                else "resolved"
                if c.resolved
                else "at bound"
                if c.at_bound
                else "unresolved"
            )
            rows.append(
                [
                    name,
                    _fmt(c.value) if c.fitted else "-",
                    _fmt(c.stderr) if c.stderr is not None else "-",
                    c.unit,
                    state,
                    f"{sym} ({meaning})",
                    _fmt(t.get("value")) if t.get("value") is not None else "-",
                    _fmt(t.get("stderr")) if t.get("stderr") is not None else "-",
                    unit,
                ]
            )
        return ["coef", "value", "stderr", "unit", "state", "term", "value", "stderr", "unit"], rows

    def _caption(self) -> str:
        return (
            f"noise-model fit of {self.curve.estimator}: {self.n_points} points, "
            f"tau {self.tau_range_s[0]:g}..{self.tau_range_s[1]:g} s, weighting {self.weighting}, "
            f"reduced chi2 {self.reduced_chi2:.3g}"
        )

    def __repr__(self) -> str:
        h, rows = self._rows()
        s = f"FitResult: {self._caption()}\n" + _text_table(h, rows, None)
        if self.warnings:
            s += "\n" + "\n".join(f"warning: {w}" for w in self.warnings)
        return s

    def _repr_html_(self) -> str:
        h, rows = self._rows()
        s = _html_table(self._caption(), h, rows, None)
        if self.warnings:
            s += "<ul>" + "".join(f"<li>warning: {html.escape(w)}</li>" for w in self.warnings) + "</ul>"
        return s


def fit(
    data: Union[Series, ArrayLike],
    tau0: float = 1.0,
    input: str = "rate",
    unit: Optional[str] = None,
    estimator: str = "oavar",
    taus: Taus = "octave",
    *,
    scale_factor: Optional[float] = None,
    weighting: str = "gls",
    quantization: str = "counting",
    nonneg: bool = True,
    terms: Union[str, Sequence[str]] = "auto",
    tau_min: Optional[float] = None,
    tau_max: Optional[float] = None,
    uncertainty: str = "bootstrap",
    bootstrap_replicates: int = _native.DEFAULT_REPLICATES,
    bootstrap_seed: int = _native.DEFAULT_SEED,
    bootstrap_max_work: int = _native.DEFAULT_MAX_WORK,
    outliers: str = "flag",
) -> FitResult:
    """Fits sigma^2(tau) = a0 + a1/tau + a2/tau^2 + a3 tau + a4 tau^2 (tau in hours) to
    the run's Allan variance, as ``gyronoise fit`` does: GLS weighting by default,
    bootstrap standard errors, a ``resolved`` flag on every coefficient.

    ``estimator`` is ``oavar``, ``avar`` or ``classical``; ``terms`` is ``auto`` (the five terms of
    eq. 1, plus a Markov or sinusoidal term when eq. 1 is rejected and the extra term
    makes the model adequate, as the CLI's default) or a comma list (or a sequence) of
    ``a0`` .. ``a4``, ``markov``, ``sine``; ``tau_min`` / ``tau_max`` in seconds; with counts input
    (``input="counts"``, ``scale_factor=K``) the quantization term comes from the counting
    step unless ``quantization="fit"``. ``outliers`` is ``flag`` (the default: a record
    with outliers resolves no coefficient, as ``gyronoise fit``), ``remove`` (fit the
    record with each outlier run replaced by the line between its neighbours) or
    ``keep``; ``outliers`` of the result is the screen's report (``None`` when clean).
    """
    s = _as_series(data, tau0, input, unit, scale_factor, False)
    if not isinstance(terms, str):
        terms = ",".join(terms)
    fit_json, curve = _native.fit(
        s,
        estimator,
        _taus_arg(taus),
        weighting,
        quantization,
        bool(nonneg),
        terms,
        tau_min,
        tau_max,
        uncertainty,
        int(bootstrap_replicates),
        int(bootstrap_seed),
        int(bootstrap_max_work),
        outliers,
    )
    return FitResult(fit_json, AllanResult(curve))


class SweepResult:
    """The a1 = b0 + b1/P split per campaign.

    ``campaigns`` is a list of dicts with ``name``, ``b0``, ``b0_stderr``, ``b0_ci95``,
    ``b1``, ``b1_stderr``, ``b1_ci95``, ``b0_b1_correlation``, ``error``, ``r_squared``,
    ``weighted``, ``runs`` (each with ``current_ma``, ``intensity``, ``a1``, ``a1_fit``,
    ``b1_over_p``, ``quantum_share``) and ``warnings``; a1, b0 in 1e-8 deg^2/h, b1 in
    1e-8 deg^2/h V. ``runs`` (manifests only) lists each run's file, campaign,
    ``n_samples`` and noise-model ``fit``.
    """

    def __init__(self, j: str):
        d = json.loads(j)
        self.campaigns: List[Dict[str, Any]] = d["campaigns"]
        self.runs: Optional[List[Dict[str, Any]]] = d["runs"]

    def __getitem__(self, name: str) -> Dict[str, Any]:
        for c in self.campaigns:
            if c["name"] == name:
                return c
        raise KeyError(name)

    def _rows(self):
        h = ["campaign", "b0", "+-", "b1", "+-", "corr", "error", "R^2", "runs"]
        rows = [
            [
                c["name"],
                f"{c['b0']:.4g}",
                f"{c['b0_stderr']:.2g}",
                f"{c['b1']:.4g}",
                f"{c['b1_stderr']:.2g}",
                f"{c['b0_b1_correlation']:.3f}",
                f"{c['error']:.3g}",
                f"{c['r_squared']:.4f}",
                str(len(c["runs"])),
            ]
            for c in self.campaigns
        ]
        return h, rows

    def __repr__(self) -> str:
        h, rows = self._rows()
        s = "SweepResult: a1 = b0 + b1/P (1e-8 deg^2/h; b1 in 1e-8 deg^2/h V)\n"
        s += _text_table(h, rows, None)
        for c in self.campaigns:
            for w in c["warnings"]:
                s += f"\nwarning ({c['name']}): {w}"
        return s

    def _repr_html_(self) -> str:
        h, rows = self._rows()
        return _html_table("a1 = b0 + b1/P (1e-8 deg^2/h; b1 in 1e-8 deg^2/h V)", h, rows, None)


def sweep(
    source: Union[PathLike, Dict[str, ArrayLike], None] = None,
    *,
    weight_by_a1: bool = False,
    estimator: str = "oavar",
    taus: Taus = "octave",
    weighting: str = "gls",
    quantization: str = "counting",
    nonneg: bool = True,
    terms: Union[str, Sequence[str]] = "auto",
    tau_min: Optional[float] = None,
    tau_max: Optional[float] = None,
    uncertainty: str = "bootstrap",
    bootstrap_replicates: int = _native.DEFAULT_REPLICATES,
    bootstrap_seed: int = _native.DEFAULT_SEED,
    bootstrap_max_work: int = _native.DEFAULT_MAX_WORK,
    campaign: Optional[Sequence[str]] = None,
    current_ma: Optional[ArrayLike] = None,
    intensity: Optional[ArrayLike] = None,
    a1: Optional[ArrayLike] = None,
    a1_stderr: Optional[ArrayLike] = None,
) -> SweepResult:
    """Fits a1 = b0 + b1/P per campaign, as ``gyronoise sweep`` does.

    ``source`` is a sweep table (CSV: campaign,current_ma,intensity,a1[,a1_stderr]) or a
    manifest (``.toml``: every run is read, its Allan variance computed and the noise
    model fitted with the fit keywords first); or give the table as columns with
    ``campaign=``, ``current_ma=``, ``intensity=``, ``a1=`` (1e-8 deg^2/h) and optionally
    ``a1_stderr=``.
    """
    if source is not None and not isinstance(source, dict):
        if not isinstance(terms, str):
            terms = ",".join(terms)
        return SweepResult(
            _native.sweep_file(
                os.fspath(source),
                bool(weight_by_a1),
                estimator,
                _taus_arg(taus),
                weighting,
                quantization,
                bool(nonneg),
                terms,
                tau_min,
                tau_max,
                uncertainty,
                int(bootstrap_replicates),
                int(bootstrap_seed),
                int(bootstrap_max_work),
            )
        )
    cols: dict[str, Any] = dict(source or {})
    for k, v in (
        ("campaign", campaign),
        ("current_ma", current_ma),
        ("intensity", intensity),
        ("a1", a1),
        ("a1_stderr", a1_stderr),
    ):
        if v is not None:
            cols[k] = v
    missing = [k for k in ("campaign", "current_ma", "intensity", "a1") if k not in cols]
    if missing:
        raise ValueError(f"sweep needs a file or the columns {', '.join(missing)}")
    se = cols.get("a1_stderr")
    return SweepResult(
        _native.sweep_table(
            [str(c) for c in cols["campaign"]],
            [float(v) for v in cols["current_ma"]],
            [float(v) for v in cols["intensity"]],
            [float(v) for v in cols["a1"]],
            None if se is None else [float(v) for v in se],
            bool(weight_by_a1),
        )
    )


def simulate(
    n_samples: int,
    tau0: float = 1.0,
    *,
    arw: float = 0.0,
    bias_instability: float = 0.0,
    rrw: float = 0.0,
    ramp: float = 0.0,
    bias: float = 0.0,
    scale_factor: float = _native.K4_PULSES_PER_RAD,
    resolution: int = 1,
    seed: int = 0,
    output: str = "rate",
    b0: Optional[float] = None,
    b1: Optional[float] = None,
    intensity: Optional[float] = None,
) -> np.ndarray:
    """A simulated gyro run, as ``gyronoise simulate run`` makes it.

    Noise terms: ``arw`` N in deg/sqrt(h) (or the split ``b0``, ``b1`` in 1e-8 deg^2/h
    (times V) at ``intensity`` P in V), ``bias_instability`` B in deg/h (flicker rate),
    ``rrw`` K in deg/h/sqrt(h), ``ramp`` R in deg/h^2, constant ``bias`` in deg/h; read out
    by counting a phase accumulator with ``scale_factor`` pulses/rad and ``resolution``
    counts per pulse. ``output``: ``rate`` (deg/h of the counts, float64), ``ideal-rate``
    (before counting) or ``counts`` (int64). Seeded: the same arguments give the same
    samples as the CLI.
    """
    return _native.simulate(
        int(n_samples),
        float(tau0),
        float(arw),
        float(bias_instability),
        float(rrw),
        float(ramp),
        float(bias),
        float(scale_factor),
        int(resolution),
        int(seed),
        output,
        b0,
        b1,
        intensity,
    )


def psd(
    data: Union[Series, ArrayLike],
    tau0: float = 1.0,
    input: str = "rate",
    unit: Optional[str] = None,
    *,
    scale_factor: Optional[float] = None,
    segment_len: Optional[int] = None,
    confidence: float = DEFAULT_CONFIDENCE,
) -> Dict[str, Any]:
    """The one-sided Welch spectrum of the rate, its white level as a noise density and
    its spectral lines: the dict of ``gyronoise psd --json`` (without ``source``).

    Keys: ``frequency_hz``, ``psd``, ``psd_low``, ``psd_high`` (lists, the rate unit
    squared per Hz), ``noise_density`` (``value``, ``low``, ``high``, ``unit``,
    ``arw_deg_per_sqrt_h`` for a deg/h series, ..., or ``None`` without a white plateau),
    ``lines`` (``frequency_hz``, ``amplitude``, ``ratio``), ``segment_len``,
    ``n_segments``, ``dof``, ``confidence``, ``units``. ``segment_len`` defaults to the
    largest power of two with 16 non-overlapping segments in the record (docs/psd.md).
    """
    s = _as_series(data, tau0, input, unit, scale_factor, False)
    seg = None if segment_len is None else int(segment_len)
    return json.loads(_native.psd(s, seg, float(confidence)))


def davar(
    data: Union[Series, ArrayLike],
    tau0: float = 1.0,
    input: str = "rate",
    unit: Optional[str] = None,
    *,
    scale_factor: Optional[float] = None,
    window: Optional[float] = None,
    step: Optional[float] = None,
    segments: int = 4,
    level: float = 0.05,
) -> Dict[str, Any]:
    """The dynamic Allan deviation (Galleani & Tavella 2009), the segments' stationarity
    test and the warm-up detector: the dict of ``gyronoise davar --json`` (without
    ``source``).

    ``window`` and ``step`` in seconds (default: a quarter of the record, a quarter of the
    window); ``segments`` disjoint segments for Bartlett's test at each tau, at ``level``.
    Keys: ``stationary`` (bool), ``warmup_end_s`` (``None`` when stationary or when no
    end is found), ``change_tau_s``, ``change_time_s``, ``test``, ``tau_s``, ``windows``
    (each ``start_s``, ``centre_s``, ``adev``), ``term_shifts``, ``units``.
    """
    s = _as_series(data, tau0, input, unit, scale_factor, False)
    return json.loads(
        _native.davar(
            s,
            None if window is None else float(window),
            None if step is None else float(step),
            int(segments),
            float(level),
        )
    )


def plan(
    data: Union[Series, ArrayLike, None] = None,
    tau0: Optional[float] = None,
    input: str = "rate",
    unit: Optional[str] = None,
    *,
    scale_factor: Optional[float] = None,
    fit: Optional["FitResult"] = None,
    arw: Optional[float] = None,
    bias_instability: Optional[float] = None,
    rrw: Optional[float] = None,
    quantization: Optional[float] = None,
    rate_ramp: Optional[float] = None,
    rel_error: float = 0.1,
    confidence: float = 0.95,
) -> Dict[str, Any]:
    """The test planner: the record length and tau range that resolve each noise term to
    ``rel_error`` at ``confidence``, the dict of ``gyronoise plan --json`` (without
    ``source``).

    The model comes from one of: a record (``data``, fitted as ``gyronoise plan FILE``
    fits it), a :class:`FitResult` (``fit=``; its coefficients, at its curve's tau0 unless
    ``tau0`` is given) or datasheet values in IEEE units (``arw`` deg/sqrt(h),
    ``bias_instability`` deg/h, ``rrw`` deg/h/sqrt(h), ``quantization`` deg, ``rate_ramp``
    deg/h^2, with ``tau0`` in seconds). ``terms`` holds, per term key,
    ``record_length_s``, ``n_samples``, ``tau_range_s`` and ``reachable``;
    ``record_length_s`` at the top is the length that resolves every term.
    """
    if not (0.0 < float(rel_error) < 1.0):
        raise ValueError(
            f"invalid rel_error = {rel_error}: the relative error must be between 0 and 1 (0.1 for 10 %)"
        )
    if not (0.0 < float(confidence) < 1.0):
        raise ValueError(
            f"invalid confidence = {confidence}: the confidence must be between 0 and 1 (0.95 for 95 %)"
        )
    datasheet = [bias_instability, arw, quantization, rrw, rate_ramp]
    sources = sum(x is not None for x in (data, fit)) + (any(v is not None for v in datasheet))
    if sources != 1:
        raise ValueError(
            "invalid plan: give exactly one of a record (data), a fit (fit=) or datasheet "
            "values (arw=, bias_instability=, rrw=, quantization=, rate_ramp= with tau0=)"
        )
    if data is not None:
        s = _as_series(data, 1.0 if tau0 is None else tau0, input, unit, scale_factor, False)
        return json.loads(_native.plan_series(s, float(rel_error), float(confidence)))
    if fit is not None:
        values = [max(c.value or 0.0, 0.0) for c in fit.coefficients.values()]
        t0 = fit.curve.tau0 if tau0 is None else float(tau0)
        return json.loads(
            _native.plan_model(values, True, float(t0), float(rel_error), float(confidence))
        )
    if tau0 is None:
        raise ValueError(
            "invalid tau0 = None: a datasheet plan needs the sample interval tau0 in seconds"
        )
    values = [0.0 if v is None else float(v) for v in datasheet]
    return json.loads(
        _native.plan_model(values, False, float(tau0), float(rel_error), float(confidence))
    )


def loss(
    b1: Optional[float] = None,
    *,
    k4: float,
    length_m: float,
    wavelength_nm: float,
    b1_stderr: Optional[float] = None,
    confidence: float = 0.95,
    modes: int = 4,
    target_arw: Optional[float] = None,
    power_w: Optional[float] = None,
    b0: Optional[float] = None,
) -> Dict[str, Any]:
    """The cavity's round-trip loss Gamma from the sweep's quantum coefficient b1 (eq. 9
    turned around; b1 in 1e-8 deg^2/h W with P in watts per mode), and with ``target_arw``
    (deg/sqrt(h)) the loss (``power_w``) or intensity (``b1``, ``b0``) that reaches it:
    the dict of ``gyronoise theory loss --json`` (docs/theory-loss.md).

    ``gamma`` has ``value``, ``low``, ``high`` (the interval at ``confidence`` when
    ``b1_stderr`` is given) and ``confidence``; ``q_factor``; ``target`` has
    ``loss_for_target``, ``intensity_quantum_only``, ``intensity_with_b0``.
    """
    return json.loads(
        _native.loss(
            float(k4),
            float(length_m),
            float(wavelength_nm),
            None if b1 is None else float(b1),
            None if b1_stderr is None else float(b1_stderr),
            float(confidence),
            int(modes),
            None if target_arw is None else float(target_arw),
            None if power_w is None else float(power_w),
            None if b0 is None else float(b0),
        )
    )
