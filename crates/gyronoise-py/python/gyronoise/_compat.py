"""allantools-compatible functions: ``import gyronoise as allantools``.

Each function has allantools' signature ``f(data, rate=1.0, data_type="phase",
taus=None)`` and returns allantools' ``(taus, devs, errs, ns)``, computed by
gyronoise's estimators (NIST SP 1065 definitions, checked against Stable32):

- ``data`` is phase (time error, s) with ``data_type="phase"`` or fractional frequency
  with ``data_type="freq"``; frequency is integrated as allantools does: the mean
  removed first (which matters for MTIE and TIE rms only), ``x[0] = 0``.
- ``taus`` is ``None`` (octave), ``"octave"``, ``"decade"`` (1, 2, 4, 10, 20, 40, ...),
  ``"log10"``, ``"all"``, or an array of averaging times in seconds. Each tau is rounded
  to the nearest whole number of samples ``m = round(tau * rate)``; the results are
  sorted, without duplicates, and taus the data cannot reach are dropped (as in
  allantools, no error).
- ``taus`` returned are ``m / rate`` (for ``theo1`` too: allantools reports Thêo1 at
  ``m tau0``, not at its effective ``0.75 m tau0``, and so do these functions).
- ``errs`` is allantools' simple estimate ``dev / sqrt(n)``: ``n`` is the number of
  terms, except ``theo1`` (``dev / sqrt(N_phase - m)``) and ``tierms`` (0). It is no
  confidence interval: use :func:`gyronoise.allan` for intervals from the equivalent
  degrees of freedom.
- ``ns`` is allantools' number of terms per tau (a float array, as allantools returns
  it); points with ``ns <= 1`` are dropped, as allantools drops them.

When no tau is left, :class:`NoTausError` is raised (a ``UserWarning``, as allantools
raises, and a ``ValueError``).

Unlike allantools, NaN or infinite samples inside the data raise ``ValueError`` instead
of giving NaN deviations (leading and trailing NaN of frequency data are trimmed, as
allantools trims them).
"""

from __future__ import annotations

from typing import Optional, Sequence, Tuple, Union

import numpy as np

from . import _native

Taus = Union[None, str, Sequence[float], np.ndarray]
Result4 = Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]

__all__ = [
    "adev",
    "oadev",
    "mdev",
    "tdev",
    "hdev",
    "ohdev",
    "totdev",
    "mtotdev",
    "ttotdev",
    "htotdev",
    "theo1",
    "mtie",
    "tierms",
]


def _as_f64(data, name: str = "data") -> np.ndarray:
    """A 1-D contiguous float64 view of ``data`` (no copy when it already is one)."""
    a = np.asarray(data, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"invalid {name}: expected a 1-D array, got shape {a.shape}")
    return np.ascontiguousarray(a)


def _rate(rate) -> float:
    r = float(rate)
    if not (np.isfinite(r) and r > 0.0):
        raise ValueError(
            f"invalid rate = {rate}: the sample rate must be a positive number of samples per second"
        )
    return r


def _trim_nan(y: np.ndarray) -> np.ndarray:
    """Frequency data without leading and trailing NaN (allantools' trimming)."""
    ok = np.flatnonzero(~np.isnan(y))
    if ok.size == 0:
        return y[:0]
    return y[ok[0] : ok[-1] + 1]


def _phase_and_freq(data, rate: float, data_type: str, need_freq: bool = False):
    """(phase, frequency or None): the phase every estimator reads, and for htotdev
    the frequency its tau grid and terms are built on."""
    a = _as_f64(data)
    if data_type == "phase":
        # (NaN and infinity are refused by the native evaluation, in the same pass.)
        freq = np.diff(a) * rate if need_freq else None
        return a, freq
    if data_type == "freq":
        y = _trim_nan(a)
        return _native.freq_to_phase(y, 1.0 / rate), y
    raise ValueError(f"invalid data_type = {data_type!r}: use 'phase' or 'freq'")


def _factors(taus: Taus, rate: float, n_points: int, maximum_m: float, even: bool = False):
    """allantools' averaging factors: the taus as whole numbers of samples,
    ``0 < m < n_points`` and ``m <= maximum_m``, sorted and unique."""
    if taus is None or (not isinstance(taus, str) and np.size(taus) == 0):
        taus = "octave"
    if isinstance(taus, str):
        if n_points < 1:
            return np.zeros(0)
        m: np.ndarray
        if taus == "all":
            m = np.arange(1, n_points + 1, dtype=np.float64)
        elif taus == "octave":
            k = int(np.floor(np.log2(n_points)))
            m = 2.0 ** np.arange(k + 1)
        elif taus == "decade":
            k = int(np.floor(np.log10(n_points)))
            m = np.array([f * 10.0**d for d in range(k + 1) for f in (1.0, 2.0, 4.0)])
        elif taus == "log10":
            top = np.log10(n_points)
            m = np.round((1.0 / rate) * np.logspace(0, top, int(10 * top), base=10.0) * rate)
        else:
            raise ValueError(
                f"invalid taus = {taus!r}: use None, 'octave', 'decade', 'log10', 'all' "
                "or an array of averaging times in seconds"
            )
    else:
        t = np.asarray(taus, dtype=np.float64).ravel()
        if not np.isfinite(t).all():
            raise ValueError(f"invalid taus = {taus!r}: every tau must be a finite number")
        m = np.round(t * rate)
    m = m[(m > 0) & (m < n_points) & (m <= maximum_m)]
    m = np.unique(m)
    if even:
        m = m[m % 2 == 0]
    return m


