"""`compile_source` and `compile_file`: a program's text to its plan."""

from __future__ import annotations

from pathlib import Path

from cosmos_lang.lang.plan import Plan
from cosmos_lang.lang.source import CompileError, Span


def compile_source(text: str, filename: str = "<input>", *, root: str | Path | None = None) -> Plan:
    """Compile a program; user errors raise `CompileError` (all of them at once: `CompileErrors`).

    `root` is the folder its `include`s may read from (default: none for text, the file's folder
    for `compile_file`).
    """
    from cosmos_lang.lang.compile import Compiler

    return Compiler(filename, text, Path(root) if root is not None else None).compile()


def compile_file(path: str | Path) -> Plan:
    path = Path(path)
    try:
        text = path.read_bytes()
    except OSError as exc:
        raise CompileError(f"cannot read the file ({exc.strerror})", Span(str(path), 1, 1, 1, 1)) from None
    try:
        source = text.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise CompileError(f"the file is not UTF-8 text (byte {exc.start})", Span(str(path), 1, 1, 1, 2)) from None
    return compile_source(source, str(path), root=path.resolve().parent)
