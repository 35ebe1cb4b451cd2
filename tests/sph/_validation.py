"""Load the validation scenes in examples/validation as modules."""
import importlib.util
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2] / "examples" / "validation"


def load(name):
    spec = importlib.util.spec_from_file_location(f"pnd_validation_{name}", ROOT / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
