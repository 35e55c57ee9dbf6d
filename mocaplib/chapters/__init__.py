"""One module per thesis chapter: the functions that build each chapter's figures and tables.

The notebook of chapter N calls the functions of ``chN``; each function registered with
:func:`mocaplib.outputs.output` is also re-run by the figure regression test.
"""

from . import appA, ch2, ch3, ch4, ch5, ch6, ch7  # noqa: F401
