"""The data manifest: which CMU files, labels and stand-in recipes the project uses.

This folder is the top-level ``data_manifest/`` of the repository and, installed, the package
``mocaplib.data_manifest`` (``pyproject.toml`` maps one onto the other), so the CSV files exist
once and are read with :mod:`importlib.resources` wherever the package is installed.
"""
