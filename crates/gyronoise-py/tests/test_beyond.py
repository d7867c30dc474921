"""The spectrum, davar, the planner and the loss: each dict is the CLI's `--json`
document (the library's one builder, gyronoise::json), but for the `source` the CLI read."""

import json
import subprocess

import numpy as np
import pytest

import gyronoise
from conftest import REPO

RUN = REPO / "examples" / "sweep" / "exp1_0p5.txt"


def cli_json(cli, *args):
    r = subprocess.run([cli, *map(str, args), "--json"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    d.pop("source", None)
    return d


def white_file(tmp_path, n=40_000, seed=3, sine=0.0):
    rng = np.random.default_rng(seed)
    y = rng.normal(0.0, 1.0, n) + sine * np.sin(2 * np.pi * 0.05 * np.arange(n))
    p = tmp_path / "white.txt"
    p.write_text("".join(f"{float(v)!r}\n" for v in y))
    return p, y


def test_psd_matches_cli_json(cli, tmp_path):
    p, y = white_file(tmp_path, sine=0.5)
    j = cli_json(cli, "psd", p, "--tau0", "0.5", "--unit", "deg/h")
    d = gyronoise.psd(y, tau0=0.5, unit="deg/h")
    assert d == j
    assert d["noise_density"] is not None and d["noise_density"]["arw_deg_per_sqrt_h"] is not None
    # The sine of 0.05 cycles per sample at tau0 = 0.5 s: 0.1 Hz, amplitude 0.5 deg/h.
    assert any(abs(line["frequency_hz"] - 0.1) < 0.005 and abs(line["amplitude"] - 0.5) < 0.05
               for line in d["lines"]), d["lines"]
    # White rate noise of sigma 1 deg/h at 2 Hz: one-sided level 2 sigma^2 tau0 = 1.
    w = d["noise_density"]["psd"]
    assert w["low"] < 1.0 < w["high"] or abs(w["value"] - 1.0) < 0.1, w
    j2 = cli_json(cli, "psd", p, "--tau0", "0.5", "--unit", "deg/h", "--segment", "256", "--confidence", "0.9")
    assert gyronoise.psd(y, tau0=0.5, unit="deg/h", segment_len=256, confidence=0.9) == j2


def test_davar_matches_cli_json(cli, tmp_path):
    p, y = white_file(tmp_path, n=20_000)
    j = cli_json(cli, "davar", p, "--tau0", "1", "--unit", "deg/h")
    d = gyronoise.davar(y, tau0=1.0, unit="deg/h")
    assert d == j
    assert isinstance(d["stationary"], bool) and "warmup_end_s" in d
    j2 = cli_json(cli, "davar", p, "--tau0", "1", "--unit", "deg/h", "--window", "4000", "--step", "2000",
                  "--segments", "5", "--level", "0.01")
    assert gyronoise.davar(y, tau0=1.0, unit="deg/h", window=4000, step=2000, segments=5, level=0.01) == j2


def test_plan_matches_cli_json(cli, tmp_path):
    # From datasheet values.
    j = cli_json(cli, "plan", "--arw", "0.005", "--bias-instability", "0.01", "--rrw", "0.002", "--tau0", "0.01")
    d = gyronoise.plan(arw=0.005, bias_instability=0.01, rrw=0.002, tau0=0.01)
    assert d == j
    assert set(d["terms"]) == {"arw_deg_per_sqrt_h", "bias_instability_deg_per_h",
                               "rate_random_walk_deg_per_h_per_sqrt_h"}
    # From a record, fitted as `plan FILE` fits it.
    args = ["--input", "counts", "--scale-factor", "35328000"]
    j = cli_json(cli, "plan", RUN, *args, "--rel-error", "0.2")
    s = gyronoise.read(RUN, input="counts", scale_factor=35328000)
    assert gyronoise.plan(s, rel_error=0.2) == j
    # From a fit: the CLI's `--fit FIT.json` of the same record's `fit --json`.
    fit_json = tmp_path / "fit.json"
    r = subprocess.run([cli, "fit", str(RUN), *args, "--uncertainty", "independent", "--json", "-o", str(fit_json)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    j = cli_json(cli, "plan", "--fit", fit_json)
    f = gyronoise.fit(s, uncertainty="independent")
    assert gyronoise.plan(fit=f) == j


def test_plan_refuses_two_sources_and_bad_values():
    with pytest.raises(ValueError, match="exactly one"):
        gyronoise.plan(np.zeros(100), arw=0.1, tau0=1.0)
    with pytest.raises(ValueError, match="tau0"):
        gyronoise.plan(arw=0.1)
    with pytest.raises(ValueError, match="rel_error"):
        gyronoise.plan(arw=0.1, tau0=1.0, rel_error=1.5)
    with pytest.raises(ValueError, match="model"):
        gyronoise.plan(arw=-0.1, tau0=1.0)


def test_loss_matches_cli_json_and_the_paper(cli):
    cav = ["--k4", "1.38e5", "--length-m", "0.26", "--wavelength-nm", "632.5"]
    kw = dict(k4=1.38e5, length_m=0.26, wavelength_nm=632.5)
    j = cli_json(cli, "theory", "loss", "--b1", "1.313", "--b1-stderr", "0.1", *cav)
    d = gyronoise.loss(1.313, b1_stderr=0.1, **kw)
    assert d == j
    # The paper's gyro 1: b1 = 1.313e-8 deg^2/h W gives Gamma = 0.001.
    assert abs(d["gamma"]["value"] - 1e-3) < 1e-5
    assert d["gamma"]["low"] < d["gamma"]["value"] < d["gamma"]["high"]
    j = cli_json(cli, "theory", "loss", "--target-arw", "2.56e-4", "--power-w", "0.2", *cav)
    d = gyronoise.loss(target_arw=2.56e-4, power_w=0.2, **kw)
    assert d == j and abs(d["target"]["loss_for_target"] - 1e-3) < 2e-5
    with pytest.raises(ValueError, match="invalid k4"):
        gyronoise.loss(1.3, k4=-1.0, length_m=0.26, wavelength_nm=632.5)
    with pytest.raises(ValueError, match="b1"):
        gyronoise.loss(**kw)


def test_davar_refuses_bad_options_by_keyword():
    y = np.random.default_rng(1).normal(size=4000)
    with pytest.raises(ValueError, match="invalid segments = 1"):
        gyronoise.davar(y, segments=1)
    with pytest.raises(ValueError, match="invalid level = 1.5"):
        gyronoise.davar(y, level=1.5)
    with pytest.raises(ValueError, match="invalid window = -3"):
        gyronoise.davar(y, window=-3.0)
