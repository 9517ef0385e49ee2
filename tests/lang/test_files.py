"""Reading a program's files (cosmos_lang/lang/files.py): regular files only, UTF-8, errors that say why and where."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from cosmos_lang import compile_file
from cosmos_lang.lang.files import UnreadableProgram
from cosmos_lang.lang.parsing import parse
from cosmos_lang.lang.source import CompileError, CompileErrors

HANG_GUARD_S = 300.0  # not a timing assertion: a compile that reads a FIFO never ends; this only stops the test


def errors(path) -> list[CompileError]:
    try:
        compile_file(path)
    except CompileErrors as many:
        return many.errors
    except CompileError as one:
        return [one]
    return []


def compile_in_a_process(path: Path) -> str:
    """`compile_file(path)` in a child process, its one-line outcome; a hang is a test failure, not a hung suite."""
    code = (
        "import sys\nfrom cosmos_lang import compile_file\nfrom cosmos_lang.lang.source import CompileError\n"
        f"try:\n    compile_file({str(path)!r})\n    print('compiled')\n"
        "except CompileError as e:\n    print((e.errors if hasattr(e, 'errors') else [e])[0].message)\n"
    )
    try:
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=HANG_GUARD_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"compiling {path.name} did not end (it blocks on a file that is not a regular file)")
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_is_never_opened_as_a_program_or_an_include(tmp_path):
    os.mkfifo(tmp_path / "pipe.cos")
    (tmp_path / "main.cos").write_text('include "pipe.cos"\nwait 1 s\n')
    assert compile_in_a_process(tmp_path / "main.cos") == "cannot read 'pipe.cos': it is not a regular file but a FIFO (named pipe)"
    assert compile_in_a_process(tmp_path / "pipe.cos") == "cannot read the program: it is not a regular file but a FIFO (named pipe)"


def test_a_program_that_is_not_a_regular_file_says_what_it_is(tmp_path):
    with pytest.raises(UnreadableProgram) as caught:
        compile_file(tmp_path)
    assert caught.value.reason == "it is a directory" and caught.value.message == "cannot read the program: it is a directory"
    if Path("/dev/null").exists():
        with pytest.raises(UnreadableProgram) as caught:
            compile_file("/dev/null")
        assert caught.value.reason == "it is not a regular file but a character device"
    with pytest.raises(UnreadableProgram) as caught:
        compile_file(tmp_path / "missing.cos")
    assert caught.value.reason == "no such file" and caught.value.filename == str(tmp_path / "missing.cos")
    assert isinstance(caught.value, CompileError)  # what callers of compile_file catch


def test_an_include_that_is_a_directory_or_missing_is_an_error_at_the_include(tmp_path):
    (tmp_path / "parts.cos").mkdir()
    (tmp_path / "main.cos").write_text('include "parts.cos"\ninclude "none.cos"\n')
    found = errors(tmp_path / "main.cos")
    assert [(e.line, e.message) for e in found] == [
        (1, "cannot read 'parts.cos': it is a directory"),
        (2, "cannot read 'none.cos': no such file"),
    ]


def test_a_byte_that_is_not_utf8_is_reported_at_its_line_and_column(tmp_path):
    path = tmp_path / "latin.cos"
    path.write_bytes(b'tool peg\nlet x = 1\nprint "caf\xe9 cr\xe8me"\n')
    [error] = errors(path)
    assert (error.line, error.column) == (3, 11)  # not 1:1
    assert "not UTF-8" in error.message and "0xE9" in error.message and "'é'" in error.message
    assert "save the file as UTF-8" in error.hint
    shown = error.format().splitlines()
    assert shown[1] == '    print "caf\ufffd cr\ufffdme"' and shown[2] == "    " + " " * 10 + "^"
    # after multi-byte characters the column counts characters, not bytes
    path.write_bytes('# é中\nlet s = "ü" '.encode("utf-8") + b"\xff\n")
    [error] = errors(path)
    assert (error.line, error.column) == (2, 13)


def test_a_byte_that_is_not_utf8_in_an_include_is_reported_in_that_file(tmp_path):
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "old.cos").write_bytes(b"const a = 1\n# \xa9 1998\n")
    (tmp_path / "main.cos").write_text('tool peg\ninclude "parts/old.cos"\n')
    [error] = errors(tmp_path / "main.cos")
    assert error.filename == str(tmp_path / "parts" / "old.cos") and (error.line, error.column) == (2, 3)
    assert error.notes == (f"included at {tmp_path / 'main.cos'}:2:1",)


def test_parse_of_bytes_locates_a_bad_byte():
    with pytest.raises(CompileError) as caught:
        parse(b"wait 1 s\nwait 2 s\nwait \x80 s\n", "b.cos")
    assert (caught.value.line, caught.value.column) == (3, 6)
