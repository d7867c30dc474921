"""An allantools script as its users write them (README-style calls): every function
gyronoise mirrors, positional and keyword arguments, phase and frequency data, grid
names and tau arrays. It prints one JSON object of all results on standard output.

The test runs it as it is, and again with its import line replaced by
``import gyronoise as allantools``; the two outputs must agree."""

import json
import sys

import numpy as np
import allantools

rng = np.random.default_rng(2024)
rate = 10.0  # Hz
y = rng.standard_normal(2000) * 1e-11 + 1e-9  # fractional frequency, with an offset
x = np.concatenate(([0.0], np.cumsum(y - y.mean()) / rate))  # phase, s

out = {}

# README usage: a tau array, frequency data.
t = np.logspace(0, 3, 50)
(t2, ad, ade, adn) = allantools.oadev(y, rate=rate, data_type="freq", taus=t)
out["oadev_logspace"] = [t2.tolist(), ad.tolist(), ade.tolist(), adn.tolist()]

# Positional rate, phase data (the default data_type).
out["adev_pos"] = [v.tolist() for v in allantools.adev(x, rate)]
out["mdev_oct"] = [v.tolist() for v in allantools.mdev(x, rate, "phase", "octave")]
out["tdev_dec"] = [v.tolist() for v in allantools.tdev(y, rate=rate, data_type="freq", taus="decade")]
out["hdev_all"] = [v.tolist() for v in allantools.hdev(x[:400], rate=rate, taus="all")]
out["ohdev"] = [v.tolist() for v in allantools.ohdev(x, rate=rate)]
out["totdev"] = [v.tolist() for v in allantools.totdev(y, rate=rate, data_type="freq")]
short = x[:300]
out["mtotdev"] = [v.tolist() for v in allantools.mtotdev(short, rate=rate, taus="octave")]
out["ttotdev"] = [v.tolist() for v in allantools.ttotdev(short, rate=rate)]
out["htotdev"] = [v.tolist() for v in allantools.htotdev(short[:200], rate=rate, taus=[0.1, 0.2, 0.4, 0.8])]
out["theo1"] = [v.tolist() for v in allantools.theo1(short, rate=rate, taus="octave")]
out["mtie"] = [v.tolist() for v in allantools.mtie(x, rate=rate)]
out["tierms"] = [v.tolist() for v in allantools.tierms(x, rate=rate, taus=[0.1, 1.0, 10.0])]

# A common loop over functions by name.
for name in ["oadev", "mdev", "hdev"]:
    f = getattr(allantools, name)
    taus, devs, errs, ns = f(y, rate=rate, data_type="freq", taus="octave")
    out["loop_" + name] = [float(np.sum(devs)), float(np.sum(errs)), int(np.sum(ns))]

json.dump(out, sys.stdout)
