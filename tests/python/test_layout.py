"""The package's layout is true: every module sits in a stage, imports point one way along the
stages (a stage imports only itself and the stages before it), and no modules import each other in
a circle. Read from the source (every import, those inside functions too), nothing is imported."""
import ast
from pathlib import Path

from conftest import ROOT

PACKAGE = ROOT / "export" / "bodiffusion"
# In pipeline order: each may import itself and the ones before it. `core` is the base of all.
STAGES = ["core", "data", "model", "synthesis", "browser", "evaluation"]
ROOT_MODULES = {"bodiffusion", "bodiffusion.__main__", "bodiffusion.cli"}  # above every stage


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imports_of(name: str, path: Path, known: set[str]) -> set[str]:
    """The package's modules that `name` imports anywhere in its file."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            # `from .x import y` imports module x.y where y is one, else x itself
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        else:
            continue
        found.update(t for t in targets if t in known)
    return found


def stage_of(name: str) -> int:
    if name in ROOT_MODULES:
        return len(STAGES)
    return STAGES.index(name.split(".")[1])


def graph() -> dict[str, set[str]]:
    mods = modules()
    return {name: imports_of(name, path, set(mods)) for name, path in mods.items()}


def test_every_module_sits_in_a_stage():
    for name in modules():
        assert name in ROOT_MODULES or name.split(".")[1] in STAGES, \
            f"{name} is in no stage: put it in one of {STAGES} (or add a stage to STAGES, in order)"
    for folder in PACKAGE.iterdir():
        if folder.is_dir() and folder.name != "__pycache__":
            assert folder.name in STAGES, f"{folder.name}/ is not a stage listed in STAGES"
            assert (folder / "__init__.py").exists(), f"{folder.name}/ has no __init__.py"


def test_imports_point_one_way_along_the_stages():
    wrong = [f"{name} ({STAGES[stage_of(name)] if stage_of(name) < len(STAGES) else 'root'}) imports "
             f"{target} ({STAGES[stage_of(target)] if stage_of(target) < len(STAGES) else 'root'})"
             for name, targets in graph().items() for target in sorted(targets)
             if stage_of(target) > stage_of(name)]
    assert not wrong, "imports against the stage order " + " → ".join(STAGES) + ":\n" + "\n".join(wrong)


def test_no_import_cycles():
    edges = graph()
    done, path = set(), []

    def visit(name):
        if name in path:
            raise AssertionError("import cycle: " + " → ".join(path[path.index(name):] + [name]))
        if name in done:
            return
        path.append(name)
        for target in sorted(edges[name]):
            if target != name and not name.startswith(target + "."):  # a package's own __init__ is no cycle
                visit(target)
        path.pop()
        done.add(name)

    for name in sorted(edges):
        visit(name)


def test_the_walk_sees_the_imports():
    """The checks above would pass on a walk that found nothing."""
    edges = graph()
    assert "bodiffusion.core.skeleton" in edges["bodiffusion.data.retarget"]
    assert "bodiffusion.model.train" in edges["bodiffusion.synthesis.inference"]  # imported inside a function
    assert "bodiffusion.evaluation.evaluate" in edges["bodiffusion.cli"]
