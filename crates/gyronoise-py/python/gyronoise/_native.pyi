"""Type stubs of the extension module (Rust, PyO3). The public API is in gyronoise."""

from typing import Any, Dict, List, Optional, Tuple, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Series",
    "series_from_samples",
    "read",
    "allan",
    "fit",
    "sweep_file",
    "sweep_table",
    "simulate",
    "evaluate",
    "freq_to_phase",
    "predict",
    "psd",
    "davar",
    "plan_series",
    "plan_model",
    "loss",
    "_panic_for_test",
    "TERMS",
    "DEFAULT_CONFIDENCE",
    "DEFAULT_REPLICATES",
    "DEFAULT_SEED",
    "DEFAULT_MAX_WORK",
    "K4_PULSES_PER_RAD",
    "__version__",
]

__version__: str
DEFAULT_CONFIDENCE: float
DEFAULT_REPLICATES: int
DEFAULT_SEED: int
DEFAULT_MAX_WORK: int
K4_PULSES_PER_RAD: float
# a0..a4: (coefficient, its unit, IEEE symbol, term name, JSON key, term unit)
TERMS: List[Tuple[str, str, str, str, str, str]]

# A PyO3 class: not subclassable.
@final
class Series:
    """One run: rate samples at interval tau0, held as the integrated angle."""

    @property
    def tau0(self) -> float: ...
    @property
    def n_samples(self) -> int: ...
    @property
    def n_missing(self) -> int: ...
    @property
    def unit(self) -> str: ...
    @property
    def source(self) -> str: ...
    def rate(self) -> npt.NDArray[np.float64]: ...
    def phase(self) -> npt.NDArray[np.float64]: ...
    def mean_rate(self) -> float: ...
    def __len__(self) -> int: ...

def series_from_samples(
    data: npt.NDArray[np.float64],
    tau0: float,
    input: str = ...,
    unit: Optional[str] = ...,
    scale_factor: Optional[float] = ...,
    allow_gaps: bool = ...,
) -> Series: ...
def read(
    path: str,
    format: str = ...,
    input: str = ...,
    unit: Optional[str] = ...,
    scale_factor: Optional[float] = ...,
    tau0: float = ...,
    column: str = ...,
    allow_gaps: bool = ...,
) -> Series: ...
def allan(
    series: Series,
    estimator: str = ...,
    taus: str = ...,
    confidence: float = ...,
    bias_correction: bool = ...,
    outliers: str = ...,
) -> Dict[str, Any]: ...
def fit(
    series: Series,
    estimator: str = ...,
    taus: str = ...,
    weighting: str = ...,
    quantization: str = ...,
    nonneg: bool = ...,
    terms: str = ...,
    tau_min: Optional[float] = ...,
    tau_max: Optional[float] = ...,
    uncertainty: str = ...,
    bootstrap_replicates: int = ...,
    bootstrap_seed: int = ...,
    bootstrap_max_work: int = ...,
    outliers: str = ...,
) -> Tuple[str, Dict[str, Any]]: ...
def sweep_file(
    path: str,
    weight_by_a1: bool = ...,
    estimator: str = ...,
    taus: str = ...,
    weighting: str = ...,
    quantization: str = ...,
    nonneg: bool = ...,
    terms: str = ...,
    tau_min: Optional[float] = ...,
    tau_max: Optional[float] = ...,
    uncertainty: str = ...,
    bootstrap_replicates: int = ...,
    bootstrap_seed: int = ...,
    bootstrap_max_work: int = ...,
) -> str: ...
def sweep_table(
    campaign: List[str],
    current_ma: List[float],
    intensity: List[float],
    a1: List[float],
    a1_stderr: Optional[List[float]] = ...,
    weight_by_a1: bool = ...,
) -> str: ...
def simulate(
    n_samples: int,
    tau0: float = ...,
    arw: float = ...,
    bias_instability: float = ...,
    rrw: float = ...,
    ramp: float = ...,
    bias: float = ...,
    scale_factor: float = ...,
    resolution: int = ...,
    seed: int = ...,
    output: str = ...,
    b0: Optional[float] = ...,
    b1: Optional[float] = ...,
    intensity: Optional[float] = ...,
) -> npt.NDArray[Any]: ...
def evaluate(
    name: str, phase: npt.NDArray[np.float64], tau0: float, ms: List[int]
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.uint64]]: ...
def freq_to_phase(freq: npt.NDArray[np.float64], tau0: float) -> npt.NDArray[np.float64]: ...
def predict(fit_json: str, tau: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def psd(series: Series, segment_len: Optional[int] = ..., confidence: float = ...) -> str: ...
def davar(
    series: Series,
    window: Optional[float] = ...,
    step: Optional[float] = ...,
    segments: int = ...,
    level: float = ...,
) -> str: ...
def plan_series(series: Series, rel_error: float, confidence: float) -> str: ...
def plan_model(
    values: List[float], coefficients: bool, tau0: float, rel_error: float, confidence: float
) -> str: ...
def loss(
    k4: float,
    length_m: float,
    wavelength_nm: float,
    b1: Optional[float] = ...,
    b1_stderr: Optional[float] = ...,
    confidence: float = ...,
    modes: int = ...,
    target_arw: Optional[float] = ...,
    power_w: Optional[float] = ...,
    b0: Optional[float] = ...,
) -> str: ...
def _panic_for_test(on_worker: bool) -> None: ...
