"""pnd.learn serves any scene: none of its modules imports a scene, at import time or in any function."""
import ast
import pathlib
import subprocess
import sys

import numpy as np

import pnd.learn

LEARN = pathlib.Path(pnd.learn.__file__).parent


def _imports(path):
    """Every module named by an import statement anywhere in ``path`` (functions included)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            out.append(node.module or "")
        elif isinstance(node, ast.ImportFrom):
            out.append("." * node.level + (node.module or ""))
    return out


def test_no_learn_module_imports_a_scene():
    files = sorted(LEARN.glob("*.py"))
    assert len(files) >= 10
    bad = {f.name: m for f in files for m in _imports(f) if m.startswith("pnd.scenes") or m.startswith("..scenes")}
    assert bad == {}


def test_every_learn_module_imports_with_scenes_blocked():
    # a fresh interpreter in which importing pnd.scenes fails: every pnd.learn module must still import
    mods = [f"pnd.learn.{f.stem}" for f in sorted(LEARN.glob("*.py")) if f.stem != "__init__"]
    code = ("import sys\nsys.modules['pnd.scenes'] = None\n"
            + "".join(f"import {m}\n" for m in mods)
            + "assert not any(k.startswith('pnd.scenes') and sys.modules[k] is not None for k in sys.modules)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


class _Sim:
    """A stand-in simulation: records hooks, and calls the neuron hooks on ``tick()``."""

    def __init__(self):
        self.hooks = []

    def add_hook(self, fn, at, name):
        h = (fn, at, name)
        self.hooks.append(h)
        return h

    def remove_hook(self, h):
        self.hooks.remove(h)

    def tick(self):
        for fn, at, _ in list(self.hooks):
            if at == "neuron":
                fn(self)


def test_controller_applies_the_policy_or_the_pending_action_at_the_neuron_tick():
    from pnd.learn.control import NeuronController

    sim, applied = _Sim(), []
    q = np.array([0.1, 0.7, 0.2])
    c = NeuronController(sim, lambda: np.array([1.0, 2.0]), lambda: q, applied.append, name="t").install()
    c.install()  # twice: still one hook
    assert [h[2] for h in sim.hooks] == ["t"]
    sim.tick()
    assert applied == []  # neither a policy nor a pending action: nothing is set
    c.policy = lambda obs, qv: int(np.argmax(qv)) + int(obs.sum())
    sim.tick()
    assert applied == [4] and c.action == 4 and list(c.obs) == [1.0, 2.0]
    c.pending = 0  # a given action wins over the policy, once
    sim.tick()
    sim.tick()
    assert applied == [4, 0, 4]
    c.remove()
    c.remove()
    assert sim.hooks == [] and not c.installed
