"""Bad input raises ValueError / OSError with the CLI's messages; no panic escapes."""

import subprocess

import numpy as np
import pytest

import gyronoise
from conftest import DATA


def cli_error(cli, *args):
    r = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 2, (r.returncode, r.stderr)
    prefix = "gyronoise: error: "
    # Warnings (such as an assumed tau0) may come before the one error line.
    errors = [line for line in r.stderr.splitlines() if line.startswith(prefix)]
    assert len(errors) == 1, r.stderr
    return r.stderr[r.stderr.index(prefix) + len(prefix):].strip()


def test_unknown_estimator_is_refused_naming_the_value(cli):
    # The CLI's --estimator is a closed choice: its parser refuses the value and lists
    # the estimators (exit 2); the package names its keyword and the value.
    r = subprocess.run([cli, "allan", str(DATA / "phasedat" / "PHASE.DAT"),
                        "--estimator", "theo2"], capture_output=True, text=True)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "'theo2'" in r.stderr and "--estimator" in r.stderr, r.stderr
    assert "oavar" in r.stderr and "theo1" in r.stderr, r.stderr
    with pytest.raises(ValueError) as e:
        gyronoise.allan(np.ones(100), estimator="theo2")
    assert str(e.value).startswith("invalid estimator = theo2"), str(e.value)


def test_bad_taus_and_confidence_have_the_cli_messages(cli):
    f = DATA / "phasedat" / "PHASE.DAT"
    x = gyronoise.read(f)
    for flag, value, kw in (("--taus", "fortnightly", {"taus": "fortnightly"}),
                            ("--taus", "1.5", {"taus": [1.5]}),
                            ("--confidence", "1.5", {"confidence": 1.5})):
        msg = cli_error(cli, "allan", f, flag, value)
        with pytest.raises(ValueError) as e:
            gyronoise.allan(x, **kw)
        # The same message, naming the keyword where the CLI names its flag.
        assert f"invalid {flag} = " in msg, msg
        assert str(e.value) == msg.replace(f"invalid {flag} = ", f"invalid {flag[2:]} = ", 1), flag


def test_bad_file_line_names_line_and_column(cli, tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("t,rate\n0,1.0\n1,abc\n2,3.0\n")
    msg = cli_error(cli, "allan", p, "--column", "rate")
    with pytest.raises(ValueError) as e:
        gyronoise.read(p, column="rate")
    assert str(e.value) == msg
    assert ":3: column 2" in msg


def test_missing_file_is_oserror(cli, tmp_path):
    p = tmp_path / "nope.txt"
    msg = cli_error(cli, "allan", p)
    with pytest.raises(FileNotFoundError) as e:
        gyronoise.read(p)
    # The CLI prints the error's source chain after it (anyhow's "{:#}"), which repeats
    # the OS message; the library's message is the start of that line.
    assert isinstance(e.value, OSError) and msg.startswith(str(e.value))
    assert str(p) in str(e.value) and "No such file" in str(e.value)


def test_non_finite_samples():
    with pytest.raises(ValueError, match=r"invalid data = \[2\] = inf"):
        gyronoise.allan([1.0, 2.0, np.inf, 3.0])
    with pytest.raises(ValueError, match=r"\[1\] = NaN"):
        gyronoise.allan([1.0, np.nan, 2.0, 3.0], estimator="mdev")
    with pytest.raises(ValueError, match=r"invalid data = \[2\] = NaN"):
        gyronoise.oadev([0.0, 1.0, np.nan, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"invalid data = \[3\] = inf"):
        gyronoise.mdev([0.0, 1.0, 2.0, np.inf, 3.0], data_type="freq")
    # Leading and trailing NaN of frequency data are trimmed, as allantools trims them.
    y = np.random.default_rng(2).standard_normal(200)
    padded = np.concatenate(([np.nan, np.nan], y, [np.nan]))
    np.testing.assert_array_equal(gyronoise.oadev(padded, data_type="freq")[1],
                                  gyronoise.oadev(y, data_type="freq")[1])


def test_compat_argument_errors():
    x = np.cumsum(np.ones(100))
    with pytest.raises(ValueError, match="data_type"):
        gyronoise.oadev(x, data_type="frequency")
    with pytest.raises(ValueError, match="rate"):
        gyronoise.oadev(x, rate=0.0)
    with pytest.raises(ValueError, match="taus"):
        gyronoise.oadev(x, taus="weekly")
    with pytest.raises(ValueError, match="1-D"):
        gyronoise.oadev(np.ones((10, 10)))


def test_too_few_samples_and_bad_parameters():
    with pytest.raises(ValueError, match="too few samples"):
        gyronoise.allan([1.0, 2.0], estimator="hdev")
    with pytest.raises(ValueError, match="invalid tau0 "):
        gyronoise.allan(np.ones(100), tau0=-1.0)
    with pytest.raises(ValueError, match="scale_factor"):
        gyronoise.series(np.ones(10), input="counts")
    with pytest.raises(ValueError, match="invalid estimator"):
        gyronoise.fit(np.ones(100), estimator="mdev")
    with pytest.raises(ValueError, match="invalid arw "):
        gyronoise.simulate(100, arw=-1.0)
    with pytest.raises(ValueError, match="same length"):
        gyronoise.sweep(campaign=["a", "b"], current_ma=[1.0], intensity=[1.0, 2.0], a1=[1.0, 2.0])


def test_a_panic_becomes_runtime_error():
    from gyronoise import _native

    for on_worker in (False, True):
        with pytest.raises(RuntimeError, match="internal error in gyronoise.*deliberate test panic"):
            _native._panic_for_test(on_worker)
    # The interpreter and the module still work afterwards.
    assert len(gyronoise.oadev(np.cumsum(np.ones(100)))[0]) > 0
