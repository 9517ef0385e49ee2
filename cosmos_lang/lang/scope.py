"""Names in scope while a program is compiled: what each name is bound to, and where it was declared."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from cosmos_lang.lang.source import Span


class BindingKind(StrEnum):
    """What a name stands for (the word shown in messages and by the REPL's `names`)."""

    CONST = "const"
    LET = "let"  # the only kind a program may assign again
    FRAME = "frame"
    PARAM = "param"  # a procedure's parameter, inside its body
    PROC = "proc"
    OBJECT = "object"  # an obstacle or a fixture
    CAPTURED = "captured"  # `here NAME`: a pose known at run time
    FLAG = "flag"  # `until ... as NAME`: true at run time if that condition stopped the motion
    BUILTIN = "builtin"  # world, the named configurations, pi


@dataclass
class Binding:
    kind: BindingKind
    value: object  # a `lang.values` value; None for flags and captured frames
    span: Span
    depth: int = 0  # how many run-time branches deep it was declared


@dataclass
class Scope:
    parent: Scope | None = None
    names: dict[str, Binding] = field(default_factory=dict)

    def lookup(self, name: str) -> Binding | None:
        scope = self
        while scope is not None:
            if name in scope.names:
                return scope.names[name]
            scope = scope.parent
        return None

    def all_names(self) -> set[str]:
        names, scope = set(), self
        while scope is not None:
            names |= set(scope.names)
            scope = scope.parent
        return names

    def child(self) -> Scope:
        return Scope(self)
