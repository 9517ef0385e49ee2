"""`cosmos lsp`: the language server for editors (LSP over stdio; the `[lsp]` extra)."""

from __future__ import annotations

from cosmos_lang.errors import CosmosError

INSTALL = "pip install 'cosmos-lang[lsp]'"


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "lsp",
        help="the language server for editors: errors as you type, completion, hover, go to definition, rename",
        description="Serve the Language Server Protocol over standard input and output, for an editor to start "
        "(VS Code: the extension in editors/vscode; Neovim: docs/editors.md). It shows the errors of `cosmos "
        "check` as you type (the parser's and the checker's: units, reach, joint limits along paths, obstacles), "
        "completes the language's words and the names in scope, shows a name's declaration and value or a "
        "keyword's entry of the language reference on hover, goes to a name's definition (across includes), "
        "finds its references and renames it. Nothing is printed to the terminal: the editor talks to it. "
        f"Needs the [lsp] extra: {INSTALL}.",
    )
    parser.add_argument("--stdio", action="store_true", help="talk over standard input and output (the default and only "
                        "transport; accepted because editors' clients pass it)")
    parser.set_defaults(run=run)


def run(args) -> int:
    from importlib.util import find_spec

    missing = [name for name in ("pygls", "lsprotocol") if find_spec(name) is None]
    if missing:
        raise CosmosError(f"`cosmos lsp` needs {' and '.join(missing)}, which {'is' if len(missing) == 1 else 'are'} not installed",
                          hint=INSTALL)
    import os
    import sys

    from cosmos_lang.lsp.server import main

    main()
    # the server closed standard output when the editor said `exit`: the command line's final flush must not fail
    sys.stdout = open(os.devnull, "w", encoding="utf-8")
    return 0
