"""The built wheel works outside the checkout: manifest as package data, data found by variable.

The wheel is built from this checkout and installed into a fresh virtual environment whose
third-party packages come from the test environment (a path entry, not an install), so the only
``mocaplib`` that environment can import is the one in the wheel. It then runs from a folder
outside the checkout.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import textwrap
from pathlib import Path

import pytest

from mocaplib.data import PROJECT_ROOT, locate

SCRIPT = textwrap.dedent(
    """
    import json, mocaplib, mocaplib.data, mocaplib.outputs
    from mocaplib.standins import load_recipe
    motion = mocaplib.load_trial("86_01")
    print(json.dumps({
        "file": mocaplib.__file__,
        "manifest": str(mocaplib.data.MANIFEST_DIR),
        "frames": motion.n_frames,
        "skeleton_bones": len(mocaplib.load_skeleton("86").bones),
        "label_cuts": mocaplib.load_labels("86_01").cuts.tolist(),
        "recipe_rows": len(load_recipe("table5_1")),
        "figures": str(mocaplib.outputs.figures_dir()),
        "version": mocaplib.__version__,
    }))
    """
)


@pytest.fixture(scope="module")
def installed_wheel(tmp_path_factory) -> Path:
    """A fresh venv with the wheel installed; returns its python."""
    root = tmp_path_factory.mktemp("wheel")
    # build from a clean copy of the sources: an in-tree build/ folder could carry stale modules
    source = root / "source"
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.part")
    for folder in ("mocaplib", "data_manifest"):
        shutil.copytree(PROJECT_ROOT / folder, source / folder, ignore=ignore)
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(PROJECT_ROOT / name, source / name)
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(source), "--no-deps", "--no-build-isolation", "--quiet", "-w", str(root / "dist")],
        check=True,
        capture_output=True,
    )
    wheels = list((root / "dist").glob("*.whl"))
    assert len(wheels) == 1, wheels
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(root / "venv")], check=True)
    python = root / "venv" / "bin" / "python"
    subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "--no-index", "--quiet", str(wheels[0])],
        check=True,
        capture_output=True,
    )
    target_site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], check=True, capture_output=True, text=True).stdout.strip()
    # third-party packages from this environment, as a plain path entry (its editable finder for
    # the checkout is a .pth *file* there, which a path entry does not execute)
    Path(target_site, "test-environment.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    return python


def test_the_installed_wheel_loads_trials_labels_and_recipes_from_another_directory(installed_wheel, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    mirror = locate("86_01").parents[1]
    env = {k: v for k, v in os.environ.items() if not k.startswith("MOCAPLIB_FIGURES")}
    env.update(MOCAPLIB_DATA=str(mirror), MOCAPLIB_OFFLINE="1", MOCAPLIB_RESULT_CACHE="off")
    out = subprocess.run([str(installed_wheel), "-c", SCRIPT], cwd=elsewhere, env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    found = json.loads(out.stdout)
    venv = installed_wheel.parents[1]
    assert Path(found["file"]).is_relative_to(venv), found["file"]  # not the checkout's copy
    assert Path(found["manifest"]).is_relative_to(venv)
    import mocaplib
    from mocaplib.standins import load_recipe

    assert found["frames"] == 4579 and found["skeleton_bones"] == len(mocaplib.load_skeleton("86").bones)
    assert found["label_cuts"] == mocaplib.load_labels("86_01").cuts.tolist()
    assert found["recipe_rows"] == len(load_recipe("table5_1"))
    assert Path(found["figures"]) == elsewhere / "figures"  # relative to the working directory
    assert found["version"] == mocaplib.__version__


def test_the_package_version_is_the_distribution_version():
    import tomllib

    import mocaplib

    assert mocaplib.__version__ == tomllib.loads((PROJECT_ROOT / "pyproject.toml").read_text())["project"]["version"]
