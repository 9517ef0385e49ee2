"""`compile_source` and `compile_file`: a program's text to its plan."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from cosmos_lang.lang.plan import Plan


def compile_source(text: str, filename: str = "<input>", *, root: str | Path | None = None,
                   deviations: Mapping[str, float] | None = None) -> Plan:
    """Compile a program; user errors raise `CompileError` (all of them at once: `CompileErrors`).

    `root` is the folder its `include`s may read from (default: none for text, the file's folder
    for `compile_file`). `deviations`: the value drawn for each of the program's tolerances (by
    `Tolerance.label`, SI), as a sweep's trial gives them; without, every value is the nominal one.
    """
    from cosmos_lang.lang.compile import Compiler

    return Compiler(filename, text, Path(root) if root is not None else None, deviations=deviations).compile()


def compile_file(path: str | Path, *, deviations: Mapping[str, float] | None = None) -> Plan:
    """Compile the program in the file `path`: a regular file of UTF-8 text (`lang.files.read_program`).

    A path that cannot be read as a program raises `lang.files.UnreadableProgram` (a
    `CompileError` at `path:1:1`; `.reason` says why: "no such file", "it is a directory", "it
    is not a regular file but a character device", "permission denied").
    """
    from cosmos_lang.lang.files import read_program

    path = Path(path)
    return compile_source(read_program(path), str(path), root=path.resolve().parent, deviations=deviations)