def _run(name: str, phase: np.ndarray, rate: float, m: np.ndarray):
    """(taus, devs, ns) of gyronoise's estimator ``name`` at factors ``m``."""
    ms = [int(v) for v in m]
    var, n = _native.evaluate(name, phase, 1.0 / rate, ms)
    dev = np.sqrt(np.maximum(var, 0.0))
    return m / rate, dev, n.astype(np.float64)


class NoTausError(ValueError, UserWarning):
    """No tau of the request can be computed on these data. allantools raises a bare
    ``UserWarning`` here; this is both that and a ``ValueError``, so the handlers
    written for either catch it."""


def _finish(taus, devs, errs, ns) -> Result4:
    keep = ns > 1
    if not keep.any():
        raise NoTausError(
            "no tau left: every requested tau needs more samples than the data have "
            "(or none was a whole, valid number of samples)"
        )
    return taus[keep], devs[keep], errs[keep], ns[keep]


def _simple(name: str, allantools_name: str):
    """An allantools function whose errs are dev / sqrt(n) and whose grid runs over the
    phase points."""

    def f(data, rate: float = 1.0, data_type: str = "phase", taus: Taus = None) -> Result4:
        r = _rate(rate)
        phase, _ = _phase_and_freq(data, r, data_type)
        top = len(phase) / 3.0 if name in ("mtotdev", "ttotdev") else len(phase)
        m = _factors(taus, r, len(phase), top)
        t, d, n = _run(name, phase, r, m)
        with np.errstate(divide="ignore", invalid="ignore"):
            e = d / np.sqrt(n)
        return _finish(t, d, e, n)

    f.__name__ = allantools_name
    f.__qualname__ = allantools_name
    return f


oadev = _simple("oavar", "oadev")
adev = _simple("avar", "adev")
mdev = _simple("mdev", "mdev")
tdev = _simple("tdev", "tdev")
hdev = _simple("hdev", "hdev")
ohdev = _simple("ohdev", "ohdev")
totdev = _simple("totdev", "totdev")
mtotdev = _simple("mtotdev", "mtotdev")
ttotdev = _simple("ttotdev", "ttotdev")
mtie = _simple("mtie", "mtie")

_DOCS = {
    "oadev": "Overlapping Allan deviation (NIST SP 1065 eq. 11).",
    "adev": "Allan deviation, non-overlapping (NIST SP 1065 eq. 7).",
    "mdev": "Modified Allan deviation (NIST SP 1065 eq. 14).",
    "tdev": "Time deviation, tau * MDEV / sqrt(3) (NIST SP 1065 eq. 17), in seconds.",
    "hdev": "Hadamard deviation, non-overlapping (NIST SP 1065 eq. 18).",
    "ohdev": "Overlapping Hadamard deviation (NIST SP 1065 eq. 20).",
    "totdev": "Total deviation (NIST SP 1065 eq. 25).",
    "mtotdev": "Modified total deviation (NIST SP 1065 eq. 28), uncorrected for bias.",
    "ttotdev": "Time total deviation, tau * MTOT / sqrt(3) (NIST SP 1065 §5.2.13), in seconds.",
    "mtie": "Maximum time interval error (NIST SP 1065 §5.2.16), in seconds.",
}


def htotdev(data, rate: float = 1.0, data_type: str = "phase", taus: Taus = None) -> Result4:
    r = _rate(rate)
    phase, freq = _phase_and_freq(data, r, data_type, need_freq=True)
    m = _factors(taus, r, len(freq), len(freq) / 3.0)
    t, d, n = _run("htotdev", phase, r, m)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = d / np.sqrt(n)
    return _finish(t, d, e, n)


def theo1(data, rate: float = 1.0, data_type: str = "phase", taus: Taus = None) -> Result4:
    r = _rate(rate)
    phase, _ = _phase_and_freq(data, r, data_type)
    m = _factors(taus, r, len(phase), len(phase), even=True)
    t, d, n = _run("theo1", phase, r, m)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = d / np.sqrt(len(phase) - m)
    return _finish(t, d, e, n)


def tierms(data, rate: float = 1.0, data_type: str = "phase", taus: Taus = None) -> Result4:
    r = _rate(rate)
    phase, _ = _phase_and_freq(data, r, data_type)
    m = _factors(taus, r, len(phase), len(phase))
    t, d, n = _run("tierms", phase, r, m)
    return _finish(t, d, np.zeros_like(d), n)


_DOCS["htotdev"] = (
    "Hadamard total deviation (NIST SP 1065 eq. 31; OHDEV at m = 1, as Stable32), "
    "uncorrected for bias; its grid runs over the N frequency samples."
)
_DOCS["theo1"] = (
    "Thêo1 deviation (NIST SP 1065 eq. 32), uncorrected for bias; even m only, reported "
    "at tau = m / rate like allantools (its effective averaging time is 0.75 m / rate); "
    "errs = dev / sqrt(N_phase - m)."
)
_DOCS["tierms"] = "RMS time interval error (NIST SP 1065 §5.2.17), in seconds; errs are 0."

_SIG = """

Parameters
----------
data : array_like
    Phase in seconds (``data_type="phase"``) or fractional frequency (``"freq"``).
rate : float
    Sample rate in Hz, ``1 / tau0``.
data_type : {"phase", "freq"}
taus : None, "octave", "decade", "log10", "all" or array_like
    Averaging times in seconds (rounded to whole samples).

Returns
-------
(taus, devs, errs, ns) : tuple of numpy.ndarray
    Averaging times in s, deviations, allantools' simple error ``dev / sqrt(n)`` and
    the number of terms, as allantools returns them (see :mod:`gyronoise._compat`).
"""

for _name, _doc in _DOCS.items():
    globals()[_name].__doc__ = _doc + _SIG
del _name, _doc
