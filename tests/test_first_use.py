"""The notice while a numba kernel compiles on its first use (biomech.first_use), with a real
numba dispatcher: printed (to a terminal) when the first call outlasts the delay, not once the
kernel has run, not for a first call that returns quickly, not when standard error is not a
terminal (the captured stderr of these tests; the CLI's one-line errors stay one line)."""

import time

from numba import njit

from biomech import first_use


def fresh_kernel():
    @njit
    def add_one(x):
        return x + 1.0

    return add_one


def test_a_long_first_call_prints_what_is_compiled(capsys, monkeypatch):
    monkeypatch.setattr(first_use, "NOTICE_AFTER_S", 0.05)
    monkeypatch.setattr(first_use, "_interactive", lambda: True)
    kernel = fresh_kernel()
    with first_use.compiling("the test kernels", kernel):
        time.sleep(0.3)  # (a compilation taking longer than the delay)
        assert kernel(1.0) == 2.0
    err = capsys.readouterr().err
    assert err == (
        "biomech: compiling the test kernels (numba; first run only, cached on disk "
        "afterwards) ...\n"
    )


def test_no_notice_once_compiled_or_when_quick(capsys, monkeypatch):
    monkeypatch.setattr(first_use, "NOTICE_AFTER_S", 0.2)
    monkeypatch.setattr(first_use, "_interactive", lambda: True)
    kernel = fresh_kernel()
    with first_use.compiling("the test kernels", kernel):
        pass  # a first call that returns before the delay (a kernel loaded from the cache)
    time.sleep(0.3)
    kernel(1.0)
    monkeypatch.setattr(first_use, "NOTICE_AFTER_S", 0.0)
    with first_use.compiling("the test kernels", kernel):
        time.sleep(0.1)  # compiled already: no timer at all
    assert capsys.readouterr().err == ""


def test_no_notice_when_stderr_is_not_a_terminal(capsys, monkeypatch):
    monkeypatch.setattr(first_use, "NOTICE_AFTER_S", 0.0)
    assert not first_use._interactive()  # (pytest's captured stderr)
    kernel = fresh_kernel()
    with first_use.compiling("the test kernels", kernel):
        time.sleep(0.1)
    assert capsys.readouterr().err == ""
