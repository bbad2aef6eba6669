"""The one-line note printed when the first numba kernel of a process is compiled.

(Private, layer 0 beside the shared kernels: the CLI calls :func:`install_compile_notice`
from its computing commands.)

The numerical kernels are ``numba.njit(cache=True)`` functions: the first run after an
install compiles them (about a minute of CPU) and stores the machine code in the cache,
later runs load it in a fraction of a second. Without a word, a newcomer takes the first
run for a hang; :func:`install_compile_notice` makes the first real compile of the process
print :data:`NOTICE` once to stderr.

numba fires its ``"numba:compile"`` event only when a dispatcher really compiles a
signature (``numba.core.dispatcher.Dispatcher.compile``), not when it loads one from the
cache, so a warm run says nothing. Setting the environment variable
``STRAPDOWN_COMPILE_NOTICE=0`` switches the note off (the test suite does, since its
in-process CLI tests compare stderr exactly).

This module imports numba only inside :func:`install_compile_notice`, which the computing
commands call before they import the kernels; ``--help`` never reaches it.
"""
from __future__ import annotations

import os
import sys

__all__ = ["NOTICE", "install_compile_notice"]

NOTICE = ("note: compiling numerical kernels once (about a minute); later runs start at once")
ENV_VAR = "STRAPDOWN_COMPILE_NOTICE"

_installed = False


def _enabled() -> bool:
    return os.environ.get(ENV_VAR, "1").strip().lower() not in ("0", "false", "no", "off")


def install_compile_notice() -> bool:
    """Make the first numba compile of this process print :data:`NOTICE` to stderr once.

    Idempotent; does nothing when ``STRAPDOWN_COMPILE_NOTICE=0``. The listener removes
    itself after the note, so later compiles cost nothing extra.

    Returns
    -------
    bool
        True if the listener is installed (now or by an earlier call).
    """
    global _installed
    if _installed:
        return True
    if not _enabled():
        return False
    from numba.core import event

    class _FirstCompile(event.Listener):
        """Prints the note at the start of the first compile, then unregisters."""

        def on_start(self, ev: event.Event) -> None:
            if self.done:
                return
            self.done = True
            print(NOTICE, file=sys.stderr, flush=True)

        def on_end(self, ev: event.Event) -> None:
            if self.done and not self.removed:
                self.removed = True
                event.unregister("numba:compile", self)

    listener = _FirstCompile()
    listener.done = False
    listener.removed = False
    event.register("numba:compile", listener)
    _installed = True
    return True
