"""`cosmos lsp`: the Language Server Protocol over stdio (pygls), for .cos programs in an editor.

Diagnostics on open and on every change: a change starts an analysis at once unless one is running, and the
changes that arrive meanwhile are analysed together when it ends (the latest text only), so a fast typist
never queues analyses and the first keystroke is not delayed by a timer. Analyses run on one worker
thread; the protocol's loop stays free to answer hovers and completions from the latest analysis.
Columns: the language counts characters (code points); every position crossing the protocol is converted
to and from the encoding agreed with the client (UTF-16 by default, UTF-8 for Neovim) on the file's lines.
"""

from __future__ import annotations

import asyncio
import traceback
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from lsprotocol import types
from pygls.exceptions import JsonRpcException
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from cosmos_lang import __version__
from cosmos_lang.lang.source import CompileError, Span
from cosmos_lang.lsp import editing
from cosmos_lang.lsp.analysis import Analysis, analyse
from cosmos_lang.lsp.symbols import SymbolKind

SOURCE = "cosmos"
SYMBOL_KINDS = {
    SymbolKind.CONST: types.SymbolKind.Constant, SymbolKind.LET: types.SymbolKind.Variable,
    SymbolKind.FRAME: types.SymbolKind.Struct, SymbolKind.OBSTACLE: types.SymbolKind.Object,
    SymbolKind.FIXTURE: types.SymbolKind.Object, SymbolKind.PROC: types.SymbolKind.Function,
    SymbolKind.PARAM: types.SymbolKind.Variable, SymbolKind.CAPTURED: types.SymbolKind.Struct,
    SymbolKind.FLAG: types.SymbolKind.Boolean,
}
COMPLETION_KINDS = {
    editing.CompletionKind.KEYWORD: types.CompletionItemKind.Keyword, editing.CompletionKind.NAME: types.CompletionItemKind.Variable,
    editing.CompletionKind.FUNCTION: types.CompletionItemKind.Function, editing.CompletionKind.UNIT: types.CompletionItemKind.Unit,
}


REQUEST_FAILED = -32803  # LSP's code for a request the server understood and refused (a rename to a taken name)


def code_point_range(span: Span) -> types.Range:
    """A 1-based, end-exclusive span as a 0-based range in code points (at least one character wide)."""
    end_line, end_column = span.end_line, span.end_column
    if (end_line, end_column) <= (span.line, span.column):
        end_line, end_column = span.line, span.column + 1
    return types.Range(types.Position(span.line - 1, span.column - 1), types.Position(end_line - 1, end_column - 1))


