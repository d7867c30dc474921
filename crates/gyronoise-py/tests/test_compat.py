"""The allantools-compatible functions against allantools itself, to 1e-10."""

import numpy as np
import pytest

import allantools
import gyronoise
from conftest import DATA, load_column

FAST = ["oadev", "adev", "mdev", "tdev", "hdev", "ohdev", "totdev", "mtie", "tierms"]
# allantools sums these term by term in Python: short series and short grids keep the
# suite fast.
SLOW = ["mtotdev", "ttotdev", "htotdev", "theo1"]
ALL = FAST + SLOW

RTOL = 1e-10


def assert_same(name, ours, theirs, rtol=RTOL):
    t1, d1, e1, n1 = ours
    t2, d2, e2, n2 = (np.asarray(v, dtype=float) for v in theirs)
    assert len(t1) == len(t2), f"{name}: taus {t1} vs allantools {t2}"
    np.testing.assert_allclose(t1, t2, rtol=1e-15, err_msg=f"{name} taus")
    np.testing.assert_array_equal(n1, n2, err_msg=f"{name} ns")
    np.testing.assert_allclose(d1, d2, rtol=rtol, atol=0, err_msg=f"{name} devs")
    np.testing.assert_allclose(e1, e2, rtol=rtol, atol=0, err_msg=f"{name} errs")
    for v in ours:
        assert isinstance(v, np.ndarray) and v.dtype == np.float64


def both(name, data, **kw):
    return getattr(gyronoise, name)(data, **kw), getattr(allantools, name)(data, **kw)


@pytest.mark.parametrize("name", FAST)
@pytest.mark.parametrize("data_type", ["phase", "freq"])
@pytest.mark.parametrize("taus", [None, "octave", "decade", "all", "log10"])
def test_random_data_every_grid(name, data_type, taus):
    rng = np.random.default_rng(7)
    n = 600 if taus == "all" else 3001
    y = rng.standard_normal(n)
    if data_type == "phase":
        y = np.cumsum(y) * 1e-9  # white FM phase, in seconds
    ours, theirs = both(name, y, rate=2.0, data_type=data_type, taus=taus)
    assert len(ours[0]) > 0
    assert_same(name, ours, theirs)


@pytest.mark.parametrize("name", SLOW)
@pytest.mark.parametrize("data_type", ["phase", "freq"])
def test_random_data_slow_estimators(name, data_type):
    rng = np.random.default_rng(11)
    y = rng.standard_normal(257 if name == "htotdev" else 401)
    if data_type == "phase":
        y = np.cumsum(y)
    taus = "octave" if name != "htotdev" else [1, 2, 3, 4, 8, 16, 33]
    ours, theirs = both(name, y, rate=1.0, data_type=data_type, taus=taus)
    assert len(ours[0]) > 3
    assert_same(name, ours, theirs)


@pytest.mark.parametrize("name", ALL)
def test_tau_arrays_round_to_whole_samples(name):
    # Unsorted, duplicated, off-grid and out-of-range taus: rounded to m = round(tau *
    # rate), sorted, unique, unreachable ones dropped, as allantools does.
    rng = np.random.default_rng(3)
    y = np.cumsum(rng.standard_normal(300))
    taus = np.array([8.2, 0.9, 2.0, 2.1, 3.6, 0.1, 40.0, 1e6, 5.0])
    ours, theirs = both(name, y, rate=0.5, data_type="phase", taus=taus)
    assert_same(name, ours, theirs)


@pytest.mark.parametrize("name", ALL)
def test_reference_phase_dat(name):
    # Stable32's PHASE.DAT (1001 phase points); htotdev's octave grid is long in
    # allantools, so it stops at m = 64.
    x = load_column(DATA / "phasedat" / "PHASE.DAT")
    taus = [1, 2, 4, 8, 16, 32, 64] if name == "htotdev" else "octave"
    ours, theirs = both(name, x, rate=1.0, data_type="phase", taus=taus)
    assert_same(name, ours, theirs)


