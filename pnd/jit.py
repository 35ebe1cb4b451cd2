"""Compiled kernels that are compiled once per machine: ``pnd.jit.njit`` and its on-disk cache.

Every loop pnd builds is a closure made by a factory (a pair function wrapped in a neighbour loop,
a field tuple baked into an updater).  Numba's own ``cache=True`` cannot keep those: its key hashes
the pickled closure cells, and a cell holding another jitted function pickles with a fresh UUID in
every process, so each process compiled every kernel again (15-30 s per scene).

:func:`njit` is ``numba.njit`` with a cache whose key is a *fingerprint* of what the kernel is made
of instead: the bytecode and constants of the function, the fingerprints of the functions and
values in its closure cells and of the globals it names (recursively), the content of each source
file those functions live in, a hash of pnd's own source tree, and numba's and Python's versions.
Editing a user's kind (its file), any file of pnd, or upgrading numba therefore misses the cache;
anything else (a new process, another Ray worker, another test) loads the compiled machine code
from disk.  A kernel whose closure holds something without a fingerprint (an arbitrary object) is
simply not cached.

Where: ``$PND_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/pnd/kernels`` (``~/.cache/pnd/kernels``).
``PND_CACHE_DIR=off`` (or ``0``/``none``) turns the cache off.  Removing the folder is always safe.
"""
from __future__ import annotations

import functools
import hashlib
import itertools
import os
import pickle
import sys
import types
import weakref
from pathlib import Path

import numba
import numpy as np
from numba.core import caching
from numba.core.registry import CPUDispatcher

_OFF = {"off", "0", "none", "false", "no"}


def cache_dir() -> Path | None:
    """The folder compiled kernels are kept in, or ``None`` when the cache is off (``PND_CACHE_DIR``)."""
    env = os.environ.get("PND_CACHE_DIR")
    if env is not None:
        if env.strip().lower() in _OFF:
            return None
        return Path(env).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "pnd" / "kernels"


@functools.lru_cache(maxsize=None)
def _file_hash(path: str, mtime: float, size: int) -> bytes:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).digest()


def _hash_of_file(path: str | None) -> bytes:
    if not path:
        return b"?"
    try:
        st = os.stat(path)
    except OSError:
        return path.encode()
    return _file_hash(path, st.st_mtime, st.st_size)


def _tree_stamps(root: Path) -> dict[str, tuple[int, int]]:
    out = {}
    for p in sorted(root.rglob("*.py")):
        try:
            st = p.stat()
        except OSError:  # pragma: no cover - a file removed while we look
            continue
        out[str(p)] = (st.st_mtime_ns, st.st_size)
    return out


class _Tree:
    """pnd's sources as this process imported them: a hash over every ``.py`` file of the package, taken
    when :mod:`pnd.jit` is imported (with the first kernel module), and the files' stamps then.

    A process whose pnd files change under it (an edit, a ``git checkout``) may hold modules of both
    versions; it neither loads nor saves kernels from then on (:meth:`fresh`), so no stale machine
    code is ever stored under the new sources' hash.
    """

    def __init__(self) -> None:
        self.root = Path(__file__).resolve().parent
        self.stamps = _tree_stamps(self.root)  # only stats at import: the contents are read at the first compile
        self._digest: bytes | None = None
        self._checked = 0.0
        self._fresh = True

    @property
    def digest(self) -> bytes:
        # read later than the stamps, but only used while fresh(): the files are still those stamped
        if self._digest is None:
            h = hashlib.sha256()
            for p in self.stamps:
                h.update(os.path.relpath(p, self.root).encode())
                h.update(_hash_of_file(p))
            self._digest = h.digest()
            if _tree_stamps(self.root) != self.stamps:  # a file changed while it was read
                self._fresh = False
        return self._digest

    def fresh(self) -> bool:
        """Whether pnd's files are still those this process started with (re-checked at most once a second)."""
        import time

        now = time.monotonic()
        if self._fresh and now - self._checked > 1.0:
            self._checked = now
            self._fresh = _tree_stamps(self.root) == self.stamps
        return self._fresh


