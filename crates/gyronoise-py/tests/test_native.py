"""The native API against the CLI's JSON (the built `gyronoise` binary)."""

import json
import subprocess

import numpy as np
import pytest

import gyronoise
from conftest import DATA, REPO

PHASE_DAT = DATA / "phasedat" / "PHASE.DAT"


def cli_json(cli, *args):
    r = subprocess.run([cli, *map(str, args), "--json"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def opt(points, key, default=np.nan):
    return np.array([p.get(key, default) if p.get(key) is not None else default for p in points], dtype=float)


@pytest.mark.parametrize("estimator", ["oavar", "mdev", "hdev", "totdev", "theo1", "mtie", "classical"])
def test_allan_matches_cli_json(cli, estimator):
    j = cli_json(cli, "allan", PHASE_DAT, "--input", "angle", "--unit", "none",
                 "--estimator", estimator, "--taus", "octave", "--confidence", "0.9")
    s = gyronoise.read(PHASE_DAT, input="angle", unit="none")
    r = gyronoise.allan(s, estimator=estimator, taus="octave", confidence=0.9)
    pts = j["points"]
    assert r.estimator == j["estimator"] and r.n_samples == j["n_samples"] == 1000
    assert len(r) == len(pts) > 3
    np.testing.assert_array_equal(r.m, [p["m"] for p in pts])
    np.testing.assert_array_equal(r.tau, [p["tau_s"] for p in pts])
    np.testing.assert_array_equal(r.variance, [p["variance"] for p in pts])
    np.testing.assert_array_equal(r.dev, [p["deviation"] for p in pts])
    np.testing.assert_array_equal(r.n, [p["n_terms"] for p in pts])
    for key, ours in (("edf", r.edf), ("alpha", r.alpha), ("ci_low", r.ci_low), ("ci_high", r.ci_high)):
        np.testing.assert_array_equal(ours, opt(pts, key), err_msg=key)
    if estimator in ("oavar", "mdev", "hdev", "totdev", "theo1"):
        assert np.isfinite(r.ci_low).all() and (r.ci_low < r.dev).all() and (r.dev < r.ci_high).all()
    # The same samples from memory give the same curve.
    x = np.loadtxt(PHASE_DAT)
    r2 = gyronoise.allan(x, input="angle", unit="none", estimator=estimator, confidence=0.9)
    np.testing.assert_array_equal(r2.dev, r.dev)
    np.testing.assert_array_equal(r2.ci_high, r.ci_high)
    assert "AllanResult" in repr(r) and "<table>" in r._repr_html_()


def test_allan_rate_units_and_tau_list(cli, tmp_path):
    y = gyronoise.simulate(5000, tau0=0.01, arw=0.2, rrw=0.5, seed=5)
    p = tmp_path / "rate.txt"
    np.savetxt(p, y, fmt="%.17g")
    j = cli_json(cli, "allan", p, "--tau0", "0.01", "--unit", "deg/h", "--taus", "0.01,0.05,0.3,2")
    r = gyronoise.allan(y, tau0=0.01, unit="deg/h", taus=[0.01, 0.05, 0.3, 2])
    np.testing.assert_array_equal(r.dev, [q["deviation"] for q in j["points"]])
    np.testing.assert_array_equal(r.ci_low, [q["ci_low"] for q in j["points"]])
    # deg/s in, deg/h out.
    r3 = gyronoise.allan(y / 3600.0, tau0=0.01, unit="deg/s", taus=[0.01, 0.05, 0.3, 2])
    np.testing.assert_allclose(r3.dev, r.dev, rtol=1e-12)


def test_gaps_only_for_oavar(cli):
    y = np.cumsum(np.ones(50))
    x = gyronoise.read(DATA / "gradev" / "y_gap.dat", input="angle", unit="none", allow_gaps=True)
    assert x.n_missing > 0
    r = gyronoise.allan(x, estimator="oavar")
    assert len(r) > 5 and np.isnan(r.ci_low).all()
    with pytest.raises(ValueError, match="mdev does not accept gaps"):
        gyronoise.allan(x, estimator="mdev")
    assert len(y) == 50


def test_fit_matches_cli_json(cli):
    src = REPO / "examples" / "sweep" / "exp1_0p5.txt"
    args = ["fit", src, "--input", "counts", "--scale-factor", "35328000", "--uncertainty", "independent"]
    j = cli_json(cli, *args)
    s = gyronoise.read(src, input="counts", scale_factor=35328000)
    f = gyronoise.fit(s, uncertainty="independent")
    for name in ("a0", "a1", "a2", "a3", "a4"):
        c, jc = f.coefficients[name], j["coefficients"][name]
        assert c.value == jc["value"] and c.stderr == jc["stderr"], name
        assert c.resolved == jc["resolved"] and c.at_bound == jc["at_bound"] and c.fixed == jc["fixed"]
    for key, t in j["terms"].items():
        assert f.terms[key] == t, key
    # The whole document is the CLI's, but for the warnings' spelling (keywords here,
    # flags there).
    assert {k: v for k, v in f.json.items() if k != "warnings"} == {k: v for k, v in j.items() if k != "warnings"}
    assert f.reduced_chi2 == j["reduced_chi2"] and f.warnings == j["warnings"]
    assert f.n_points == j["n_points"] and list(f.tau_range_s) == j["tau_range_s"]
    assert list(f.a1_1e8_deg2_per_h) == [j["a1_1e8_deg2_per_h"]["value"], j["a1_1e8_deg2_per_h"]["stderr"]]
    # predict is the model of the fit: sigma^2 at the fitted taus is near the curve.
    tau = f.curve.tau[(f.curve.tau >= f.tau_range_s[0]) & (f.curve.tau <= f.tau_range_s[1])]
    v = f.predict(tau)
    assert v.shape == tau.shape and np.all(v > 0)
    assert "FitResult" in repr(f) and "<table>" in f._repr_html_()
    rows = {line.split()[0]: line for line in repr(f).splitlines()[2:7]}
    assert "angle random walk" in rows["a1"] and "bias instability" in rows["a0"]
    assert "rate random walk" in rows["a3"] and "rate ramp" in rows["a4"]


def test_fit_bootstrap_matches_cli_json(cli):
    src = REPO / "examples" / "sweep" / "exp1_0p5.txt"
    j = cli_json(cli, "fit", src, "--input", "counts", "--scale-factor", "35328000",
                 "--bootstrap-replicates", "30")
    f = gyronoise.fit(gyronoise.read(src, input="counts", scale_factor=35328000), bootstrap_replicates=30)
    for name in ("a0", "a1", "a2", "a3", "a4"):
        assert f.coefficients[name].stderr == j["coefficients"][name]["stderr"], name
    assert f.uncertainty_method == j["uncertainty_method"]


def test_sweep_matches_cli_json(cli):
    table = REPO / "examples" / "gyro1-table1.csv"
    j = cli_json(cli, "sweep", table)
    r = gyronoise.sweep(table)
    camps = j["campaigns"]
    assert len(r.campaigns) == len(camps) > 0
    for c, jc in zip(r.campaigns, camps):
        for key in ("b0", "b0_stderr", "b1", "b1_stderr", "r_squared"):
            assert c[key] == jc[key], key
    # The same table as columns.
    import csv

    rows = [row for row in csv.reader(l for l in table.read_text().splitlines() if not l.startswith("#"))]
    head, body = rows[0], rows[1:]
    cols = {h: [r_[i] for r_ in body] for i, h in enumerate(head)}
    r2 = gyronoise.sweep(cols)
    assert [c["b0"] for c in r2.campaigns] == [c["b0"] for c in r.campaigns]
    assert "SweepResult" in repr(r) and "<table>" in r._repr_html_()


def test_sweep_manifest_matches_cli_json(cli):
    manifest = REPO / "examples" / "sweep" / "manifest.toml"
    j = cli_json(cli, "sweep", manifest, "--uncertainty", "independent")
    r = gyronoise.sweep(manifest, uncertainty="independent")
    assert [c["b0"] for c in r.campaigns] == [c["b0"] for c in j["campaigns"]]
    assert [c["b1"] for c in r.campaigns] == [c["b1"] for c in j["campaigns"]]
    assert r.runs is not None and len(r.runs) == sum(len(c["runs"]) for c in j["campaigns"])


def test_simulate_matches_cli(cli, tmp_path):
    out = tmp_path / "sim.txt"
    args = ["simulate", "run", "--out", out, "--arw", "0.01", "--rrw", "0.002",
            "--samples", "3000", "--seed", "9", "--output", "counts"]
    r = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    theirs = np.loadtxt(out, comments="#", dtype=np.int64)
    ours = gyronoise.simulate(3000, arw=0.01, rrw=0.002, seed=9, output="counts")
    assert ours.dtype == np.int64
    np.testing.assert_array_equal(ours, theirs)
    rate = gyronoise.simulate(3000, arw=0.01, rrw=0.002, seed=9)
    assert rate.dtype == np.float64 and rate.shape == (3000,)


def test_series_object():
    s = gyronoise.series([1.0, 2.0, 3.0, 4.0], tau0=0.5)
    assert len(s) == 4 and s.tau0 == 0.5 and s.unit == "deg/h" and s.n_missing == 0
    np.testing.assert_allclose(s.rate(), [1, 2, 3, 4])
    np.testing.assert_allclose(s.phase(), [0, 0.5, 1.5, 3.0, 5.0])
    assert "Series(" in repr(s)


def test_the_gil_is_released_during_computation():
    # A computation of about a second in a thread: the main thread keeps running Python
    # meanwhile only if the extension released the GIL (a held GIL blocks it for the
    # whole call, leaving a handful of iterations at most).
    import threading
    import time

    x = np.cumsum(np.random.default_rng(4).standard_normal(12000))
    out = {}

    def work():
        t0 = time.perf_counter()
        out["r"] = gyronoise.totdev(x, taus="all")
        out["s"] = time.perf_counter() - t0

    t = threading.Thread(target=work)
    t.start()
    ticks = 0
    while t.is_alive():
        time.sleep(0.001)
        ticks += 1
    t.join()
    assert len(out["r"][0]) > 5000
    if out["s"] < 0.2:
        pytest.skip(f"the computation took only {out['s']:.3f} s: too short to tell")
    assert ticks >= 20, f"{ticks} main-thread iterations during a {out['s']:.2f} s call"
