"""numba settings shared by every compiled module, and a guard against stale on-disk caches.

numba's cache is keyed on each function's own source file only: a function whose callee lives in another file
would keep running stale machine code after that file changes. At import this module hashes every compiled
source file of the package (``sim`` and the env's compiled step, which calls the engine) and, when the hash
differs from the one stored beside the cache, deletes the cached objects so everything is recompiled once.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from numba import njit as _njit

_HERE = Path(__file__).resolve().parent


def _compiled_sources() -> list[Path]:
    """Every module of ``sim`` (a compiled function may call into any of them) and the env's compiled step."""
    return sorted(_HERE.rglob("*.py")) + [_HERE.parent / "envs" / "compiled_step.py"]


def _guard_cache() -> None:
    try:
        digest = hashlib.sha1()
        for p in _compiled_sources():
            digest.update(str(p.relative_to(_HERE.parent)).encode())
            digest.update(p.read_bytes())
        stamp = _HERE / "__pycache__" / "numba_sources.sha1"
        if stamp.exists() and stamp.read_text() == digest.hexdigest():
            return
        stamp.parent.mkdir(exist_ok=True)
        for p in _compiled_sources():
            for f in (p.parent / "__pycache__").glob(f"{p.stem}.*.nb[ic]"):
                f.unlink(missing_ok=True)
        stamp.write_text(digest.hexdigest())
    except OSError:  # read-only install: numba then uses its own user cache directory
        pass


_guard_cache()


def njit(fn):
    """Compile with on-disk caching and numpy error semantics (no Python division-by-zero checks)."""
    return _njit(cache=True, error_model="numpy")(fn)


def njit_inline(fn):
    """As :func:`njit`, inlined into its callers at numba's IR level (so views a caller does not use are not
    made)."""
    return _njit(cache=True, error_model="numpy", inline="always")(fn)


def njit_parallel(fn):
    """As :func:`njit`, with numba threading for ``prange`` loops."""
    return _njit(cache=True, parallel=True, error_model="numpy")(fn)