class CosmosServer(LanguageServer):
    def __init__(self) -> None:
        super().__init__("cosmos-lsp", __version__)
        self.analyses: dict[str, Analysis] = {}  # by document URI: the latest finished analysis
        self._pending: dict[str, asyncio.Task] = {}
        self._dirty: set[str] = set()
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="cosmos-analysis")
        self._published: dict[str, set[str]] = {}  # document URI -> the URIs it published diagnostics to
        self._named: dict[str, Analysis] = {}  # by URI: the latest analysis that parsed (names for completion)

    # -- positions: the language's (1-based, code points) and the client's ------------------------------------
    def _lines(self, analysis: Analysis | None, filename: str) -> list[str]:
        if analysis is not None and Path(filename).resolve() == analysis.path:
            return analysis.text.split("\n")
        if analysis is not None and analysis.table is not None and analysis.table.file_lines(filename):
            return analysis.table.file_lines(filename)
        try:
            return Path(filename).read_text(encoding="utf-8").split("\n")
        except (OSError, UnicodeDecodeError):
            return []

    def to_range(self, span: Span, analysis: Analysis | None = None) -> types.Range:
        return self.workspace.position_codec.range_to_client_units(self._lines(analysis, span.filename), code_point_range(span))

    def cursor(self, uri: str, position: types.Position) -> tuple[Analysis, int, int]:
        """(the document's analysis, 1-based line and column in code points) of a client's position."""
        analysis = self.analysis(uri)
        at = self.workspace.position_codec.position_from_client_units(analysis.text.split("\n"), position)
        return analysis, at.line + 1, at.character + 1

    def location(self, span: Span, analysis: Analysis) -> types.Location:
        return types.Location(uri=from_fs_path(str(Path(span.filename).resolve())), range=self.to_range(span, analysis))

    def diagnostic(self, error: CompileError, analysis: Analysis) -> types.Diagnostic:
        message = error.message + (f"\nhint: {error.hint}" if error.hint else "") + "".join(f"\nnote: {n}" for n in error.notes)
        return types.Diagnostic(range=self.to_range(error.span, analysis), message=message,
                                severity=types.DiagnosticSeverity.Error, source=SOURCE)

    def schedule(self, uri: str) -> None:
        """Analyse the document now, or once the running analysis ends."""
        self._dirty.add(uri)
        if uri not in self._pending:
            self._pending[uri] = asyncio.ensure_future(self._analyse_while_dirty(uri))

    async def _analyse_while_dirty(self, uri: str) -> None:
        try:
            while uri in self._dirty:
                self._dirty.discard(uri)
                document = self.workspace.get_text_document(uri)
                text, version, path = document.source, document.version, to_fs_path(uri) or uri
                try:
                    analysis = await asyncio.get_running_loop().run_in_executor(self._worker, analyse, text, path)
                except Exception:  # noqa: BLE001 - a bug of ours: say so in the editor's log, keep serving
                    self.window_log_message(types.LogMessageParams(
                        type=types.MessageType.Error, message=f"cosmos lsp: analysing {uri} failed (a bug in COSMOS):\n"
                        + traceback.format_exc()))
                    continue
                if uri in self._dirty:
                    continue  # a newer text came in: publish only its analysis
                self.analyses[uri] = analysis
                if analysis.table is not None:
                    self._named[uri] = analysis
                self._publish(uri, analysis, version)
        finally:
            self._pending.pop(uri, None)

    def _publish(self, uri: str, analysis: Analysis, version: int | None) -> None:
        by_file: dict[str, list[types.Diagnostic]] = {uri: []}
        open_documents = set(self.workspace.text_documents)
        for error in analysis.errors:
            target = uri if Path(error.span.filename).resolve() == analysis.path else from_fs_path(str(Path(error.span.filename).resolve()))
            if target != uri and target in open_documents:
                continue  # an included file open in the editor: its own analysis (of its unsaved text) speaks for it
            by_file.setdefault(target, []).append(self.diagnostic(error, analysis))
        for stale in self._published.get(uri, set()) - set(by_file):  # an included file's errors fixed: clear them
            by_file[stale] = []
        self._published[uri] = {u for u, found in by_file.items() if found and u != uri}
        for target, found in by_file.items():
            self.text_document_publish_diagnostics(
                types.PublishDiagnosticsParams(uri=target, diagnostics=found, version=version if target == uri else None))

    def analysis(self, uri: str) -> Analysis:
        """The latest analysis of the document (made now if there is none yet)."""
        found = self.analyses.get(uri)
        if found is None:
            document = self.workspace.get_text_document(uri)
            found = self.analyses[uri] = analyse(document.source, to_fs_path(uri) or uri)
            if found.table is not None:
                self._named[uri] = found
        return found

    def for_completion(self, uri: str) -> Analysis:
        """The document's text as it is now, with the names of its latest analysis that parsed: a statement
        being typed does not parse, and the names declared above it are what completion needs then."""
        latest, text = self.analysis(uri), self.workspace.get_text_document(uri).source
        named = latest if latest.table is not None else self._named.get(uri, latest)
        return Analysis(latest.path, text, latest.errors, named.table, named.bindings, named.tools)


server = CosmosServer()


@server.feature(types.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: CosmosServer, params: types.DidOpenTextDocumentParams) -> None:
    ls.schedule(params.text_document.uri)


@server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
def did_change(ls: CosmosServer, params: types.DidChangeTextDocumentParams) -> None:
    ls.schedule(params.text_document.uri)


