"""The result store: computed once per key, shared between calling styles, never stale."""

from __future__ import annotations

from mocaplib import cache


def test_a_result_is_computed_once_and_shared_by_every_way_of_calling(tmp_path, monkeypatch):
    monkeypatch.setenv("MOCAPLIB_RESULT_CACHE", str(tmp_path))
    calls = []

    def slow(trial: str, k: int = 1) -> tuple[str, int]:
        calls.append((trial, k))
        return trial, k

    stored = cache.disk_cached(slow)
    assert stored("86_01") == stored("86_01", 1) == stored(trial="86_01", k=1) == ("86_01", 1)
    assert calls == [("86_01", 1)]  # one computation for three calling styles
    assert stored("86_01", 2) == ("86_01", 2) and len(calls) == 2
    again = cache.disk_cached(slow)  # a new process would see only the files
    assert again("86_01") == ("86_01", 1) and len(calls) == 2
    assert len(list(tmp_path.glob("*.pickle"))) == 2


def test_switched_off(tmp_path, monkeypatch):
    monkeypatch.setenv("MOCAPLIB_RESULT_CACHE", "off")
    assert cache.result_cache_dir() is None
    assert cache.disk_cached(lambda x: x + 1)(1) == 2


def test_the_key_changes_with_the_code(monkeypatch):
    def f(x: int) -> int:
        return x

    first = cache._key(f, (1,), {})
    monkeypatch.setattr(cache, "code_fingerprint", lambda: "other sources")
    assert cache._key(f, (1,), {}) != first
