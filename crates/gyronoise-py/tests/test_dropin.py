"""An allantools script runs unchanged on gyronoise: `import gyronoise as allantools`."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

SCRIPT = Path(__file__).parent / "scripts" / "allantools_script.py"


def run(src: str, tmp_path: Path, name: str) -> dict:
    p = tmp_path / name
    p.write_text(src)
    r = subprocess.run([sys.executable, str(p)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_allantools_script_runs_unchanged(tmp_path):
    src = SCRIPT.read_text()
    assert src.count("import allantools\n") == 1
    swapped = src.replace("import allantools\n", "import gyronoise as allantools\n")
    theirs = run(src, tmp_path, "with_allantools.py")
    ours = run(swapped, tmp_path, "with_gyronoise.py")
    assert ours.keys() == theirs.keys()
    for key in theirs:
        a, b = ours[key], theirs[key]
        if key.startswith("loop_"):
            np.testing.assert_allclose(a[:2], b[:2], rtol=1e-10, err_msg=key)
            assert a[2] == b[2], key
            continue
        assert len(a) == len(b) == 4, key
        for k, (u, v) in enumerate(zip(a, b)):
            assert len(u) == len(v), f"{key}[{k}]: {len(u)} vs {len(v)} points"
            assert len(u) > 0, key
            np.testing.assert_allclose(u, v, rtol=1e-10, atol=0, err_msg=f"{key}[{k}]")