@server.feature(types.TEXT_DOCUMENT_DID_SAVE)
def did_save(ls: CosmosServer, params: types.DidSaveTextDocumentParams) -> None:
    for uri in list(ls.workspace.text_documents):  # the saved file may be included by any open program
        ls.schedule(uri)


@server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: CosmosServer, params: types.DidCloseTextDocumentParams) -> None:
    uri = params.text_document.uri
    ls.analyses.pop(uri, None)
    ls._named.pop(uri, None)
    for target in {uri} | ls._published.pop(uri, set()):
        ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=target, diagnostics=[]))


@server.feature(types.TEXT_DOCUMENT_COMPLETION, types.CompletionOptions(trigger_characters=[" ", "("]))
def completion(ls: CosmosServer, params: types.CompletionParams) -> types.CompletionList:
    uri = params.text_document.uri
    analysis = ls.for_completion(uri)
    at = ls.workspace.position_codec.position_from_client_units(analysis.text.split("\n"), params.position)
    items = editing.completions(analysis, at.line + 1, at.character + 1)
    return types.CompletionList(is_incomplete=False, items=[
        types.CompletionItem(label=c.label, kind=COMPLETION_KINDS[c.kind], detail=c.detail or None) for c in items])


@server.feature(types.TEXT_DOCUMENT_HOVER)
def hover(ls: CosmosServer, params: types.HoverParams) -> types.Hover | None:
    text = editing.hover(*ls.cursor(params.text_document.uri, params.position))
    if text is None:
        return None
    return types.Hover(contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=text))


@server.feature(types.TEXT_DOCUMENT_DEFINITION)
def definition(ls: CosmosServer, params: types.DefinitionParams) -> types.Location | None:
    analysis, line, column = ls.cursor(params.text_document.uri, params.position)
    span = editing.definition(analysis, line, column)
    return ls.location(span, analysis) if span is not None else None


@server.feature(types.TEXT_DOCUMENT_REFERENCES)
def references(ls: CosmosServer, params: types.ReferenceParams) -> list[types.Location]:
    analysis, line, column = ls.cursor(params.text_document.uri, params.position)
    return [ls.location(s, analysis) for s in editing.references(analysis, line, column, params.context.include_declaration)]


@server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
def document_symbols(ls: CosmosServer, params: types.DocumentSymbolParams) -> list[types.DocumentSymbol]:
    analysis = ls.analysis(params.text_document.uri)
    return [types.DocumentSymbol(name=symbol.name, kind=SYMBOL_KINDS[symbol.kind], detail=str(symbol.kind),
                                 range=ls.to_range(symbol.statement_span, analysis), selection_range=ls.to_range(symbol.name_span, analysis))
            for symbol in editing.outline(analysis)]


@server.feature(types.TEXT_DOCUMENT_PREPARE_RENAME)
def prepare_rename(ls: CosmosServer, params: types.PrepareRenameParams) -> types.Range | None:
    analysis, line, column = ls.cursor(params.text_document.uri, params.position)
    occurrence = editing.occurrence_at(analysis, line, column)
    return ls.to_range(occurrence.span, analysis) if occurrence is not None and occurrence.symbol is not None else None


@server.feature(types.TEXT_DOCUMENT_RENAME)
def rename(ls: CosmosServer, params: types.RenameParams) -> types.WorkspaceEdit:
    analysis, line, column = ls.cursor(params.text_document.uri, params.position)
    try:
        spans = editing.rename(analysis, line, column, params.new_name)
    except editing.RenameError as error:
        raise JsonRpcException(str(error), code=REQUEST_FAILED) from None  # refused, not a failure of the server
    changes: dict[str, list[types.TextEdit]] = {}
    for span in spans:
        changes.setdefault(from_fs_path(str(Path(span.filename).resolve())), []).append(
            types.TextEdit(range=ls.to_range(span, analysis), new_text=params.new_name))
    return types.WorkspaceEdit(changes=changes)


def main() -> None:
    server.start_io()
