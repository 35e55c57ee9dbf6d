"""Finding data through data_manifest: search order, checksums, downloads, and the error."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import http.server
import shutil
import subprocess
import threading
from pathlib import Path

import pytest

import mocaplib
from mocaplib import DataNotFoundError, data

def test_manifest_describes_every_mirrored_file_with_checksums():
    table = data.manifest()
    mirror = data.PROJECT_ROOT.parent / "shared" / "data" / "cmu"
    for entry in table.values():
        path = mirror / entry.file
        assert path.is_file(), entry.file
        assert hashlib.sha256(path.read_bytes()).hexdigest() == entry.sha256, entry.file
        if entry.kind in ("skeleton", "motion"):
            assert entry.url == f"http://mocap.cs.cmu.edu/subjects/{entry.subject}/{Path(entry.file).name}"
        assert entry.origin in ("original", "regenerated", "third-party")
    assert {e.file for e in table.values() if e.origin == "regenerated"} == {"86/86_10.amc", "86/86_11.amc", "86/86_14.amc"}


def test_no_data_file_is_committed():
    listed = subprocess.run(["git", "ls-files"], cwd=data.PROJECT_ROOT, capture_output=True, text=True, check=True).stdout.split()
    assert [p for p in listed if p.lower().endswith((".amc", ".asf", ".mat"))] == []


@pytest.fixture
def isolated(tmp_path, monkeypatch):
    """No $MOCAPLIB_DATA, no mirror (a fake project root), an empty cache."""
    monkeypatch.delenv("MOCAPLIB_DATA", raising=False)
    monkeypatch.setattr(data, "PROJECT_ROOT", tmp_path / "checkout" / "main")
    monkeypatch.setenv("MOCAPLIB_CACHE", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)  # the mirror is also looked for from the working directory up
    return tmp_path


def test_environment_variable_comes_first(tmp_path, monkeypatch):
    shutil.copy(data.locate("02/02_01.amc"), tmp_path / "x.amc")
    (tmp_path / "02").mkdir()
    shutil.copy(data.locate("02/02_01.amc"), tmp_path / "02" / "02_01.amc")
    monkeypatch.setenv("MOCAPLIB_DATA", str(tmp_path))
    assert data.locate("02_01") == tmp_path / "02" / "02_01.amc"
    assert [what for what, _ in data.search_locations()] == ["$MOCAPLIB_DATA", "local mirror", "user cache"]


def test_mirror_is_used_without_the_variable(monkeypatch):
    monkeypatch.delenv("MOCAPLIB_DATA", raising=False)
    assert data.locate("86_01") == data.PROJECT_ROOT.parent / "shared" / "data" / "cmu" / "86" / "86_01.amc"


def test_not_found_names_the_file_every_place_and_the_fix(isolated):
    with pytest.raises(DataNotFoundError) as info:
        data.locate("86_09", download=False)
    message = str(info.value)
    assert "86/86_09.amc was not found" in message
    for what, folder in data.search_locations():
        assert f"{what}: {folder / '86/86_09.amc'}" in message
    assert "MOCAPLIB_DATA" in message and "http://mocap.cs.cmu.edu/subjects/86/86_09.amc" in message
    assert isinstance(info.value, FileNotFoundError)


def test_offline_environment_forbids_downloads(isolated, monkeypatch):
    monkeypatch.setenv("MOCAPLIB_OFFLINE", "1")
    with pytest.raises(DataNotFoundError, match="downloads are disabled"):
        data.locate("86/86.asf")


def test_unknown_name():
    with pytest.raises(DataNotFoundError, match="not described in"):
        data.locate("99_01")


def test_damaged_original_is_refused(tmp_path, monkeypatch):
    (tmp_path / "02").mkdir()
    (tmp_path / "02" / "02_03.amc").write_bytes(data.locate("02_03").read_bytes() + b"\n")
    monkeypatch.setenv("MOCAPLIB_DATA", str(tmp_path))
    with pytest.raises(DataNotFoundError, match="has sha256 .* expects"):
        data.locate("02_03")


def test_regenerated_file_with_other_bytes_but_complete_content_only_warns(tmp_path, monkeypatch):
    (tmp_path / "86").mkdir()
    (tmp_path / "86" / "86_10.amc").write_bytes(data.locate("86_10").read_bytes().replace(b"\n", b"\r\n"))
    monkeypatch.setenv("MOCAPLIB_DATA", str(tmp_path))
    with pytest.warns(UserWarning, match="not the regenerated copy .* reads as a complete trial of 7583 frames"):
        assert data.locate("86_10") == tmp_path / "86" / "86_10.amc"


@pytest.mark.parametrize(
    "damage",
    [
        lambda b: b[: len(b) // 2],  # truncated download
        lambda b: b"<html><body>404 Not Found</body></html>\n",  # an error page
        lambda b: b.replace(b"\n1000\n", b"\n", 1),  # a frame header missing
    ],
    ids=["truncated", "html", "frame-missing"],
)
def test_damaged_regenerated_copy_is_refused_not_warned_about(tmp_path, monkeypatch, damage):
    (tmp_path / "86").mkdir()
    (tmp_path / "86" / "86_11.amc").write_bytes(damage(data.locate("86_11").read_bytes()))
    monkeypatch.setenv("MOCAPLIB_DATA", str(tmp_path))
    with pytest.raises(DataNotFoundError, match="is not the regenerated copy of 86/86_11.amc .* cannot be used"):
        data.locate("86_11")


def test_mirror_is_found_from_the_working_directory_when_not_in_a_checkout(tmp_path, monkeypatch):
    monkeypatch.delenv("MOCAPLIB_DATA", raising=False)
    mirror = data.locate("02_03").parents[1]
    monkeypatch.setattr(data, "PROJECT_ROOT", tmp_path / "site-packages")
    project = tmp_path / "work" / "analysis" / "notebooks"
    project.mkdir(parents=True)
    (tmp_path / "work" / "shared" / "data").mkdir(parents=True)
    (tmp_path / "work" / "shared" / "data" / "cmu").symlink_to(mirror)
    monkeypatch.chdir(project)
    assert data.locate("02_03") == tmp_path / "work" / "shared" / "data" / "cmu" / "02" / "02_03.amc"


@pytest.mark.parametrize("bad", [8609, 86.01, None, ("86", "01")])
def test_load_trial_with_a_non_string_says_what_is_expected(bad):
    with pytest.raises(mocaplib.InputError, match="expected a trial id or manifest path as a string"):
        mocaplib.load_trial(bad)


@pytest.fixture
def local_server(tmp_path):
    """An HTTP server on loopback serving a folder (stands in for CMU's server)."""
    root = tmp_path / "served"
    root.mkdir()
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(root))
    handler.log_message = lambda *args: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield root, f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