@pytest.mark.parametrize("name", FAST)
def test_reference_pink_frequency(name):
    y = load_column(DATA / "pink_frequency" / "pink_frequency.txt")
    ours, theirs = both(name, y, rate=1 / 42.0, data_type="freq", taus="decade")
    assert_same(name, ours, theirs)


@pytest.mark.parametrize("name", FAST)
def test_reference_ocxo_frequency(name):
    f = load_column(DATA / "ocxo" / "ocxo_frequency.txt")
    y = (f - 1e7) / 1e7
    ours, theirs = both(name, y, rate=1.0, data_type="freq", taus="octave")
    assert_same(name, ours, theirs)


@pytest.mark.parametrize("name", ["oadev", "mdev", "ohdev", "totdev", "tierms"])
def test_reference_time_interval_counter(name):
    x = load_column(DATA / "Keysight53230A_ti_noise_floor" / "tic_phase.txt")
    ours, theirs = both(name, x, rate=1.0, data_type="phase", taus="octave")
    assert_same(name, ours, theirs)


@pytest.mark.parametrize("name", ["oadev", "adev", "mdev", "hdev"])
def test_reference_gps(name):
    x = load_column(DATA / "gps" / "gps_1pps_phase_data.txt.gz")
    ours, theirs = both(name, x, rate=1.0, data_type="phase", taus="decade")
    assert_same(name, ours, theirs)


def test_shared_refdata_copy_is_the_tested_one():
    # The shared reference data and the crate's copy are the same files.
    import hashlib
    from pathlib import Path

    shared = Path("/work/shared/refdata/allantools/phasedat/PHASE.DAT")
    if not shared.exists():
        pytest.skip("shared/ not beside this checkout")
    ours = DATA / "phasedat" / "PHASE.DAT"
    assert hashlib.sha256(shared.read_bytes()).digest() == hashlib.sha256(ours.read_bytes()).digest()


def test_theo1_is_reported_at_m_tau0_like_allantools():
    x = load_column(DATA / "phasedat" / "PHASE.DAT")
    t, d, e, n = gyronoise.theo1(x, rate=2.0, taus="octave")
    assert np.all(t * 2.0 == np.round(t * 2.0)) and np.all((t * 2.0) % 2 == 0)
    # The native API reports the effective 0.75 m tau0 for the same values.
    r = gyronoise.allan(x, tau0=0.5, input="angle", unit="none", estimator="theo1", taus="octave")
    np.testing.assert_allclose(r.tau, 0.75 * r.m * 0.5)
    common = np.intersect1d(r.m, np.round(t * 2.0))
    assert len(common) > 3


def test_no_tau_left_raises_like_allantools():
    x = np.cumsum(np.ones(10))
    with pytest.raises(UserWarning):
        allantools.oadev(x, taus=[100.0])
    for exc in (UserWarning, ValueError):
        with pytest.raises(exc, match="no tau left"):
            gyronoise.oadev(x, taus=[100.0])


def test_contiguous_float64_input_is_not_copied_and_others_are_accepted():
    from gyronoise._compat import _as_f64

    x = np.cumsum(np.random.default_rng(1).standard_normal(1000))
    assert _as_f64(x) is x or np.shares_memory(_as_f64(x), x)
    ref = gyronoise.oadev(x)
    for other in (list(x), np.repeat(x, 2)[::2]):  # a list, a strided view
        np.testing.assert_array_equal(gyronoise.oadev(other)[1], ref[1])
    xi = np.round(x * 100).astype(np.int64)  # integers are converted
    np.testing.assert_array_equal(gyronoise.oadev(xi)[1], gyronoise.oadev(xi.astype(float))[1])


@pytest.mark.parametrize("name", SLOW)
@pytest.mark.parametrize("n", [47, 60])
def test_slow_estimators_on_every_tau(name, n):
    # The ends of each estimator's range (m up to N/3, Thêo1 up to N) as allantools has them.
    y = np.cumsum(np.random.default_rng(n).standard_normal(n))
    ours, theirs = both(name, y, rate=4.0, data_type="phase", taus="all")
    assert_same(name, ours, theirs)
