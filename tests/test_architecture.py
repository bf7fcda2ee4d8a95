"""The walls of the code base: the packages in a declared order of layers, each importing only
from the layers below it (counting imports inside functions and modules named in strings, so none
can hide there), no import cycles between modules, every module importable first in a fresh
process, and the body model and detector libraries used only behind their adapters."""

import ast
import re
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "garmentkit"
#: Third-party libraries each allowed only under one place of the package.
WALLED = {"anny": ("garmentkit/body/",), "mediapipe": ("garmentkit/frontend/detector.py",)}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
#: A string naming a module (``"garmentkit.synth.stage"`` or ``"garmentkit.synth.stage:SynthesizeStage"``).
MODULE_STRING = re.compile(r"^(garmentkit(?:\.\w+)+)(?::\w+)?$")

#: The layers, lowest first: a module may import from its own layer and the layers below, never
#: above. Units are garmentkit's subpackages and top-level modules; a module named here by its full
#: dotted path (below ``garmentkit.``) is placed on its own.
LAYERS: list[tuple[str, set[str]]] = [
    ("core", {"errors", "paths", "atomic", "o3d", "geometry", "camera", "rotations", "config_checks", "cache_keys",
              "keypoint_calibration", "body2d", "metrics", "ray_cluster", "worker_processes", "adam"}),
    ("body", {"body"}),
    ("render", {"render"}),
    ("viewer", {"viewer"}),
    ("garment", {"garment"}),
    ("plugin registry", {"plugins"}),
    ("frontend", {"frontend"}),
    ("stage interface", {"stages"}),
    ("synth", {"synth"}),
    ("model", {"model"}),
    ("data", {"data"}),
    ("photo", {"photo"}),
    ("train", {"train"}),
    ("universal", {"universal"}),
    ("evaluate/retargeting", {"evaluate", "retargeting"}),
    ("seam", {"seam"}),
    ("benchmark", {"benchmark"}),
    ("config", {"config_schema", "config"}),
    ("composition root", {"components"}),
    ("edge", {"pipeline", "api", "batch", "cli", "plugins.builtin", "__main__", ""}),
]


def imports(path: Path) -> set[str]:
    """Every module ``path`` imports, anywhere in the file (top level or inside functions), and every
    garmentkit module a string in it names (``importlib`` and entry-point style). Importing a
    submodule also imports its parent packages; those implicit edges are left out."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            submodules = {f"{node.module}.{alias.name}" for alias in node.names} & set(MODULES)
            found.update(submodules or {node.module})  # `from pkg import module` names the module
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and MODULE_STRING.match(node.value):
            found.add(MODULE_STRING.match(node.value).group(1))
    return found


def layer_of(module: str) -> int:
    """The index in ``LAYERS`` of a garmentkit module (its own entry, else its unit's)."""
    inner = module.removeprefix("garmentkit").removeprefix(".")
    for candidate in (inner, inner.split(".")[0]):
        for index, (_, units) in enumerate(LAYERS):
            if candidate in units:
                return index
    raise AssertionError(f"{module} is in no layer of tests/test_architecture.py: LAYERS; add its package there")


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    """Each import of a module from a higher layer, as 'a (layer) imports b (layer)'."""
    found = []
    for module, targets in sorted(graph.items()):
        for target in sorted(targets):
            if layer_of(target) > layer_of(module):
                found.append(f"{module} ({LAYERS[layer_of(module)][0]}) imports {target} ({LAYERS[layer_of(target)][0]})")
    return found


def internal_graph() -> dict[str, set[str]]:
    return {name: {m for m in imports(path) if m in MODULES and m != name} for name, path in MODULES.items()}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on_stack, found, counter = {}, {}, [], set(), [], [0]

    def visit(node: str) -> None:
        index[node] = low[node] = counter[0]
        counter[0] += 1
        stack.append(node)
        on_stack.add(node)
        for other in sorted(graph[node]):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in on_stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    sys.setrecursionlimit(10_000)
    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_cycle_finder_finds_cycles():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_every_module_has_a_layer_and_imports_only_downwards():
    graph = internal_graph()
    assert upward_imports(graph) == []


def test_the_layer_check_catches_a_planted_upward_import(tmp_path):
    """An upward import is found whether written as an import (even inside a function) or as a string."""
    planted = tmp_path / "planted.py"
    planted.write_text("def f():\n    from garmentkit.components import load_garment\n"
                       "TARGET = 'garmentkit.benchmark.stage:BenchmarkStage'\n")
    graph = internal_graph()
    graph["garmentkit.synth.dataset"] |= {m for m in imports(planted) if m in MODULES}
    assert upward_imports(graph) == [
        "garmentkit.synth.dataset (synth) imports garmentkit.benchmark.stage (benchmark)",
        "garmentkit.synth.dataset (synth) imports garmentkit.components (composition root)"]


def test_no_import_cycles_between_modules():
    graph = internal_graph()
    assert len(graph) > 50
    assert cycles(graph) == []


def test_every_module_imports_first_in_a_fresh_process():
    """Each module imported with no garmentkit module loaded before it (third-party ones stay
    loaded, so the whole check is one process)."""
    script = (
        "import importlib, sys\n"
        f"names = {sorted(m for m in MODULES if not m.endswith('__main__'))!r}\n"
        "failed = []\n"
        "for name in names:\n"
        "    for loaded in [m for m in sys.modules if m == 'garmentkit' or m.startswith('garmentkit.')]:\n"
        "        del sys.modules[loaded]\n"
        "    try:\n"
        "        importlib.import_module(name)\n"
        "    except Exception as exc:\n"
        "        failed.append(f'{name}: {type(exc).__name__}: {exc}')\n"
        "print('\\n'.join(failed))\n"
        "sys.exit(1 if failed else 0)\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr


def test_body_model_and_detector_libraries_stay_behind_their_adapters():
    for name, path in MODULES.items():
        where = str(path.relative_to(PACKAGE.parent))
        for library, allowed in WALLED.items():
            if any(m == library or m.startswith(library + ".") for m in imports(path)):
                assert where.startswith(allowed), f"{where} imports {library} (allowed only in {allowed})"
