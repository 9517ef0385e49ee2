"""The language server (`cosmos lsp`): a program's errors, names and words for an editor.

analysis.py (parse once, compile, walk) -> symbols.py (declarations and uses) -> editing.py (what the editor
asks at a cursor) -> server.py (the protocol, pygls). Only server.py needs the `[lsp]` extra.
"""
