"""A notice on standard error while numba compiles one of biomech's kernels on its first use.

biomech's compiled kernels (``numba.njit(cache=True)``: the muscle paths and wraps, the forward
chain, the rigid-body tree) are compiled the first time a process calls them without a copy in
numba's on-disk cache (after an install, or a change of their source): from seconds to about a
minute, during which a command would otherwise print nothing. :func:`compiling` wraps such a
call: when the kernel has not run yet in this process and the call is still going after
:data:`NOTICE_AFTER_S`, one line on standard error says what is being compiled, if standard
error is a terminal (as a progress bar: a log or a program reading it gets only the results and
the one-line errors). A call that loads the kernel from the cache returns well before that,
and prints nothing.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

#: seconds a first call may take before the notice is printed (loading a kernel from numba's
#: cache takes 0.1-1.2 s here; compiling one, 3-50 s)
NOTICE_AFTER_S = 3.0


def _interactive() -> bool:
    """Whether standard error is a terminal."""
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty and isatty())


def _notice(what: str) -> None:
    print(
        f"biomech: compiling {what} (numba; first run only, cached on disk afterwards) ...",
        file=sys.stderr,
        flush=True,
    )


@contextmanager
def compiling(what: str, kernel: Any) -> Iterator[None]:
    """Run the body (a call of the numba dispatcher ``kernel``); if ``kernel`` has no compiled
    signature yet and the body lasts more than :data:`NOTICE_AFTER_S`, print that ``what``
    (e.g. "the muscle path kernels") is being compiled (to a terminal only)."""
    if kernel.signatures or not _interactive():
        yield
        return
    timer = threading.Timer(NOTICE_AFTER_S, _notice, (what,))
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
