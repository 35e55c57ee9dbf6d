"""Execute the chapter notebooks in place with papermill (``make reproduce``).

All notebooks run from this one Python process (papermill's import cost is paid once), each in
the venv's ``python3`` kernel with ``notebooks/`` as working directory; outputs are kept and the
timestamps papermill writes into the metadata are removed, and the outputs of cells tagged
``volatile`` (running times, the git commit: see :mod:`mocaplib.about`) are cleared, so a rerun of
unchanged code on unchanged data leaves every notebook byte-identical.

Usage: ``python -m mocaplib.reproduce [NOTEBOOK ...]`` (default: every ``notebooks/*.ipynb``).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from .about import VOLATILE_TAG
from .data import PROJECT_ROOT

NOTEBOOKS_DIR = PROJECT_ROOT / "notebooks"

#: Metadata that papermill/jupyter write and that changes on every run (``widgets``: the state
#: of live ipywidgets panels, with random model ids).
_VOLATILE_NOTEBOOK_KEYS = ("papermill", "widgets")
_VOLATILE_CELL_KEYS = ("papermill", "execution")

#: nbval's tag for a cell that is run but whose output is not compared.
NBVAL_IGNORE_TAG = "nbval-ignore-output"


def strip_volatile_metadata(path: Path) -> None:
    """Remove run timestamps from a notebook's metadata and the outputs of ``volatile`` cells.

    Other outputs and execution counts stay (nbval compares them). A volatile cell keeps its
    execution count and gets nbval's ``nbval-ignore-output`` tag: nbval runs it and compares
    nothing.
    """
    notebook = json.loads(path.read_text(encoding="utf-8"))
    for key in _VOLATILE_NOTEBOOK_KEYS:
        notebook.get("metadata", {}).pop(key, None)
    for cell in notebook.get("cells", []):
        for key in _VOLATILE_CELL_KEYS:
            cell.get("metadata", {}).pop(key, None)
        tags = cell.get("metadata", {}).get("tags", [])
        if cell.get("cell_type") == "code" and VOLATILE_TAG in tags:
            # executed (it keeps its execution count) but nothing of it kept or compared
            cell["outputs"] = []
            if NBVAL_IGNORE_TAG not in tags:
                cell["metadata"]["tags"] = [*tags, NBVAL_IGNORE_TAG]
        if cell.get("cell_type") == "code":
            cell["outputs"] = merge_streams(cell.get("outputs", []))
    path.write_text(json.dumps(notebook, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")


def merge_streams(outputs: list[dict]) -> list[dict]:
    """Join consecutive ``stdout`` (or ``stderr``) outputs into one.

    How a kernel splits printed text into messages depends on timing, so the same prints can be
    stored as one output or several; joined, a rerun stores the same bytes.
    """
    merged: list[dict] = []
    for output in outputs:
        previous = merged[-1] if merged else None
        if (
            output.get("output_type") == "stream"
            and previous is not None
            and previous.get("output_type") == "stream"
            and previous.get("name") == output.get("name")
        ):
            text = "".join(previous["text"]) + "".join(output["text"])
            previous["text"] = text.splitlines(keepends=True)
        else:
            if output.get("output_type") == "stream":
                output = {**output, "text": "".join(output["text"]).splitlines(keepends=True)}
            merged.append(output)
    return merged


def execute(path: Path) -> float:
    """Execute one notebook in place; returns the wall time in seconds.

    The kernel inherits ``MOCAPLIB_PROGRESS=0`` (no progress bar is recorded in the outputs) and
    one thread per numeric library (results independent of the core count).
    """
    import papermill

    os.environ["MOCAPLIB_PROGRESS"] = "0"
    for variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(variable, "1")  # as the Makefile and the tests: one thread per library

    start = time.perf_counter()
    papermill.execute_notebook(
        str(path),
        str(path),
        kernel_name="python3",
        cwd=str(path.parent),
        progress_bar=False,
        log_output=False,
        store_widget_state=False,  # live panels: no widget state (random model ids) in the file
    )
    strip_volatile_metadata(path)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mocaplib.reproduce", description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="*", type=Path, help="notebooks to run (default: all in notebooks/)")
    args = parser.parse_args(argv)
    paths = args.notebooks or sorted(NOTEBOOKS_DIR.glob("*.ipynb"))
    if not paths:
        print("no notebooks found in notebooks/", file=sys.stderr)
        return 1
    total = 0.0
    for number, path in enumerate(paths, start=1):
        print(f"[{number}/{len(paths)}] {path.name}: running ...", flush=True)
        seconds = execute(Path(path).resolve())
        total += seconds
        print(f"[{number}/{len(paths)}] {path.name}: done in {seconds:.1f} s", flush=True)
    print(f"all {len(paths)} notebooks: {total:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
