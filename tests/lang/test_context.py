"""The compiler's explicit shape: the statement modules use only what `CompileContext` declares."""

import ast as pyast
from dataclasses import fields
from pathlib import Path

import pytest

from cosmos_lang.lang import context
from cosmos_lang.lang.compile import Compiler
from cosmos_lang.lang.context import CompileContext
from cosmos_lang.lang.scope import BindingKind

LANG = Path(context.__file__).parent
STATEMENT_MODULES = ("statements.py", "flow.py", "motion.py", "compile.py")
DECLARED = {f.name for f in fields(CompileContext)} | {
    name for name, value in vars(CompileContext).items() if callable(value) and not name.startswith("__")
}


def _ctx_attributes(path: Path) -> set[tuple[str, int]]:
    """Every `ctx.NAME` a module reads or writes, with its line."""
    tree = pyast.parse(path.read_text(encoding="utf-8"))
    return {
        (node.attr, node.lineno)
        for node in pyast.walk(tree)
        if isinstance(node, pyast.Attribute) and isinstance(node.value, pyast.Name) and node.value.id == "ctx"
    }


@pytest.mark.parametrize("module", STATEMENT_MODULES)
def test_statement_modules_use_only_what_the_context_declares(module):
    used = _ctx_attributes(LANG / module)
    assert used, f"{module} no longer takes a context: update STATEMENT_MODULES"
    undeclared = sorted((name, line) for name, line in used if name not in DECLARED)
    assert not undeclared, f"{module} uses context attributes CompileContext does not declare: {undeclared}"


def test_the_context_refuses_state_it_does_not_declare():
    ctx = Compiler("p.cos", "wait 1 s\n", None).ctx
    with pytest.raises(AttributeError):
        ctx.stray = 1  # slots: a module cannot hang its own state on the context


def test_the_context_starts_with_the_builtin_names():
    names = Compiler("p.cos", "wait 1 s\n", None).ctx.globals.names
    assert {"world", "pi", "qn"} <= set(names)
    assert all(names[n].kind is BindingKind.BUILTIN for n in ("world", "pi", "qn"))
