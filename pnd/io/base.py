"""Shared machinery of the writers: a Simulation hook with an interval and atomic files."""
from __future__ import annotations

import os
import tempfile

from pnd.io.frame import WriterError, _graph, check_fields, snapshot


def ensure_writable_dir(path) -> str:
    """Create ``path`` if needed and prove it accepts files; raise :class:`WriterError` naming it otherwise."""
    path = os.path.abspath(os.fspath(path))
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise WriterError(f"cannot create output directory {path!r}: {e.strerror or e}") from None
    if not os.path.isdir(path):
        raise WriterError(f"output path {path!r} exists and is not a directory")
    try:
        fd, probe = tempfile.mkstemp(prefix=".pnd-probe-", dir=path)
        os.close(fd)
        os.remove(probe)
    except OSError as e:
        raise WriterError(f"output directory {path!r} is not writable: {e.strerror or e}") from None
    return path


def part_name(final: str) -> str:
    """The temporary name a file is written under before it is renamed to ``final``."""
    d, b = os.path.split(final)
    return os.path.join(d, f".{b}.part")


def atomic_write(final: str, write) -> None:
    """Call ``write(tmp_path)``, then rename ``tmp_path`` to ``final``.

    On any error the temporary file is removed and ``final`` is untouched, so a
    partial file never appears under a final name.
    """
    tmp = part_name(final)
    try:
        write(tmp)
        os.replace(tmp, final)
    except BaseException:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise


def atomic_text(final: str, text: str) -> None:
    def w(tmp):
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
    atomic_write(final, w)


def append_frame(path: str, text: str) -> None:
    """Append one complete frame to a trajectory file; on error cut the file back to its old length."""
    old = os.path.getsize(path) if os.path.exists(path) else None
    try:
        with open(path, "a", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
    except BaseException:
        try:
            if old is None:
                os.remove(path)
            else:
                os.truncate(path, old)
        except OSError:
            pass
        raise


class Writer:
    """Base of the writers: ``writer(sim)`` writes a frame; use as a Simulation hook.

    Parameters
    ----------
    every : int
        Ticks between frames (the hook interval).
    fields : sequence of str or None
        Fields to write (``x`` always is); None = every field.
    wrap : bool
        Wrap positions into the periodic box for display.
    final : bool
        :meth:`close` also writes the last state if it was not written yet.

    ``writer.attach(sim)`` checks the output path and the fields, registers the
    hook (``at="pre_tick"``: frames at ticks 0, every, 2 every, ...) and
    returns the writer; ``sim.add_hook(writer, every=writer.every)`` works too
    (the path is then checked on the first frame).  Nothing is imported or
    allocated unless a writer exists.
    """

    def __init__(self, every: int = 100, fields=None, wrap: bool = True, final: bool = True):
        if int(every) != every or every < 1:
            raise WriterError(f"{type(self).__name__}: every must be a positive whole number of ticks, got {every!r}")
        self.every = int(every)
        self.fields = fields
        self.wrap = bool(wrap)
        self.final = bool(final)
        self.sim = None
        self.hook = None
        self.frames_written = 0
        self._last_tick = None
        self._ready = False
        self.closed = False

    # -- subclass API -----------------------------------------------------------
    def _prepare(self) -> None:
        """Check and create the output location (raise WriterError naming the path)."""

    def _write(self, frame: dict) -> None:
        raise NotImplementedError

    def _finish(self) -> None:
        """Finalise files on close."""

    # -- hook ---------------------------------------------------------------------
    def attach(self, sim, at: str = "pre_tick"):
        """Check the output and the fields now, then register as a hook of ``sim``; returns self."""
        self.fields = check_fields(_graph(sim), self.fields)
        self._prepare()
        self._ready = True
        self.sim = sim
        self.hook = sim.add_hook(self, every=self.every, at=at, name=type(self).__name__)
        return self

    def __call__(self, sim) -> None:
        self.write(sim)

    def write(self, obj, time=None, tick=None) -> None:
        """Write one frame of a Simulation (or of a Graph with ``time``/``tick``)."""
        if self.closed:
            raise WriterError(f"{type(self).__name__} is closed")
        if not self._ready:
            self.fields = check_fields(_graph(obj), self.fields)
            self._prepare()
            self._ready = True
        fr = snapshot(obj, fields=self.fields, wrap=self.wrap, time=time, tick=tick)
        if self._last_tick is not None and fr["tick"] == self._last_tick and hasattr(obj, "tick"):
            return  # this tick is on disk already
        self._write(fr)
        self._last_tick = fr["tick"]
        self.frames_written += 1

    def close(self) -> None:
        """Write the final state (if ``final`` and not written yet), detach and finalise the files."""
        if self.closed:
            return
        if self.sim is not None:
            if self.final and self.sim.tick != self._last_tick:
                self.write(self.sim)
            if self.hook is not None and self.hook in self.sim.hooks:
                self.sim.remove_hook(self.hook)
        if self._ready:
            self._finish()
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
