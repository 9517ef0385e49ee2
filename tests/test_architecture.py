"""The architecture's rules, checked on the source (docs/architecture.md).

* Data flows one way: a package imports only packages of a lower rank.
* Only the parser imports lark.
* Only the plant steps or resets MuJoCo state (the benchmarks time `mj_step` on scratch copies).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "cosmos_lang"

# rank of each subpackage (or top-level module) of cosmos_lang; equal ranks may not import each other
RANKS = {  # the pipeline's order: source -> AST -> check -> plan -> control -> plant -> recording -> replay
    "errors": 0, "wording": 0,  # wording: counted nouns for messages, used by every stage
    "resources": 1, "platform_info": 1, "geometry": 1,
    "robot": 2,  # the arm model, which the checker (reach) and the controller both use
    "setpoints": 3,  # the plain values a plan hands to the controller
    "lang": 4, "pygments_lexer": 4,  # source -> AST -> checked program -> plan
    "control": 5,
    "plant": 6,
    "recording": 7,
    "runtime": 8,
    "validation": 9, "plots": 9, "sweeps": 9,
    "bench": 10,  # times the stages before it, the sweeps' backends too
    "viz": 10,
    "repl": 11, "lsp": 11,  # front ends of the language: the REPL, the editor's language server
    "cli": 12,
    "__init__": 13,  # the public API: run_file, compile_file, load_recording
}
ALLOWED = {("runtime", "__init__"), ("cli", "__init__"), ("lsp", "__init__")}  # for cosmos_lang.__version__ (recordings, --version)
MUTATING_MUJOCO = re.compile(r"\bmujoco\.(mj_step|mj_step1|mj_step2|mj_forward|mj_kinematics|mj_resetData|mj_setState|mj_resetDataKeyframe)\s*\(")


def _unit(path: Path) -> str:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return parts[0]


def _imports(path: Path) -> list[str]:
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append(node.module)
        elif isinstance(node, ast.Import):
            found.extend(alias.name for alias in node.names)
    return found


SOURCES = sorted(PACKAGE.rglob("*.py"))


def test_every_package_has_a_rank():
    assert {_unit(p) for p in SOURCES} <= set(RANKS), {_unit(p) for p in SOURCES} - set(RANKS)


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_data_flows_one_way(path):
    here = _unit(path)
    for module in _imports(path):
        parts = module.split(".")
        if parts[0] != "cosmos_lang":
            continue
        there = parts[1] if len(parts) > 1 else "__init__"
        if there == here or (here, there) in ALLOWED:
            continue
        assert RANKS[there] < RANKS[here], f"{path.relative_to(PACKAGE)} ({here}) imports {module} ({there}), a later stage"


def test_only_the_parser_imports_lark():
    importers = {str(p.relative_to(PACKAGE)) for p in SOURCES if any(m.split(".")[0] == "lark" for m in _imports(p))}
    assert importers and all(name.startswith("lang/parsing/") for name in importers), importers


def test_only_the_plant_steps_mujoco():
    offenders = []
    for path in SOURCES:
        unit = _unit(path)
        if unit in ("plant", "bench"):  # bench: on scratch copies (mj_copyData), to time a bare step
            continue
        if MUTATING_MUJOCO.search(path.read_text(encoding="utf-8")):
            offenders.append(str(path.relative_to(PACKAGE)))
    assert not offenders, offenders
