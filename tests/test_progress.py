"""Progress bars: shown on a terminal or in a live kernel, never in recorded outputs."""

from __future__ import annotations

import io

from mocaplib import progress as progress_module
from mocaplib.progress import progress, progress_enabled


def test_switched_off_by_the_environment(monkeypatch):
    monkeypatch.setenv("MOCAPLIB_PROGRESS", "0")
    assert not progress_enabled()
    assert list(progress(range(3))) == [0, 1, 2]


def test_on_a_terminal_and_not_in_a_pipe(monkeypatch):
    monkeypatch.delenv("MOCAPLIB_PROGRESS", raising=False)
    monkeypatch.setattr(progress_module, "_in_jupyter_kernel", lambda: False)

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    terminal = Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    assert progress_enabled()
    assert list(progress(range(4), desc="fits")) == [0, 1, 2, 3]
    assert "fits" in terminal.getvalue()
    monkeypatch.setattr("sys.stderr", io.StringIO())
    assert not progress_enabled()


def test_in_a_live_kernel_unless_switched_off(monkeypatch):
    monkeypatch.delenv("MOCAPLIB_PROGRESS", raising=False)
    monkeypatch.setattr(progress_module, "_in_jupyter_kernel", lambda: True)
    assert progress_enabled()
    monkeypatch.setenv("MOCAPLIB_PROGRESS", "off")
    assert not progress_enabled()
    assert progress_enabled(True) and not progress_enabled(False)
