"""Atomic, ``weights_only``-safe training checkpoints.

A checkpoint file holds ``{"format": "pnd-checkpoint", "version": 1,
"fingerprint": {...}, "state": {...}}`` written with ``torch.save``.  The
*fingerprint* is a flat dict of configuration values that must be equal for
a resume to make sense (network shape, scene preset, gamma, ...); it is
compared on load when ``expect_fingerprint`` is given.
"""
from __future__ import annotations

import os
import tempfile
from typing import Any

import torch

__all__ = ["CheckpointError", "save_checkpoint", "load_checkpoint", "read_fingerprint"]

_FORMAT = "pnd-checkpoint"
_VERSION = 1
_PLAIN = (str, int, float, bool, type(None))


class CheckpointError(RuntimeError):
    """A checkpoint is missing, unreadable, of the wrong format or does not match."""


def _check_plain(obj: Any, where: str) -> None:
    """Reject anything ``torch.load(weights_only=True)`` would refuse."""
    if isinstance(obj, torch.Tensor) or isinstance(obj, _PLAIN):
        return
    if isinstance(obj, dict):
        for k, v in obj.items():
            if not isinstance(k, _PLAIN):
                raise TypeError(f"checkpoint: key {k!r} at {where} is a {type(k).__name__}, not a plain type")
            _check_plain(v, f"{where}[{k!r}]")
        return
    if isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _check_plain(v, f"{where}[{i}]")
        return
    raise TypeError(
        f"checkpoint: value at {where} is a {type(obj).__name__}; only tensors, dict, list, tuple, "
        "str, int, float, bool and None can be loaded with weights_only=True"
    )


def save_checkpoint(path: str | os.PathLike, state: dict, fingerprint: dict) -> None:
    """Write ``state`` and ``fingerprint`` to ``path`` atomically.

    The data go to a temporary file in the same directory, are flushed and
    fsynced, then ``os.replace``-d onto ``path``; on any failure the temporary
    file is removed and an existing file at ``path`` is left untouched.
    Raises TypeError if the payload holds types ``weights_only`` loading rejects.
    """
    if not isinstance(state, dict):
        raise TypeError(f"save_checkpoint: state must be a dict, got {type(state).__name__}")
    if not isinstance(fingerprint, dict):
        raise TypeError(f"save_checkpoint: fingerprint must be a dict, got {type(fingerprint).__name__}")
    payload = {"format": _FORMAT, "version": _VERSION, "fingerprint": fingerprint, "state": state}
    _check_plain(payload, "checkpoint")
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix="." + os.path.basename(path) + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            torch.save(payload, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _read(path: str | os.PathLike) -> dict:
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise CheckpointError(f"no checkpoint file at {path!r}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:  # truncated zip, garbage bytes, disallowed types ...
        raise CheckpointError(
            f"checkpoint {path!r} is corrupt or truncated and cannot be read ({type(e).__name__}: {e})"
        ) from e
    if not isinstance(payload, dict) or payload.get("format") != _FORMAT:
        raise CheckpointError(f"{path!r} is not a pnd checkpoint (missing format marker {_FORMAT!r})")
    if payload.get("version") != _VERSION:
        raise CheckpointError(
            f"checkpoint {path!r} has version {payload.get('version')!r}; this code reads version {_VERSION}"
        )
    return payload


def _norm(v: Any) -> Any:
    """Tuples and lists compare equal (lists/tuples may be stored either way)."""
    if isinstance(v, (list, tuple)):
        return [_norm(x) for x in v]
    if isinstance(v, dict):
        return {k: _norm(x) for k, x in v.items()}
    return v


_MISSING = "<missing>"


def load_checkpoint(path: str | os.PathLike, expect_fingerprint: dict | None = None) -> dict:
    """Load and return the ``state`` dict saved at ``path``.

    If ``expect_fingerprint`` is given, every key of it and of the stored
    fingerprint must have equal values; otherwise CheckpointError lists the
    differing keys with both values.  All failures (missing file, corrupt or
    truncated file, wrong format, mismatch) raise :class:`CheckpointError`.
    """
    payload = _read(path)
    if expect_fingerprint is not None:
        stored = payload.get("fingerprint") or {}
        keys = sorted(set(stored) | set(expect_fingerprint), key=str)
        diff = [k for k in keys
                if _norm(stored.get(k, _MISSING)) != _norm(expect_fingerprint.get(k, _MISSING))]
        if diff:
            detail = "; ".join(
                f"{k!r}: checkpoint has {stored.get(k, _MISSING)!r}, expected {expect_fingerprint.get(k, _MISSING)!r}"
                for k in diff
            )
            raise CheckpointError(
                f"checkpoint {os.fspath(path)!r} does not match this run; fingerprint differs in "
                f"{[str(k) for k in diff]}: {detail}"
            )
    return payload["state"]


def read_fingerprint(path: str | os.PathLike) -> dict:
    """The fingerprint stored in the checkpoint at ``path`` (CheckpointError if unreadable)."""
    return _read(path).get("fingerprint") or {}
