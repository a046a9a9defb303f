"""Every DVC stage depends on every source file its script can import, so that no code
change leaves a result stale while ``dvc status`` says all is clean.

The closure is found statically: every ``import`` of an ``advcomm`` module in the stage
script and, transitively, in the modules it imports (imports inside functions included,
since a lazy import still runs), plus each imported module's parent packages. A
registry's ``"module:Class"`` entries count as imports of the module that resolves them
(:data:`RESOLVERS`), because that is where the import happens.
"""

from __future__ import annotations

import ast
import io
import re
import tokenize
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src"
REGISTRIES = SRC / "advcomm" / "registries.py"
# module that resolves a registry's entries -> the registry's name in registries.py
RESOLVERS = {
    "advcomm.scenarios.registry": "SCENARIOS",
    "advcomm.params": "SCENARIOS",  # validates each scenario section with its Config
    "advcomm.agents.registry": "AGENT_TYPES",
    "advcomm.detection.detectors": "DETECTORS",
    "advcomm.detection.base": "DETECTORS",  # TemporalDetector.load picks the class
}
# registry -> its plug-in package (``LazyRegistry.package``)
PLUGIN_PACKAGES = {
    "SCENARIOS": "advcomm.scenarios",
    "AGENT_TYPES": "advcomm.agents",
    "DETECTORS": "advcomm.detection",
}
SCRIPT = re.compile(r"python (stages/\w+\.py)")


