"""gyronoise: gyro and clock noise analysis.

- The Allan variance family with confidence intervals (:func:`allan`), the IEEE
  noise-model fit with a standard error and a resolved flag on every term (:func:`fit`),
  the a1 = b0 + b1/P split of a ring laser gyro sweep (:func:`sweep`), a seeded
  simulator (:func:`simulate`) and the file reader (:func:`read`); the spectrum
  (:func:`psd`), the dynamic Allan deviation and stationarity (:func:`davar`), the test
  planner (:func:`plan`) and the cavity loss (:func:`loss`): the CLI's commands.
- allantools-compatible functions (``oadev``, ``adev``, ``mdev``, ``tdev``, ``hdev``,
  ``ohdev``, ``totdev``, ``mtotdev``, ``ttotdev``, ``htotdev``, ``theo1``, ``mtie``,
  ``tierms``): ``import gyronoise as allantools`` runs an allantools script unchanged for
  these calls, with the same ``(taus, devs, errs, ns)``.

The computations run in Rust with the GIL released; contiguous float64 arrays are read
in place. Library errors raise ``ValueError`` (``OSError`` for files) with the CLI's
messages.
"""

from ._native import Series, __version__
from ._api import (
    DEFAULT_CONFIDENCE,
    AllanResult,
    Coefficient,
    FitResult,
    SweepResult,
    allan,
    davar,
    fit,
    loss,
    plan,
    psd,
    read,
    series,
    simulate,
    sweep,
)
from ._compat import (
    adev,
    hdev,
    htotdev,
    mdev,
    mtie,
    mtotdev,
    oadev,
    ohdev,
    tdev,
    theo1,
    tierms,
    totdev,
    ttotdev,
)

__all__ = [
    "Series",
    "AllanResult",
    "FitResult",
    "Coefficient",
    "SweepResult",
    "DEFAULT_CONFIDENCE",
    "allan",
    "fit",
    "read",
    "series",
    "simulate",
    "sweep",
    "psd",
    "davar",
    "plan",
    "loss",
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
    "__version__",
]
