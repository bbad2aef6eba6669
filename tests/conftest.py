"""Settings for the whole test suite.

``STRAPDOWN_COMPILE_NOTICE=0``: the first numba compile of a process prints a one-line note
to stderr (:mod:`strapdown._jit`); with a cold kernel cache it would land in the stderr
of whichever in-process CLI test compiles first, and those tests compare stderr exactly. Set
at import, before any test module imports strapdown; subprocesses inherit it (the test of the
note itself removes it from the child's environment).
"""
import os

os.environ["STRAPDOWN_COMPILE_NOTICE"] = "0"
