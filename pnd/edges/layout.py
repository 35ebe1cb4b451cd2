"""Kernels that name the fields they use: ``dst.rho[i]``, ``acc.f[i, c]``, ``ef.k[e]``, ``p.r0``.

pnd's loops hand a pair or node function its data as tuples, in the order the kind declares
(``src_reads``, ``dst_reads``, ``writes + sets``, the edge fields, the parameters): fast, as numba
keeps a tuple of arrays in registers, but a kernel written against positions (``src[1][j]``,
``acc[IC][i]``) needs a comment to say what it reads.  :func:`by_name` lets it say so itself::

    @by_name(dst=("x", "x0"), acc=("f",), p=("k",))
    def tether(i, e, dst, ef, p, acc, L, per):
        for c in range(dst.x.shape[1]):
            acc.f[i, c] -= p.k * (dst.x[i, c] - dst.x0[i, c])

Before numba sees the function, each ``<tuple>.<name>`` is rewritten into ``<tuple>[<position>]``
from the layout given (PySPH names its arguments ``d_rho``, ``s_m`` for the same reason).  The
compiled code is the one the positional kernel gives, so speed and every bit of the result are
unchanged; a name the layout lacks is refused when the module is imported, naming the tuple, the
field and the layout.  The function's closure variables become globals of the rewritten one
(numba freezes both alike), and its line numbers stay those of its source.
"""
from __future__ import annotations

import ast
import inspect
import textwrap
import types
from typing import Callable

from pnd.errors import GraphError

TUPLES = ("src", "dst", "acc", "ef", "p")
"""The argument names :func:`by_name` rewrites: source and destination fields, accumulators, edge
fields, parameters."""


class _Rewrite(ast.NodeTransformer):
    def __init__(self, layout: dict[str, tuple[str, ...]], optional: dict[str, tuple[str, ...]], where: str) -> None:
        self.layout = layout
        self.optional = optional
        self.where = where

    def visit_Attribute(self, node: ast.Attribute):
        self.generic_visit(node)
        base = node.value
        if isinstance(base, ast.Name) and base.id in self.layout:
            names = self.layout[base.id]
            if node.attr in names:
                at = names.index(node.attr)
            elif node.attr in self.optional.get(base.id, ()):
                at = len(names)  # past the end: only in a branch numba prunes (a constant False)
            else:
                raise GraphError(f"{self.where}: {base.id}.{node.attr}: {base.id} holds {names}, "
                                 f"not {node.attr!r}")
            sub = ast.Subscript(value=ast.Name(id=base.id, ctx=ast.Load()), slice=ast.Constant(at), ctx=node.ctx)
            return ast.copy_location(sub, node)
        return node


def by_name(optional: dict[str, tuple[str, ...]] | None = None, **layout: tuple[str, ...]) -> Callable:
    """Decorator: rewrite ``src.<name>``, ``dst.<name>``, ``acc.<name>``, ``ef.<name>``, ``p.<name>``
    into positions of the given layout (see the module docstring); returns a plain Python function
    (compile it with ``pnd.jit.njit(inline="always")`` as any pair function).

    Parameters
    ----------
    src, dst, acc, ef, p : tuple of str
        The names of the tuple's entries, in their order (a kind's ``src_reads``, ``dst_reads``,
        ``writes + sets``, its edge fields, its ``params()``).
    optional : dict of tuple of str
        Names a configuration of the kernel may lack (e.g. ``{"acc": ("drho",)}`` for a force
        without the continuity term), used only under a branch on a constant that numba removes.
    """
    bad = set(layout) - set(TUPLES)
    if bad:
        raise GraphError(f"by_name: unknown tuples {sorted(bad)}; the kernels' tuples are {TUPLES}")
    layout = {k: tuple(v) for k, v in layout.items()}
    optional = {k: tuple(v) for k, v in (optional or {}).items()}

    def rewrite(fn: types.FunctionType) -> types.FunctionType:
        where = f"{fn.__module__}.{fn.__qualname__}"
        lines, first = inspect.getsourcelines(fn)
        tree = ast.parse(textwrap.dedent("".join(lines)))
        fdef = tree.body[0]
        if not isinstance(fdef, ast.FunctionDef):  # pragma: no cover - a lambda or class
            raise GraphError(f"by_name: {where} is not a function definition")
        fdef.decorator_list = []
        tree = _Rewrite(layout, optional, where).visit(tree)
        ast.increment_lineno(tree, first - 1)
        ast.fix_missing_locations(tree)
        code = compile(tree, inspect.getsourcefile(fn) or "<by_name>", "exec")
        scope = dict(fn.__globals__)
        for name, cell in zip(fn.__code__.co_freevars, fn.__closure__ or ()):
            scope[name] = cell.cell_contents
        exec(code, scope)
        out = scope[fdef.name]
        out.__qualname__ = fn.__qualname__
        out.__doc__ = fn.__doc__
        out.pnd_layout = layout  # what the kernel expects, for checks against its kind
        return out

    return rewrite


__all__ = ["by_name", "TUPLES"]