_TREE = _Tree()


def _pnd_tree_hash() -> bytes:
    """sha256 over every ``.py`` file of the installed pnd package, as this process imported it."""
    return _TREE.digest


class _NoFingerprint(Exception):
    """A value numba may freeze into a kernel but this module cannot describe stably."""


_SCALARS = (bool, int, float, complex, str, bytes, type(None), np.generic)


def _code_fingerprint(code: types.CodeType, h, memo) -> None:
    h.update(code.co_code)
    h.update(repr(code.co_names).encode())
    h.update(repr(code.co_varnames).encode())
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            _code_fingerprint(c, h, memo)
        else:
            _value(c, h, memo)


def _function(fn: types.FunctionType, h, memo) -> None:
    key = id(fn)
    if key in memo:  # recursion (a function naming itself): its identity is enough
        h.update(memo[key])
        return
    memo[key] = f"fn:{fn.__module__}.{fn.__qualname__}".encode()
    h.update(memo[key])
    h.update(_hash_of_file(getattr(fn.__code__, "co_filename", None)))
    _code_fingerprint(fn.__code__, h, memo)
    for d in fn.__defaults__ or ():
        _value(d, h, memo)
    for cell in fn.__closure__ or ():
        try:
            contents = cell.cell_contents
        except ValueError:  # an empty cell (a name bound later in the factory)
            h.update(b"<empty>")
            continue
        _value(contents, h, memo)
    g = fn.__globals__
    for name in _global_names(fn.__code__):
        if name in g:
            h.update(name.encode())
            _global(g[name], h, memo)


def _global_names(code: types.CodeType):
    names = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            names |= _global_names(c)
    return sorted(names)


def _global(v, h, memo) -> None:
    """A global a kernel names: modules by name; anything we cannot describe by its type's name (numba
    resolves globals at compile time, but the values pnd and users keep in globals are functions,
    dispatchers, numbers and modules; their files are hashed with the function that names them)."""
    if isinstance(v, types.ModuleType):
        h.update(b"mod:" + v.__name__.encode())
        return
    try:
        _value(v, h, memo)
    except _NoFingerprint:
        h.update(b"obj:" + type(v).__qualname__.encode())


def _value(v, h, memo) -> None:
    if isinstance(v, CPUDispatcher) or isinstance(v, numba.core.dispatcher.Dispatcher):
        h.update(b"disp:" + repr(sorted((k, repr(o)) for k, o in v.targetoptions.items())).encode())
        _function(v.py_func, h, memo)
    elif isinstance(v, types.FunctionType):
        _function(v, h, memo)
    elif isinstance(v, _SCALARS):
        h.update(type(v).__name__.encode() + b":" + repr(v).encode())
    elif isinstance(v, (tuple, list, frozenset)):
        h.update(f"{type(v).__name__}{len(v)}(".encode())
        for x in (sorted(v, key=repr) if isinstance(v, frozenset) else v):
            _value(x, h, memo)
        h.update(b")")
    elif isinstance(v, np.ndarray):
        h.update(f"nd{v.dtype.str}{v.shape}".encode())
        h.update(np.ascontiguousarray(v).tobytes())
    elif isinstance(v, numba.core.types.Type):
        h.update(b"nbt:" + str(v).encode())
    elif isinstance(v, np.dtype):
        h.update(b"dt:" + v.str.encode())
    elif isinstance(v, type):
        h.update(f"cls:{v.__module__}.{v.__qualname__}".encode())
        mod = sys.modules.get(v.__module__)
        h.update(_hash_of_file(getattr(mod, "__file__", None)))
    elif isinstance(v, types.ModuleType):
        h.update(b"mod:" + v.__name__.encode())
    elif isinstance(v, (types.BuiltinFunctionType, np.ufunc)):
        h.update(f"bi:{getattr(v, '__module__', '')}.{v.__name__}".encode())
    else:
        raise _NoFingerprint(type(v).__qualname__)


