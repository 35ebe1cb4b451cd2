"""A line on stderr, then a progress bar, while numba compiles a scene's kernels.

pnd compiles its kernels when a :class:`pnd.solver.simulation.Simulation` is
built (the first neighbour lists and forces call them).  They are kept on disk
(:mod:`pnd.jit`), so only the first build of a scene on a machine, or the first
after pnd or one of the scene's kinds changed, spends tens of seconds there;
without a word that looks like a hang.  :func:`compile_notice` listens to
numba's compile events (a kernel loaded from the cache sends none): at the
first one it prints ``pnd: compiling kernels for ...``, and a tqdm bar (shown
after 2 s) counts the compiled functions.  Nothing is printed when nothing
compiles, or when the environment variable ``PND_QUIET`` is set to a non-empty
value.
"""
from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from typing import Any, Iterator

# A laptop core's time to compile the flagship's kernels (s), measured with the tiny preset.
TYPICAL_S = "30-90 s"


def _listener_class() -> Any:
    from numba.core import event

    class Notice(event.Listener):
        def __init__(self, label: str) -> None:
            self.label = label
            self.bar: Any = None
            self.started = False

        def on_start(self, ev: Any) -> None:
            if not self.started:
                self.started = True
                print(f"pnd: compiling kernels for {self.label} (once per machine, {TYPICAL_S}; kept in the kernel cache, see `pnd cache`)...",
                      file=sys.stderr, flush=True)
                from tqdm.auto import tqdm

                self.bar = tqdm(desc="pnd: compiling", unit=" functions", delay=2.0, leave=False, file=sys.stderr)

        def on_end(self, ev: Any) -> None:
            if self.bar is not None:
                self.bar.update(1)

        def close(self) -> None:
            if self.bar is not None:
                self.bar.close()
                print(f"pnd: compiled {self.bar.n} functions in {self.bar.format_dict['elapsed']:.0f} s",
                      file=sys.stderr, flush=True)
                self.bar = None

    return Notice


@contextmanager
def compile_notice(label: str) -> Iterator[None]:
    """Announce on stderr any numba compilation inside the block (see the module docstring)."""
    if os.environ.get("PND_QUIET"):
        yield
        return
    from numba.core import event

    notice = _listener_class()(label)
    try:
        with event.install_listener("numba:compile", notice):
            yield
    finally:
        notice.close()


def scene_label(graph: Any) -> str:
    """``fluid (900), membrane (120), h1 (50)``: the node sets of a graph with their sizes."""
    sets = ", ".join(f"{ns.name} ({ns.n})" for ns in graph.nodes.values())
    return f"the scene of {sets}" if sets else "an empty scene"
