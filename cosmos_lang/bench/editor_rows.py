"""Bench rows for the editor: how long after a change `cosmos lsp` publishes the program's diagnostics.

A real client (pygls's) starts `cosmos lsp` as an editor does, opens a program, then changes one line at a
time (a speed typed anew, as a keystroke would) and times each change until the diagnostics of that version
arrive. The figure is the fastest of the changes (a latency's floor on a shared machine). Targets from the
editor issue: 0.15 s for a 100-line program, 1 s for a 2,000-line one.
"""

from __future__ import annotations

import asyncio
import sys
import tempfile
import time
from pathlib import Path

from cosmos_lang.bench.latency_rows import big_program
from cosmos_lang.bench.suite import BenchRow

TARGETS_S = {100: 0.15, 2000: 1.0}  # program lines -> the target [s]
DEADLINE_S = 300.0  # [s] a wait far beyond any analysis: only a server that hangs meets it


async def _latencies(folder: Path, lines: int, changes: int) -> list[float]:
    from lsprotocol import types
    from pygls.lsp.client import LanguageClient
    from pygls.uris import from_fs_path

    client = LanguageClient("cosmos-bench", "1")
    published: asyncio.Queue = asyncio.Queue()

    @client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    def on_diagnostics(params: types.PublishDiagnosticsParams) -> None:
        published.put_nowait(params)

    async def diagnostics_of(version: int) -> None:
        while (await asyncio.wait_for(published.get(), DEADLINE_S)).version != version:
            pass

    await client.start_io(sys.executable, "-m", "cosmos_lang.cli.main", "lsp")
    try:
        await client.initialize_async(types.InitializeParams(capabilities=types.ClientCapabilities(),
                                                             root_uri=from_fs_path(str(folder))))
        client.initialized(types.InitializedParams())
        uri = from_fs_path(str(folder / f"bench_{lines}.cos"))
        text = big_program(lines - 3)  # three lines of set-up, then the moves
        client.text_document_did_open(types.DidOpenTextDocumentParams(types.TextDocumentItem(uri=uri, language_id="cosmos", version=1, text=text)))
        await diagnostics_of(1)
        out = []
        for version in range(2, changes + 2):
            changed = text.replace("speed 200 mm/s", f"speed {200 + version} mm/s", 1)
            start = time.perf_counter()
            client.text_document_did_change(types.DidChangeTextDocumentParams(
                types.VersionedTextDocumentIdentifier(uri=uri, version=version), [types.TextDocumentContentChangeWholeDocument(text=changed)]))
            await diagnostics_of(version)
            out.append(time.perf_counter() - start)
        await client.shutdown_async(None)
        client.exit(None)
    finally:
        await client.stop()
    return out


def editor_rows(changes: int = 5) -> list[BenchRow]:
    """The diagnostics' latency after a change, per program size (reported as not run without the [lsp] extra)."""
    from importlib.util import find_spec

    if find_spec("pygls") is None:
        return [BenchRow("cosmos lsp: diagnostics after a change (not run: pip install 'cosmos-lang[lsp]')", float("nan"), "s", None)]
    rows = []
    with tempfile.TemporaryDirectory(prefix="cosmos-bench-") as folder:
        for lines, target in TARGETS_S.items():
            fastest = min(asyncio.run(_latencies(Path(folder), lines, changes)))
            rows.append(BenchRow(f"cosmos lsp: diagnostics {lines:,}-line program, after a change", fastest, "s", None,
                                 f"<= {target:g} s (absolute)", bool(fastest <= target)))
    return rows