def fingerprint(fn) -> str | None:
    """Hex digest that changes whenever what ``fn`` compiles to may change; ``None`` if it cannot be had
    (something in it without a stable description, or pnd's files changed since this process started)."""
    tree = _pnd_tree_hash()  # first: reading the tree may find it changed
    if not _TREE.fresh():
        return None
    h = hashlib.sha256()
    h.update(tree)
    h.update(f"numba {numba.__version__} numpy {np.__version__} py {sys.version}".encode())
    try:
        _value(fn, h, {})
    except _NoFingerprint:
        return None
    return h.hexdigest()


class _Locator(caching._CacheLocator):
    """All of pnd's kernels in one folder, a sub-folder per source file (numba's layout)."""

    def __init__(self, py_func, py_file, root: Path):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(root / self.get_suitable_cache_subpath(py_file))

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        # the fingerprint in every key already holds the sources: a stamp would only add misses
        return "pnd-fingerprint"

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):  # pragma: no cover - built directly by _Impl
        raise NotImplementedError


class _Impl(caching.CompileResultCacheImpl):
    _root: Path

    def __init__(self, py_func):
        # numba's __init__ walks its locator list; pnd names its own folder
        self._lineno = py_func.__code__.co_firstlineno
        qualname = getattr(py_func, "__qualname__", py_func.__name__)
        source = py_func.__code__.co_filename
        self._locator = _Locator(py_func, source, self._root)
        modname = os.path.splitext(os.path.basename(source))[0]
        self._filename_base = self.get_filename_base(f"{modname}.{qualname}", getattr(sys, "abiflags", ""))


class _KeyedFiles(caching.IndexDataCacheFile):
    """One file per key, named by the key's hash, holding the key beside the compiled code.

    Numba's index file numbers its data files: two processes adding different kernels of the same
    name at once could both take number ``k + 1``, and one would later load the other's code.
    Named by key there is nothing to share and nothing to race on: writes are atomic renames of
    identical content, and a load checks the key it finds.
    """

    def __init__(self, cache_path, filename_base):
        super().__init__(cache_path, filename_base, "pnd")
        self._base = filename_base

    def _name(self, key) -> tuple[str, bytes]:
        text = repr(key).encode()
        return f"{self._base}.{hashlib.sha256(text).hexdigest()[:24]}.nbc", text

    def save(self, key, data):
        name, text = self._name(key)
        self._save_data(name, (text, data))

    def load(self, key):
        name, text = self._name(key)
        try:
            stored, data = self._load_data(name)
        except (OSError, EOFError, ValueError, TypeError, pickle.UnpicklingError):
            return None
        return data if stored == text else None

    def flush(self):  # pragma: no cover - numba's API; pnd never flushes
        pass


class _Cache(caching.FunctionCache):
    def __init__(self, dispatcher, root: Path):
        self._dispatcher = dispatcher
        self._fp: str | None = None
        impl = type("_ImplAt", (_Impl,), {"_root": root})
        self._impl_class = impl
        super().__init__(dispatcher.py_func)
        self._cache_file = _KeyedFiles(self._cache_path, self._impl.filename_base)

    def _index_key(self, sig, codegen):
        if self._fp is None:
            # computed at the first compile, not at decoration: factories fill their cells first
            self._fp = fingerprint(self._dispatcher) or ""
            if not self._fp:
                self.disable()
        return (sig, codegen.magic_tuple(), self._fp)

    def _load_overload(self, sig, target_context):
        key = self._index_key(sig, target_context.codegen())  # first: it may disable the cache
        if not self._enabled or not _TREE.fresh():
            return None
        data = self._cache_file.load(key)
        if data is None:
            return None
        _threading_layer()
        return self._impl.rebuild(target_context, data)

    def _save_overload(self, sig, data):
        if self._enabled and _TREE.fresh():
            super()._save_overload(sig, data)


