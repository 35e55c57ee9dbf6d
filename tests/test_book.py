"""The reading edition: ``make book`` builds a static site from the committed notebooks.

Built once per test session (about 20 s) into a temporary folder, never executing a notebook.
Checked: a page per notebook and the API page exist, every image a page shows exists in the
site and has an alt text, maths is rendered by the site's own MathJax (nothing is loaded from
another host), and chapters link to their neighbours.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path
from urllib.parse import urlparse

import pytest

from mocaplib.data import PROJECT_ROOT

NOTEBOOKS = sorted(p.stem for p in (PROJECT_ROOT / "notebooks").glob("*.ipynb"))


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("book")
    build = subprocess.run(
        [sys.executable, "-m", "sphinx", "-q", "-b", "html", "-c", "docs/book", ".", str(out)],
        cwd=PROJECT_ROOT,
        capture_output=True,
        text=True,
    )
    assert build.returncode == 0, build.stderr[-3000:]
    return out


def _pages(site: Path) -> list[Path]:
    return [site / "docs" / "book" / "index.html", site / "docs" / "book" / "api.html"] + [site / "notebooks" / f"{n}.html" for n in NOTEBOOKS]


def test_every_notebook_and_the_api_have_a_page(site):
    for page in _pages(site):
        assert page.is_file(), page
    api = (site / "docs" / "book" / "api.html").read_text(encoding="utf-8")
    for name in ("segment_pca", "segment_gmm", "read_amc", "load_trial", "precision_recall"):
        assert name in api, name


def test_no_page_references_a_missing_image_and_every_image_has_alt_text(site):
    for page in _pages(site):
        html = page.read_text(encoding="utf-8")
        for tag in re.findall(r"<img\b[^>]*>", html):
            src = re.search(r'src="([^"]+)"', tag).group(1)
            if src.startswith("data:"):
                continue
            assert not urlparse(src).scheme, f"{page.name}: image from another host {src}"
            assert (page.parent / src.split("#")[0]).resolve().is_file(), f"{page.name}: missing image {src}"
            alt = re.search(r'alt="([^"]*)"', tag)
            assert alt and alt.group(1).strip() and not alt.group(1).endswith(".png"), f"{page.name}: {tag[:120]}"


def test_maths_and_scripts_come_from_the_site_itself(site):
    page = site / "notebooks" / "03_pca.html"
    html = page.read_text(encoding="utf-8")
    scripts = re.findall(r'<script[^>]*src="([^"]+)"', html) + re.findall(r'<link[^>]*href="([^"]+\.(?:css|js))"', html)
    assert scripts and not [s for s in scripts if urlparse(s).scheme in ("http", "https") or s.startswith("//")]
    mathjax = next(s for s in scripts if "MathJax.js" in s)
    assert (page.parent / mathjax.split("?")[0]).resolve().is_file()
    assert "\\(" in html or "\\[" in html  # the notebook's maths reached the page for MathJax


def test_chapters_link_to_their_neighbours(site):
    for previous, current in zip(NOTEBOOKS, NOTEBOOKS[1:]):
        html = (site / "notebooks" / f"{current}.html").read_text(encoding="utf-8")
        assert f'href="{previous}.html"' in html, f"{current} does not link back to {previous}"