def _point_manifest_at(monkeypatch, file: str, url: str):
    table = dict(data.manifest())
    table[file] = dataclasses.replace(table[file], url=url)
    monkeypatch.setattr(data, "manifest", lambda: table)


def test_download_fills_the_cache_and_verifies_the_checksum(isolated, local_server, monkeypatch):
    root, base = local_server
    source = Path(__file__).resolve().parents[2] / "shared" / "data" / "cmu" / "02" / "02_03.amc"
    shutil.copy(source, root / "02_03.amc")
    _point_manifest_at(monkeypatch, "02/02_03.amc", f"{base}/02_03.amc")
    path = data.locate("02_03", download=True)
    assert path == isolated / "cache" / "02" / "02_03.amc" and path.read_bytes() == source.read_bytes()
    assert data.locate("02_03", download=False) == path  # found in the cache the second time


def test_corrupt_download_leaves_nothing_behind(isolated, local_server, monkeypatch):
    root, base = local_server
    (root / "02_03.amc").write_bytes(b"not the file")
    _point_manifest_at(monkeypatch, "02/02_03.amc", f"{base}/02_03.amc")
    with pytest.raises(DataNotFoundError, match="downloading .* failed"):
        data.locate("02_03", download=True)
    cache = isolated / "cache"
    assert not cache.exists() or [p for p in cache.rglob("*") if p.is_file()] == []


def _regenerated_download_setup(isolated, local_server, monkeypatch, payload: bytes):
    """Serve ``payload`` as 86_14 (a regenerated trial) with the skeleton findable."""
    root, base = local_server
    (root / "86_14.amc").write_bytes(payload)
    skeletons = isolated / "skeletons"
    (skeletons / "86").mkdir(parents=True)
    shutil.copy(Path(__file__).resolve().parents[2] / "shared" / "data" / "cmu" / "86" / "86.asf", skeletons / "86" / "86.asf")
    monkeypatch.setenv("MOCAPLIB_DATA", str(skeletons))
    _point_manifest_at(monkeypatch, "86/86_14.amc", f"{base}/86_14.amc")


def test_download_of_a_regenerated_trial_with_cmu_bytes_is_verified_by_content_and_recorded(isolated, local_server, monkeypatch):
    original = (Path(__file__).resolve().parents[2] / "shared" / "data" / "cmu" / "86" / "86_14.amc").read_bytes()
    other_bytes = original.replace(b"\n", b"\r\n")  # stands in for CMU's own file: same content, other bytes
    _regenerated_download_setup(isolated, local_server, monkeypatch, other_bytes)
    path = data.locate("86_14", download=True)
    assert path == isolated / "cache" / "86" / "86_14.amc" and path.read_bytes() == other_bytes
    recorded = path.with_name("86_14.amc.sha256").read_text().strip()
    assert recorded == hashlib.sha256(other_bytes).hexdigest()
    assert data.locate("86_14", download=False) == path  # verified against the record, no warning needed
    path.write_bytes(other_bytes[:-100])  # the cached copy changes afterwards
    with pytest.raises(DataNotFoundError, match="was recorded when it was downloaded"):
        data.locate("86_14", download=False)


def test_an_error_page_downloaded_for_a_regenerated_trial_is_never_cached(isolated, local_server, monkeypatch):
    _regenerated_download_setup(isolated, local_server, monkeypatch, b"<html>Service Unavailable</html>\n")
    with pytest.raises(DataNotFoundError, match="not a usable copy of 86/86_14.amc.*nothing was cached"):
        data.locate("86_14", download=True)
    cache = isolated / "cache"
    assert not cache.exists() or [p for p in cache.rglob("*") if p.is_file()] == []


def test_load_trial_is_read_only_and_cached():
    motion = mocaplib.load_trial("86_01")
    assert motion is mocaplib.load_trial("86_01")
    with pytest.raises(ValueError):
        motion.values[0, 0] = 1.0