def module_file(name: str) -> Path | None:
    path = SRC.joinpath(*name.split("."))
    for candidate in (path.with_suffix(".py"), path / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def module_name(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def registry_entries(registry: str) -> set[str]:
    """Modules named by one registry's ``"module:Class"`` entries in registries.py."""
    tree = ast.parse(REGISTRIES.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == registry for t in node.targets
        ):
            return {
                c.value.split(":")[0]
                for c in ast.walk(node.value)
                if isinstance(c, ast.Constant) and isinstance(c.value, str) and ":" in c.value
            }
    raise AssertionError(f"no registry {registry} in {REGISTRIES}")


def package_modules(package: str) -> set[str]:
    """Every module of ``package``: a plug-in there is imported by name, unlisted."""
    folder = SRC.joinpath(*package.split("."))
    return {module_name(path) for path in folder.glob("*.py")}


def imported_modules(path: Path) -> set[str]:
    """``advcomm`` modules that ``path`` imports, anywhere in the file."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            found |= {f"{node.module}.{alias.name}" for alias in node.names}
    modules = {name for name in found if name.split(".")[0] == "advcomm" and module_file(name)}
    if path.suffix == ".py" and path.is_relative_to(SRC):
        resolver = RESOLVERS.get(module_name(path))
        if resolver:
            modules |= registry_entries(resolver) | package_modules(PLUGIN_PACKAGES[resolver])
    return modules


def closure(script: Path) -> set[Path]:
    """Every source file under src/ that running ``script`` can import."""
    seen: set[Path] = set()
    todo = [script]
    while todo:
        for name in imported_modules(todo.pop()):
            parts = name.split(".")
            for depth in range(1, len(parts) + 1):  # the module and its packages
                path = module_file(".".join(parts[:depth]))
                if path is not None and path not in seen:
                    seen.add(path)
                    todo.append(path)
    return seen


def stages() -> dict[str, tuple[str, list[str]]]:
    """Stage family -> (its script, its deps) from dvc.yaml."""
    found = {}
    for name, stage in yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"].items():
        body = stage.get("do", stage)
        script = SCRIPT.search(body["cmd"])
        assert script, f"stage {name}: no 'python stages/<script>.py' in its cmd"
        found[name] = (script.group(1), [str(d) for d in body.get("deps", [])])
    return found


def uncovered(files: set[Path], deps: list[str]) -> list[str]:
    relative = [f.relative_to(ROOT).as_posix() for f in files]
    return sorted(
        f for f in relative if not any(f == d or f.startswith(d.rstrip("/") + "/") for d in deps)
    )


@pytest.mark.parametrize("stage", sorted(stages()))
def test_stage_depends_on_every_source_file_it_imports(stage):
    script, deps = stages()[stage]
    assert script in deps, f"{stage} does not depend on its own script {script}"
    missing = uncovered(closure(ROOT / script), deps)
    assert not missing, f"dvc.yaml stage {stage} lacks deps on {missing}"


def test_the_check_finds_a_removed_dep():
    script, deps = stages()["train_coop"]
    files = closure(ROOT / script)
    graph = SRC / "advcomm" / "comms" / "graph.py"
    assert graph in files  # the policy builds its communication graph there
    assert uncovered(files, [d for d in deps if d != "src/advcomm/comms"]) == [
        "src/advcomm/comms/__init__.py",
        *[
            f.relative_to(ROOT).as_posix()
            for f in sorted(files)
            if f.parent.name == "comms" and f.name != "__init__.py"
        ],
    ]


def test_registry_entries_are_edges_of_their_resolver():
    files = closure(ROOT / "stages" / "train_detector.py")
    assert SRC / "advcomm" / "detection" / "zscore.py" in files


def test_plugin_packages_are_the_registries():
    from advcomm import registries

    for name, package in PLUGIN_PACKAGES.items():
        assert getattr(registries, name).package == package


def code_without_comments(path: Path) -> str:
    """``path``'s text without comments (``#`` to the end of a line; YAML and Python)."""
    if path.suffix == ".py":
        tokens = tokenize.generate_tokens(io.StringIO(path.read_text()).readline)
        return " ".join(t.string for t in tokens if t.type != tokenize.COMMENT)
    lines = (line.split(" #")[0] for line in path.read_text().splitlines())
    return "\n".join(line for line in lines if not line.lstrip().startswith("#"))


def test_dvc_yaml_and_the_stages_name_no_scenario():
    """Stages loop over params.yaml's scenario sections: adding one edits neither."""
    from advcomm.registries import SCENARIOS

    names = re.compile(rf"\b({'|'.join(SCENARIOS)})\b", re.IGNORECASE)
    for path in [ROOT / "dvc.yaml", *sorted((ROOT / "stages").glob("*.py"))]:
        text = code_without_comments(path)
        if path.suffix == ".yaml":
            text = "\n".join(
                line for line in text.splitlines() if not line.lstrip().startswith("#")
            )
        assert not names.search(text), f"{path.name} names a scenario: {names.search(text)[0]}"


PLACEHOLDERS = ("${key}", "${item.scenario}")  # a foreach's and a matrix's scenario


def stage_params() -> dict[str, tuple[str, list[str]]]:
    """Stage family -> (its script, its params) from dvc.yaml."""
    found = {}
    for name, stage in yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"].items():
        body = stage.get("do", stage)
        found[name] = (SCRIPT.search(body["cmd"]).group(1), [str(p) for p in body["params"]])
    return found


def load_script(script: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(Path(script).stem, ROOT / script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


PER_SEED = sorted(
    name
    for name, (script, _) in stage_params().items()
    if "run_per_seed(" in (ROOT / script).read_text()
)


def test_the_per_seed_stages_are_the_computing_ones():
    # train x5, collect x3, message worth, detector, score, rollouts x2, multi, defences
    assert len(PER_SEED) == 15


@pytest.mark.parametrize("stage", PER_SEED)
def test_a_seeds_reuse_key_covers_exactly_the_stages_dvc_params(stage):
    """A finished seed is kept only while the params DVC re-runs the stage for are
    unchanged: its stamp's keys are the stage's dvc.yaml params, less ``seeds``."""
    script, params = stage_params()[stage]
    assert "seeds" in params
    placeholder = next((p for p in PLACEHOLDERS if any(p in k for k in params)), "")
    keys = load_script(script).reuse_keys(placeholder)
    assert sorted(keys) == sorted(p for p in params if p != "seeds")
