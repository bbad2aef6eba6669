"""The one-line note on the first numba compile of a process (:mod:`strapdown._jit`).

Each case runs a child Python with its own, initially empty ``NUMBA_CACHE_DIR``: a tiny
computing path (two small rotation kernels, so that two real compiles happen) must print
the note exactly once; the same path again with the now warm cache (loads, no compile)
must print nothing; ``STRAPDOWN_COMPILE_NOTICE=0`` silences it; importing the module does
not import numba (it is called on the way to a command, never from ``--help``).
"""
from __future__ import annotations

import os
import subprocess
import sys

from strapdown._jit import NOTICE

# a tiny computing path: the notice, then two kernels compiled (or loaded) and run
_PATH = (
    "from strapdown._jit import install_compile_notice\n"
    "install_compile_notice(); install_compile_notice()\n"
    "import numpy as np\n"
    "from strapdown._rotation_kernels import cross_nb, quat_mult_nb\n"
    "cross_nb(np.ones(3), np.arange(3.0))\n"
    "quat_mult_nb(np.ones(4), np.arange(4.0))\n"
    "print('done')\n"
)


def _run(code: str, cache_dir, notice: str | None = None) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "STRAPDOWN_COMPILE_NOTICE"}
    env["NUMBA_CACHE_DIR"] = str(cache_dir)
    if notice is not None:
        env["STRAPDOWN_COMPILE_NOTICE"] = notice
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, check=False,
                          text=True, timeout=120)


def test_note_once_on_first_compile_then_silent_with_warm_cache(tmp_path):
    cold = _run(_PATH, tmp_path / "cache")
    assert cold.returncode == 0, cold.stderr
    assert cold.stdout == "done\n"
    assert cold.stderr.count(NOTICE) == 1, cold.stderr
    assert cold.stderr.splitlines() == [NOTICE]
    assert "compiling numerical kernels" in NOTICE
    warm = _run(_PATH, tmp_path / "cache")
    assert warm.returncode == 0, warm.stderr
    assert warm.stdout == "done\n"
    assert warm.stderr == ""


def test_environment_variable_switches_the_note_off(tmp_path):
    off = _run(_PATH, tmp_path / "cache", notice="0")
    assert off.returncode == 0, off.stderr
    assert off.stdout == "done\n"
    assert off.stderr == ""


def test_import_does_not_import_numba(tmp_path):
    code = "import sys, strapdown._jit; print('numba' in sys.modules)"
    res = _run(code, tmp_path / "cache")
    assert res.returncode == 0, res.stderr
    assert res.stdout == "False\n"
