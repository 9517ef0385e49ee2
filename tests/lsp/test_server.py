"""`cosmos lsp` driven by a real LSP client (pygls's) over stdio, as an editor drives it.

Each test starts the server as a process (`python -m cosmos_lang.cli.main lsp`), opens documents and waits
for what the server sends: no sleeps, a generous deadline on each wait (a busy machine is slow, not wrong).
"""

from __future__ import annotations

import asyncio
import sys
from pathlib import Path

import pytest

pytest.importorskip("pygls")
from lsprotocol import types  # noqa: E402
from pygls.exceptions import JsonRpcException  # noqa: E402
from pygls.lsp.client import LanguageClient  # noqa: E402
from pygls.uris import from_fs_path  # noqa: E402

DEADLINE_S = 120.0  # far beyond an analysis on a busy machine (a first one imports the compiler: ~1 s)

PARTS = """\
# parts.cos: the cell, included by main.cos
frame table_top = trans(500 mm, 0 mm, 250 mm) * rotx(180 deg)
"""

MAIN = """\
tool peg
start at qdown
include "parts.cos"
frame above = table_top * trans(0 mm, 0 mm, -50 mm)
move to above speed 200 mm/s
move to table_top speed 20 mm/s
"""


class Editor:
    """A client session: the server's diagnostics arrive in a queue per document."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.client = LanguageClient("cosmos-tests", "1")
        self.diagnostics: dict[str, asyncio.Queue] = {}
        self.versions: dict[str, int] = {}

        @self.client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def published(params: types.PublishDiagnosticsParams) -> None:
            self.queue(params.uri).put_nowait(params)

    def queue(self, uri: str) -> asyncio.Queue:
        return self.diagnostics.setdefault(uri, asyncio.Queue())

    async def start(self) -> None:
        await self.client.start_io(sys.executable, "-m", "cosmos_lang.cli.main", "lsp")
        await self.client.initialize_async(types.InitializeParams(
            capabilities=types.ClientCapabilities(), root_uri=from_fs_path(str(self.folder))))
        self.client.initialized(types.InitializedParams())

    async def stop(self) -> None:
        await self.client.shutdown_async(None)
        self.client.exit(None)
        await self.client.stop()

    async def ask(self, request: str, params):
        """The answer to a request (`text_document_hover`, ...), within the deadline."""
        return await asyncio.wait_for(getattr(self.client, f"{request}_async")(params), DEADLINE_S)

    def uri(self, name: str) -> str:
        return from_fs_path(str(self.folder / name))

    def open(self, name: str, text: str) -> str:
        uri = self.uri(name)
        self.versions[uri] = 1
        self.client.text_document_did_open(types.DidOpenTextDocumentParams(
            types.TextDocumentItem(uri=uri, language_id="cosmos", version=1, text=text)))
        return uri

    def change(self, uri: str, text: str) -> None:
        self.versions[uri] += 1
        self.client.text_document_did_change(types.DidChangeTextDocumentParams(
            types.VersionedTextDocumentIdentifier(uri=uri, version=self.versions[uri]),
            [types.TextDocumentContentChangeWholeDocument(text=text)]))

    async def diagnostics_of(self, uri: str, version: int | None = None) -> list[types.Diagnostic]:
        """The next diagnostics published for `uri` (of `version`, if given)."""
        while True:
            params = await asyncio.wait_for(self.queue(uri).get(), DEADLINE_S)
            if version is None or params.version == version:
                return params.diagnostics


def session(folder: Path, body) -> None:
    async def main():
        editor = Editor(folder)
        await editor.start()
        try:
            await body(editor)
        finally:
            await editor.stop()

    asyncio.run(main())


def position(text: str, needle: str, occurrence: int = 0, offset: int = 0) -> types.Position:
    """The 0-based position of the `occurrence`-th `needle` in `text` (plus `offset` characters)."""
    at = -1
    for _ in range(occurrence + 1):
        at = text.index(needle, at + 1)
    line = text.count("\n", 0, at)
    return types.Position(line, at - (text.rfind("\n", 0, at) + 1) + offset)


def test_a_diagnostic_at_the_errors_range_then_cleared_when_fixed(tmp_path):
    (tmp_path / "parts.cos").write_text(PARTS)
    wrong = MAIN.replace("speed 200 mm/s", "speed 200 mm")

    async def body(editor: Editor):
        uri = editor.open("main.cos", wrong)
        found = await editor.diagnostics_of(uri, 1)
        assert len(found) == 1, found
        d = found[0]
        assert d.severity == types.DiagnosticSeverity.Error and d.source == "cosmos"
        assert "speed" in d.message and "got a length" in d.message
        start = position(wrong, "speed 200 mm")  # the option and its value, as `cosmos check` marks it
        assert d.range.start == start
        assert d.range.end == types.Position(start.line, start.character + len("speed 200 mm"))
        editor.change(uri, MAIN)
        assert list(await editor.diagnostics_of(uri, 2)) == []

    session(tmp_path, body)


def test_the_checkers_errors_are_diagnostics_too(tmp_path):
    """Not only syntax: reach (a pose out of the arm's reach) and units, each at its own line."""
    (tmp_path / "parts.cos").write_text(PARTS)
    text = MAIN + "move to trans(3000 mm, 0 mm, 300 mm) speed 100 mm/s\nwait 2 mm\n"

    async def body(editor: Editor):
        uri = editor.open("main.cos", text)
        found = await editor.diagnostics_of(uri, 1)
        lines = sorted(d.range.start.line for d in found)
        assert lines == [6, 7], [(d.range.start.line, d.message) for d in found]

    session(tmp_path, body)


def test_completion_offers_a_declared_frame_and_the_grammars_words(tmp_path):
    (tmp_path / "parts.cos").write_text(PARTS)
    text = MAIN + "move to ab"

    async def body(editor: Editor):
        uri = editor.open("main.cos", text)
        await editor.diagnostics_of(uri, 1)
        at_name = position(text, "move to ab", offset=len("move to ab"))
        items = await editor.ask("text_document_completion", types.CompletionParams(
            types.TextDocumentIdentifier(uri), at_name))
        labels = {i.label: i for i in items.items}
        assert "above" in labels and "table_top" in labels  # this file's frame and the included one
        assert labels["above"].kind == types.CompletionItemKind.Variable
        assert "trans" in labels and "speed" not in labels  # a pose may start here; an option may not
        after_target = types.Position(at_name.line, 0)
        editor.change(uri, MAIN + "move to above ")
        await editor.diagnostics_of(uri, 2)
        items = await editor.ask("text_document_completion", types.CompletionParams(
            types.TextDocumentIdentifier(uri), types.Position(after_target.line, len("move to above "))))
        assert {"speed", "until", "blend", "profile"} <= {i.label for i in items.items}

    session(tmp_path, body)


def test_hover_shows_a_frames_pose_and_a_keywords_reference(tmp_path):
    (tmp_path / "parts.cos").write_text(PARTS)

    async def body(editor: Editor):
        uri = editor.open("main.cos", MAIN)
        await editor.diagnostics_of(uri, 1)
        shown = await editor.ask("text_document_hover", types.HoverParams(
            types.TextDocumentIdentifier(uri), position(MAIN, "above", 1, 2)))
        text = shown.contents.value
        assert "frame" in text and "above" in text
        assert "(500.0, 0.0, 300.0) mm" in text  # table_top moved 50 mm back along its z (pointing down)
        assert "rpy(180.0, 0.0, 0.0) deg" in text
        keyword = await editor.ask("text_document_hover", types.HoverParams(
            types.TextDocumentIdentifier(uri), position(MAIN, "move", 0, 1)))
        assert "move to FRAME" in keyword.contents.value and "language reference" in keyword.contents.value

    session(tmp_path, body)


def test_go_to_a_definition_in_an_included_file(tmp_path):
    (tmp_path / "parts.cos").write_text(PARTS)

    async def body(editor: Editor):
        uri = editor.open("main.cos", MAIN)
        await editor.diagnostics_of(uri, 1)
        found = await editor.ask("text_document_definition", types.DefinitionParams(
            types.TextDocumentIdentifier(uri), position(MAIN, "table_top", 1)))
        assert found.uri == editor.uri("parts.cos")
        assert found.range.start == position(PARTS, "table_top")
        assert found.range.end.character - found.range.start.character == len("table_top")
        symbols = await editor.ask("text_document_document_symbol", types.DocumentSymbolParams(
            types.TextDocumentIdentifier(uri)))
        assert [s.name for s in symbols] == ["above"]  # this file's own; table_top is parts.cos's

    session(tmp_path, body)


def test_rename_changes_every_use_in_every_file(tmp_path):
    (tmp_path / "parts.cos").write_text(PARTS)

    async def body(editor: Editor):
        uri = editor.open("main.cos", MAIN)
        await editor.diagnostics_of(uri, 1)
        edit = await editor.ask("text_document_rename", types.RenameParams(
            types.TextDocumentIdentifier(uri), position(MAIN, "table_top", 1, 1), "surface"))
        changes = edit.changes
        assert set(changes) == {uri, editor.uri("parts.cos")}
        assert len(changes[editor.uri("parts.cos")]) == 1 and len(changes[uri]) == 2

        def applied(text: str, edits) -> str:
            lines = text.split("\n")
            for e in sorted(edits, key=lambda e: (e.range.start.line, e.range.start.character), reverse=True):
                row = lines[e.range.start.line]
                lines[e.range.start.line] = row[: e.range.start.character] + e.new_text + row[e.range.end.character:]
            return "\n".join(lines)

        assert applied(MAIN, changes[uri]) == MAIN.replace("table_top", "surface")
        assert applied(PARTS, changes[editor.uri("parts.cos")]) == PARTS.replace("table_top", "surface")
        refs = await editor.ask("text_document_references", types.ReferenceParams(
            text_document=types.TextDocumentIdentifier(uri), position=position(MAIN, "above", 0),
            context=types.ReferenceContext(include_declaration=True)))
        assert len(refs) == 2
        with pytest.raises(JsonRpcException, match="word of the language") as refused:
            await editor.ask("text_document_rename", types.RenameParams(
                types.TextDocumentIdentifier(uri), position(MAIN, "above", 0), "move"))
        assert refused.value.code == -32803  # RequestFailed: refused, not an internal error

    session(tmp_path, body)


def test_a_rename_that_a_parameter_would_capture_is_refused(tmp_path):
    text = """tool peg
start at qdown
frame spot = trans(500 mm, 0 mm, 300 mm) * rotx(180 deg)
proc visit(target: frame) {
    move to target speed 100 mm/s
    move to spot speed 100 mm/s
}
visit(spot)
"""

    async def body(editor: Editor):
        uri = editor.open("main.cos", text)
        assert list(await editor.diagnostics_of(uri, 1)) == []
        with pytest.raises(JsonRpcException, match="already declared"):  # `spot` inside visit would mean its parameter
            await editor.ask("text_document_rename", types.RenameParams(
                types.TextDocumentIdentifier(uri), position(text, "spot", 0), "target"))

    session(tmp_path, body)


def test_columns_are_in_the_clients_encoding(tmp_path):
    """The language counts characters; a client counts UTF-16 units by default: past an emoji they differ."""
    text = 'tool peg\nprint "\U0001F600", 3 mm + 2 N\n'

    async def body(editor: Editor):
        uri = editor.open("main.cos", text)
        found = await editor.diagnostics_of(uri, 1)
        assert len(found) == 1
        line = text.split("\n")[1]
        start = line.index("3 mm") + 1  # the emoji is two UTF-16 units
        assert (found[0].range.start.line, found[0].range.start.character) == (1, start)

    session(tmp_path, body)


def test_completion_keeps_the_names_while_a_statement_is_half_typed(tmp_path):
    (tmp_path / "parts.cos").write_text(PARTS)

    async def body(editor: Editor):
        uri = editor.open("main.cos", MAIN)
        await editor.diagnostics_of(uri, 1)
        typing = MAIN + "move to "
        editor.change(uri, typing)  # `move to` alone does not parse
        assert len(await editor.diagnostics_of(uri, 2)) == 1
        items = await editor.ask("text_document_completion", types.CompletionParams(
            types.TextDocumentIdentifier(uri), types.Position(typing.count("\n"), len("move to "))))
        assert {"above", "table_top", "qn"} <= {i.label for i in items.items}

    session(tmp_path, body)
