"""The notebook runner saves what a rerun would save again: no timestamps, widget state, volatile
outputs or timing-dependent splits of printed text."""

from __future__ import annotations

import json

from mocaplib.reproduce import merge_streams, strip_volatile_metadata


def _stream(name, text):
    return {"output_type": "stream", "name": name, "text": text}


def test_consecutive_prints_are_joined_however_the_kernel_split_them():
    one = merge_streams([_stream("stdout", ["a\n", "b\n"])])
    split = merge_streams([_stream("stdout", ["a\n"]), _stream("stdout", ["b\n"])])
    mid_line = merge_streams([_stream("stdout", ["a\nb"]), _stream("stdout", ["\n"])])
    assert one == split == mid_line == [_stream("stdout", ["a\n", "b\n"])]
    image = {"output_type": "display_data", "data": {}, "metadata": {}}
    kept = merge_streams([_stream("stdout", ["a\n"]), _stream("stderr", ["w\n"]), image, _stream("stdout", ["b\n"])])
    assert [o.get("name", o["output_type"]) for o in kept] == ["stdout", "stderr", "display_data", "stdout"]


def test_volatile_cells_widget_state_and_timestamps_are_removed(tmp_path):
    notebook = {
        "cells": [
            {"cell_type": "code", "execution_count": 3, "metadata": {"tags": ["volatile"], "execution": {"t": 1}},
             "outputs": [_stream("stdout", ["12.3 s\n"])], "source": "mocaplib.show_versions()"},
            {"cell_type": "code", "execution_count": 4, "metadata": {"papermill": {"duration": 1.0}},
             "outputs": [_stream("stdout", ["x\n"]), _stream("stdout", ["y\n"])], "source": "print('x'); print('y')"},
        ],
        "metadata": {"papermill": {"start_time": "now"}, "widgets": {"state": {"abc": {}}}, "kernelspec": {"name": "python3"}},
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    path = tmp_path / "n.ipynb"
    path.write_text(json.dumps(notebook))
    strip_volatile_metadata(path)
    saved = json.loads(path.read_text())
    assert saved["metadata"] == {"kernelspec": {"name": "python3"}}
    volatile, printing = saved["cells"]
    assert volatile["outputs"] == [] and volatile["execution_count"] == 3 and "execution" not in volatile["metadata"]
    assert volatile["metadata"]["tags"] == ["volatile", "nbval-ignore-output"]  # run by nbval, not compared
    assert printing["outputs"] == [_stream("stdout", ["x\n", "y\n"])] and printing["execution_count"] == 4
    assert printing["metadata"] == {}
