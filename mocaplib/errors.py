"""Exceptions raised by mocaplib.

Every problem with an input file is reported as :class:`MocapFormatError`, a subclass of
:class:`ValueError`, whose message names the file, the line and what was expected. Nothing is
ever returned half-parsed: a reader either returns a complete object or raises. Lines are
counted from 1 and end at ``\n``, ``\r\n`` or ``\r`` only (see :mod:`mocaplib.asf`). A bad
parameter or array given to a function (``fps=0``, a frame range outside a motion) is an
:class:`InputError`, also a :class:`ValueError`.
"""

from __future__ import annotations

from os import PathLike

__all__ = ["MocaplibError", "MocapFormatError", "DataNotFoundError", "InputError"]


class MocaplibError(Exception):
    """Base class of every exception raised on purpose by mocaplib."""


class MocapFormatError(MocaplibError, ValueError):
    """A malformed ASF, AMC or label file.

    Parameters
    ----------
    path
        The file being read (``"<string>"`` when parsing text that has no file).
    line
        1-based line number of the offending line, or ``None`` when the problem concerns the
        file as a whole (for example an empty file).
    message
        What was found and what was expected.

    Attributes
    ----------
    path, line
        As given.
    reason
        ``message``; ``str(error)`` is ``"<path>, line <line>: <message>"``.
    """

    def __init__(self, path: str | PathLike[str], line: int | None, message: str) -> None:
        self.path = str(path)
        self.line = line
        self.reason = message
        where = f"{self.path}, line {line}" if line is not None else self.path
        super().__init__(f"{where}: {message}")


class DataNotFoundError(MocaplibError, FileNotFoundError):
    """A data file described in ``data_manifest/`` could not be found or fetched."""


class InputError(MocaplibError, ValueError):
    """An array or parameter given to an algorithm cannot be used (shape, range, degeneracy)."""
