"""The ``pnd`` command.

    pnd info peristalsis --preset tiny      # plan, node and edge counts, stable dt of a scene
    pnd info my_scene.py                    # a file whose build() returns a Graph or a Simulation
    pnd train --preset tiny --episodes 300  # the flagship (same options as examples/peristalsis.py)
    pnd evaluate runs/tiny --seeds 3
    pnd render runs/tiny
    pnd validate poiseuille                 # a validation case shipped in pnd/validation/
    pnd validate --list
    pnd --version

Every subcommand has ``--help``.
"""
from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

FLAGSHIP = ("train", "evaluate", "render")


def _checkout_cases() -> dict[str, Path]:
    """Cases in ``examples/validation/`` of a source checkout (none in an installed package)."""
    d = Path(__file__).resolve().parents[1] / "examples" / "validation"
    return {p.stem: p for p in sorted(d.glob("*.py")) if not p.stem.startswith("_")} if d.is_dir() else {}


def _cases() -> dict[str, Path | None]:
    """Every validation case: the packaged ones (value None), then the checkout's others (their file)."""
    from pnd.validation import case_names

    cases: dict[str, Path | None] = {n: None for n in case_names()}
    for n, p in _checkout_cases().items():
        cases.setdefault(n, p)
    return dict(sorted(cases.items()))


def _load_file(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    if spec is None or spec.loader is None:
        raise SystemExit(f"pnd: cannot load {path}")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _scene_sim(name: str, preset: str | None, seed: int):
    import pnd

    if name.endswith(".py"):
        path = Path(name)
        if not path.is_file():
            raise SystemExit(f"pnd info: no file {path}")
        mod = _load_file(path)
        if not hasattr(mod, "build"):
            raise SystemExit(f"pnd info: {path} has no build() function")
        obj = mod.build()
        if isinstance(obj, tuple):
            obj = obj[0]
    elif name == "peristalsis":
        from pnd.scenes import peristalsis

        obj = peristalsis.build(preset or "laptop", seed=seed)
    else:
        raise SystemExit(f"pnd info: unknown scene {name!r}; give 'peristalsis' or a .py file with build()")
    if hasattr(obj, "sim"):
        return obj.graph if hasattr(obj, "graph") else obj.sim.graph, obj.sim
    if isinstance(obj, pnd.Simulation):
        return obj.graph, obj
    if isinstance(obj, pnd.Graph):
        return obj, None
    raise SystemExit(f"pnd info: build() returned {type(obj).__name__}, expected a Graph, a Simulation or a scene")


def cmd_info(args) -> int:
    import pnd

    graph, sim = _scene_sim(args.scene, args.preset, args.seed)
    print(graph)
    if sim is None:
        from pnd.solver.stability import stable_dt

        print(stable_dt(graph))
        return 0
    print(sim.plan)
    print(sim.stable_dt())
    n = sum(ns.n for ns in graph.nodes.values())
    print(f"nodes: {n} in {len(graph.nodes)} sets; edge sets: {len(graph.edges)}; dt = {sim.dt:g} s")
    return 0


def cmd_validate(args) -> int:
    cases = _cases()
    if args.list or not args.case:
        print("validation cases:", ", ".join(cases))
        return 0
    if args.case not in cases:
        print(f"pnd validate: unknown case {args.case!r}; choose one of {list(cases)}", file=sys.stderr)
        return 2
    path = cases[args.case]
    if path is None:
        from pnd.validation import load

        mod = load(args.case)
    else:
        mod = _load_file(path)
    if hasattr(mod, "main"):
        return int(mod.main(args.rest) or 0)
    res = mod.run()
    for k, v in res.items():
        print(f"{k}: {v}")
    return 0


def cmd_cache(args) -> int:
    """``pnd cache [--clear]``: where compiled kernels are kept (``PND_CACHE_DIR``), how many, how large."""
    from pnd import jit

    if args.clear:
        print(f"removed {jit.clear_cache()} compiled kernels")
    info = jit.cache_info()
    if info["dir"] is None:
        print("kernel cache: off (PND_CACHE_DIR=off)")
    else:
        print(f"kernel cache: {info['dir']}: {info['files']} compiled kernels, {info['bytes'] / 1e6:.1f} MB "
              f"(set PND_CACHE_DIR to move it, PND_CACHE_DIR=off to turn it off; removing it is always safe)")
    return 0


def version() -> str:
    """``pnd <version> (python <version>, numpy, numba)``: what ``pnd --version`` prints."""
    import platform

    import numba
    import numpy

    import pnd

    return f"pnd {pnd.__version__} (python {platform.python_version()}, numpy {numpy.__version__}, numba {numba.__version__})"


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``pnd`` command; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in FLAGSHIP:
        from pnd.scenes.peristalsis.cli import main as flagship_main

        # the flagship's own parser, named after this command: "usage: pnd train ..."
        return int(flagship_main(argv, prog="pnd") or 0)
    ap = argparse.ArgumentParser(prog="pnd", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=version())
    sub = ap.add_subparsers(dest="cmd")
    p = sub.add_parser("info", help="print a scene's plan, counts and stable dt")
    p.add_argument("scene", help="'peristalsis' or a .py file with build()")
    p.add_argument("--preset", default=None, help="flagship preset (paper, laptop, tiny; default laptop)")
    p.add_argument("--seed", type=int, default=0, help="seed of the scene (default 0)")
    p.set_defaults(fn=cmd_info)
    p = sub.add_parser("validate", help="run a validation case (physics against an exact answer)")
    p.add_argument("case", nargs="?", help="case name (see --list)")
    p.add_argument("--list", action="store_true", help="list the cases")
    p.add_argument("rest", nargs=argparse.REMAINDER, help="options passed to the case")
    p.set_defaults(fn=cmd_validate)
    p = sub.add_parser("cache", help="where compiled kernels are kept, how many; --clear removes them")
    p.add_argument("--clear", action="store_true", help="remove every compiled kernel")
    p.set_defaults(fn=cmd_cache)
    for name in FLAGSHIP:
        sub.add_parser(name, help=f"flagship: {name} (see 'pnd {name} --help')", add_help=False)
    args = ap.parse_args(argv)
    if not getattr(args, "fn", None):
        ap.print_help()
        return 0
    try:
        return args.fn(args)
    except Exception as exc:  # a clear one-line error, not a deep traceback
        from pnd.errors import PndError

        if isinstance(exc, PndError):
            print(f"pnd {args.cmd}: {exc}", file=sys.stderr)
            return 2
        raise


if __name__ == "__main__":
    sys.exit(main())