@functools.cache
def _threading_layer() -> None:
    """Load numba's threading layer before the first kernel comes from disk.

    A threaded kernel, and pnd's serial wrappers (they set the thread count by the layer's C symbol,
    :mod:`pnd.solver.threads`), call into the layer's library, which numba loads when it compiles such
    a kernel or first sets or reads a thread count.  A process whose kernels all came from the cache had
    done neither, and the first call of such a kernel jumped into a library that was not there: a
    segmentation fault (2026-12-21, the SPH box built in a fresh process on a warm cache).
    """
    try:
        from numba.np.ufunc.parallel import _launch_threads
    except ImportError:  # pragma: no cover - a numba without it: the public call loads it too
        numba.get_num_threads()
        return
    _launch_threads()


def _unique_symbols() -> None:
    """Number this process's compiled functions from a random start, so that no two processes name
    different code alike.

    Numba names every compiled function (its LLVM symbol) by qualified name and a per-process
    counter. Two processes that compile the same factory's closures in the same order number
    them alike, so the kernel cache can hold two different ``newton_loop.<locals>.selfs`` under one
    symbol. A process that loads both then links the second caller to the first one's code (the
    threaded parfor bodies are shared by name): silently wrong numbers. With the counter started
    at a random 64-bit offset, the names of two processes' functions differ.
    """
    from numba.core import bytecode

    ident = getattr(bytecode, "FunctionIdentity", None)
    if ident is not None and isinstance(getattr(ident, "_unique_ids", None), itertools.count):
        ident._unique_ids = itertools.count(int.from_bytes(os.urandom(8), "little") >> 2)


_unique_symbols()

_CACHED: "weakref.WeakSet" = weakref.WeakSet()  # the registry of dispatchers with pnd's cache


def enable_cache(dispatcher):
    """Give a numba dispatcher pnd's fingerprint cache (no-op when the cache is off); returns it."""
    root = cache_dir()
    if root is None:
        return dispatcher
    try:
        dispatcher._cache = _Cache(dispatcher, root)
    except OSError:  # an unwritable cache folder: compile as numba would, uncached
        return dispatcher
    _CACHED.add(dispatcher)
    return dispatcher


def cache_stats() -> dict:
    """Signatures loaded from disk (``hits``) and compiled (``misses``) so far in this process, over
    every kernel with pnd's cache, and ``uncached``: kernels compiled that could not be kept."""
    hits = misses = uncached = 0
    for d in list(_CACHED):
        hits += sum(d.stats.cache_hits.values())
        misses += sum(d.stats.cache_misses.values())
        c = d._cache
        if isinstance(c, _Cache) and not c._enabled:
            uncached += 1
    return {"hits": hits, "misses": misses, "uncached": uncached}


def cache_info() -> dict:
    """Where the cache is (``dir``, ``None`` when off), how many compiled kernels it holds and their size (bytes)."""
    root = cache_dir()
    if root is None or not root.exists():
        return {"dir": None if root is None else str(root), "files": 0, "bytes": 0}
    files = list(root.rglob("*.nbc"))
    return {"dir": str(root), "files": len(files), "bytes": sum(f.stat().st_size for f in files)}


def clear_cache() -> int:
    """Remove every compiled kernel of the cache folder; returns how many files went."""
    root = cache_dir()
    if root is None or not root.exists():
        return 0
    n = 0
    for f in root.rglob("*.nbc"):
        f.unlink(missing_ok=True)
        n += 1
    return n


def njit(fn=None, **options):
    """``numba.njit`` whose compiled code is kept on disk across processes (see the module docstring).

    Functions compiled with ``inline="always"`` are never cached themselves: they exist only inside
    the kernels that call them, which are.  ``cache`` is ignored (pnd decides).
    """
    options.pop("cache", None)

    def wrap(f):
        disp = numba.njit(**options)(f)
        if options.get("inline", "never") != "always":
            enable_cache(disp)
        return disp

    return wrap(fn) if fn is not None else wrap


__all__ = ["njit", "enable_cache", "cache_dir", "cache_stats", "cache_info", "clear_cache", "fingerprint"]
