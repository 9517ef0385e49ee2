"""editors/vscode: the manifest, the TextMate grammar run on real text and, slow, the .vsix and extension.js.

The grammar is run by a small TextMate tokeniser written here with Python's `re`: VS Code runs it
with Oniguruma, and the grammar keeps to the part of Oniguruma's syntax that `re` reads the same
way (groups, classes, \\b, \\s, lookaheads; no \\h, \\G, possessive quantifiers, named backreferences
or variable-length lookbehinds). Keep new patterns in that subset, or this test no longer tells.

The slow tests run build.sh on a copy of the folder, then extension.js under Node with a stand-in
for VS Code's API (vscode_host.js) and a stand-in server (fake_lsp_server.py).
"""

from __future__ import annotations

import importlib.util
import json
import re
import shutil
import subprocess
import sys
import zipfile
from functools import cache
from pathlib import Path

import pytest
from pygments.token import Comment, Keyword, Name, Number, Operator, Punctuation, String, Whitespace

from cosmos_lang import pygments_lexer
from cosmos_lang.lang.parsing import keywords

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
EXTENSION = ROOT / "editors" / "vscode"
PACKAGE = json.loads((EXTENSION / "package.json").read_text(encoding="utf-8"))
SAMPLE = ROOT / "tests" / "lang" / "samples" / "every_construct.cos"
PROGRAMS = sorted((ROOT / "programs").glob("*.cos"))
BASE = "source.cosmos"
NEWLINE = "\n"
CAPTURES = {"match": "captures", "begin": "beginCaptures", "end": "endCaptures"}  # a rule's captures, by what matched

AXES = ("x", "y", "z", "rx", "ry", "rz")
# Where an axis name is a keyword: the grammar reads it as a name anywhere else (let x = 2 mm).
AXIS_CONTEXTS = (
    "print force {}",
    "comply in tool with {} hold {{ }}",
    "frame f = world vary {} 1 mm",
    "frame f = world vary x 1 mm, {} uniform 2 mm",
    "frame f = world vary x 1 mm, {} 2 mm",
)
LEXER_WORDS = {
    "proc", "true", "false", *pygments_lexer.DECLARATIONS, *pygments_lexer.KEYWORDS,
    *pygments_lexer.SHAPES, *pygments_lexer.BUILTINS, *pygments_lexer.PREDEFINED,
}


# ---------------------------------------------------------------- a TextMate tokeniser


class TextMate:
    """The rules of a TextMate grammar that it uses: match (+captures), begin/end (+captures), include."""

    def __init__(self, grammar: dict) -> None:
        self.grammar = grammar
        self.repository = grammar.get("repository", {})

    def leaves(self, patterns: list[dict]) -> list[dict]:
        """The match and begin rules of `patterns`, includes expanded, in order (the order breaks ties)."""
        out = []
        for rule in patterns:
            if "include" in rule:
                key = rule["include"]
                out += self.leaves([self.grammar if key == "$self" else self.repository[key.removeprefix("#")]])
            elif "match" in rule or "begin" in rule:
                out.append(rule)
            else:
                out += self.leaves(rule["patterns"])
        return out

    def tokenize(self, text: str) -> list[list[tuple[str, tuple[str, ...]]]]:
        """Each line's tokens as (text, scopes), found as VS Code finds them: line by line, each ending in "\\n"."""
        stack: list[dict] = []  # the begin/end rules open, across lines
        result = []
        for line in text.split("\n"):
            line += "\n"
            scopes: list[tuple[str, ...]] = [()] * len(line)
            pos = 0
            while pos < len(line):
                candidates = [("end", stack[-1], stack[-1]["end"])] if stack else []  # at a tie the end wins
                for rule in self.leaves(stack[-1].get("patterns", []) if stack else self.grammar["patterns"]):
                    candidates.append(("match", rule, rule["match"]) if "match" in rule else ("begin", rule, rule["begin"]))
                best = None
                for kind, rule, pattern in candidates:  # the earliest match wins; at a tie, the first rule
                    found = re.compile(pattern).search(line, pos)
                    if found and (best is None or found.start() < best[2].start()):
                        best = (kind, rule, found)
                end = best[2].start() if best else len(line)
                scopes[pos:end] = [self.open_scopes(stack)] * (end - pos)
                if best is None:
                    break
                kind, rule, found = best
                if kind == "end":
                    stack.pop()
                self.paint(scopes, found, self.open_scopes(stack), rule, CAPTURES[kind])
                if kind == "begin":
                    stack.append(rule)
                # a zero-width match that opens or closes nothing would be found again: step over a character
                pos = found.end() if found.end() > pos or kind != "match" else pos + 1
            result.append(self.merged(line[:-1], scopes))
        return result

    @staticmethod
    def open_scopes(stack: list[dict]) -> tuple[str, ...]:
        return (BASE, *(rule[key] for rule in stack for key in ("name", "contentName") if key in rule))

    @staticmethod
    def paint(scopes: list, found: re.Match, outer: tuple[str, ...], rule: dict, captures: str) -> None:
        own = (rule["name"],) if "name" in rule else ()
        scopes[found.start() : found.end()] = [outer + own] * (found.end() - found.start())
        for group, capture in rule.get(captures, {}).items():
            start, end = found.span(int(group))
            for k in range(max(start, 0), end):
                scopes[k] = (*scopes[k], capture["name"])

    @staticmethod
    def merged(line: str, scopes: list) -> list[tuple[str, tuple[str, ...]]]:
        """Runs of characters with the same scopes, as tokens."""
        tokens: list[tuple[str, tuple[str, ...]]] = []
        for char, scope in zip(line, scopes):
            if tokens and tokens[-1][1] == scope:
                tokens[-1] = (tokens[-1][0] + char, scope)
            else:
                tokens.append((char, scope))
        return tokens


@cache
def grammar() -> dict:
    path = EXTENSION / PACKAGE["contributes"]["grammars"][0]["path"]
    return json.loads(path.read_text(encoding="utf-8"))


def tokens(text: str) -> list[tuple[str, tuple[str, ...]]]:
    """The tokens of `text`, all lines, without pure whitespace."""
    lines = TextMate(grammar()).tokenize(text)
    return [(value, scopes) for line in lines for value, scopes in line if value.strip()]


def scope_of(text: str, word: str) -> tuple[str, ...]:
    """The scopes of the token that is exactly `word` in `text` (its last occurrence)."""
    found = [scopes for value, scopes in tokens(text) if value == word]
    assert found, f"{word!r} is not a token of {text!r}: {tokens(text)}"
    return found[-1]


# ---------------------------------------------------------------- the manifest


def test_the_manifest_contributes_the_cosmos_language_for_cos_files() -> None:
    contributes = PACKAGE["contributes"]
    [language] = contributes["languages"]
    assert language["id"] == "cosmos" and language["extensions"] == [".cos"] and "COSMOS" in language["aliases"]
    configuration = json.loads((EXTENSION / language["configuration"]).read_text(encoding="utf-8"))
    assert configuration["comments"]["lineComment"] == "#"
    [contribution] = contributes["grammars"]
    assert contribution["language"] == "cosmos"
    assert contribution["scopeName"] == grammar()["scopeName"] == BASE
    setting = contributes["configuration"]["properties"]["cosmos.server.command"]
    assert setting["type"] == "array" and setting["items"] == {"type": "string"}
    assert setting["default"] == ["cosmos", "lsp"]
    assert (EXTENSION / PACKAGE["main"]).is_file()
    assert PACKAGE["dependencies"]["vscode-languageclient"].startswith("^9")


def test_the_language_configuration_has_the_grammars_comments_and_brackets() -> None:
    lark = (ROOT / "grammar" / "cosmos.lark").read_text(encoding="utf-8")
    assert "COMMENT: /#[^\\n]*/" in lark
    configuration = json.loads((EXTENSION / "language-configuration.json").read_text(encoding="utf-8"))
    for open_, close in configuration["brackets"]:
        assert f'"{open_}"' in lark and f'"{close}"' in lark
    assert '"["' not in lark  # no square brackets in the language, so none in the configuration
    rules = configuration["indentationRules"]
    assert re.search(rules["increaseIndentPattern"], "proc lift() {  # up")
    assert not re.search(rules["increaseIndentPattern"], 'if a { stop } else { print "{" }')
    assert re.search(rules["decreaseIndentPattern"], "  } else {")


def test_every_regex_of_the_grammar_compiles() -> None:
    def regexes(node):
        if isinstance(node, dict):
            for key, value in node.items():
                yield from [value] if key in ("match", "begin", "end") else regexes(value)
        elif isinstance(node, list):
            for value in node:
                yield from regexes(value)

    found = list(regexes(grammar()))
    assert len(found) > 20
    for pattern in found:
        re.compile(pattern)


# ---------------------------------------------------------------- words


def contexts(word: str) -> list[str]:
    """Lines in which `word` is one of the language's words."""
    if word in AXES:
        return [context.format(word) for context in AXIS_CONTEXTS]
    lines = [f"{word}("] if word in pygments_lexer.BUILTINS else []  # a builtin only where it is called
    if word not in pygments_lexer.BUILTINS or word in keywords() or word in pygments_lexer.KEYWORDS:
        lines.append(word)  # a keyword on its own (joints is both: move joints to joints(...))
    return lines


@pytest.mark.parametrize("word", sorted(keywords() | LEXER_WORDS))
def test_every_word_is_highlighted_as_a_whole_word(word: str) -> None:
    for line in contexts(word):
        scopes = scope_of(line, word)
        assert len(scopes) > 1, f"{word!r} has no scope of its own in {line!r}"
    # inside a longer name the word is not a word: the name has no scope
    for name in {f"{word}_2", f"my{word}", f"{word}s"} - keywords() - LEXER_WORDS:
        assert tokens(f"{name}(" if word in pygments_lexer.BUILTINS else name)[0] == (name, (BASE,)), name


@pytest.mark.parametrize("text", ["let x = 2 mm", "move to trans(x, y, 2 mm) * rotz(rz)", "print x, y"])
def test_an_axis_name_elsewhere_is_a_name(text: str) -> None:
    for value, scopes in tokens(text):
        if value in AXES:
            assert scopes == (BASE,), (value, text)


# ---------------------------------------------------------------- programs


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("20 mm", [("20", "constant.numeric.cosmos"), ("mm", "keyword.other.unit.cosmos")]),
        ("1e3mm", [("1e3", "constant.numeric.cosmos"), ("mm", "keyword.other.unit.cosmos")]),
        ("0.5 N m", [("0.5", "constant.numeric.cosmos"), ("N m", "keyword.other.unit.cosmos")]),
        ("6 mm/2", [("6", "constant.numeric.cosmos"), ("mm", "keyword.other.unit.cosmos"),
                    ("/", "keyword.operator.arithmetic.cosmos"), ("2", "constant.numeric.cosmos")]),
        ("2 mms", [("2", "constant.numeric.cosmos"), ("mms", BASE)]),
        ("500 mm/s^2", [("500", "constant.numeric.cosmos"), ("mm/s^2", "keyword.other.unit.cosmos")]),
        ('print "a # b" # c', [("print", "keyword.other.cosmos"), ('"a # b"', "string.quoted.double.cosmos"),
                               ("#", "punctuation.definition.comment.cosmos"), ("c", "comment.line.number-sign.cosmos")]),
        ("proc lift(", [("proc", "storage.type.cosmos"), ("lift", "entity.name.function.cosmos"),
                        ("(", "punctuation.section.parens.begin.cosmos")]),
        ("proc # the name follows\n  lift() { stop }", [
            ("proc", "storage.type.cosmos"), ("#", "punctuation.definition.comment.cosmos"),
            ("the name follows", "comment.line.number-sign.cosmos"), ("lift", "entity.name.function.cosmos"),
            ("(", "punctuation.section.parens.begin.cosmos"), (")", "punctuation.section.parens.end.cosmos"),
            ("{", "punctuation.section.block.begin.cosmos"),
            ("stop", "keyword.control.cosmos"), ("}", "punctuation.section.block.end.cosmos")]),
        ("move joints to joints(qn)", [("move", "keyword.other.cosmos"), ("joints", "keyword.other.cosmos"),
                                       ("to", "keyword.other.cosmos"), ("joints", "support.function.builtin.cosmos"),
                                       ("(", "punctuation.section.parens.begin.cosmos"), ("qn", "support.constant.cosmos"),
                                       (")", "punctuation.section.parens.end.cosmos")]),
        ("k <= 3", [("k", BASE), ("<=", "keyword.operator.comparison.cosmos"), ("3", "constant.numeric.cosmos")]),
    ],
)
def test_specific_tokens(text: str, expected: list[tuple[str, str]]) -> None:
    assert [(value.strip(), scopes[-1]) for value, scopes in tokens(text)] == expected


def test_a_program_has_its_comments_strings_and_quantities_scoped() -> None:
    program = (ROOT / "programs" / "10_panda_peg_in_hole.cos").read_text(encoding="utf-8")
    found = tokens(program)
    assert any(scopes[-1] == "comment.line.number-sign.cosmos" and "Peg in hole" in value for value, scopes in found)
    assert any(scopes[-1] == "string.quoted.double.cosmos" and value.startswith('"the peg landed') for value, scopes in found)
    pairs = list(zip(found, found[1:]))
    assert (("60", (BASE, "constant.numeric.cosmos")), ("mm", (BASE, "keyword.other.unit.cosmos"))) in pairs
    assert (("200", (BASE, "constant.numeric.cosmos")), ("mm/s", (BASE, "keyword.other.unit.cosmos"))) in pairs


# The Pygments lexer's token types and the grammar's scopes, as one set of kinds.
def pygments_kind(token) -> str:
    for kind, name in ((Comment, "comment"), (String, "string"), (Keyword.Type, "unit"), (Number, "number"),
                       (Keyword, "keyword"), (Name.Builtin.Pseudo, "predefined"), (Name.Builtin, "builtin"),
                       (Name.Class, "shape"), (Name.Function, "function"), (Name, "name"),
                       (Operator, "operator"), (Punctuation, "punctuation")):
        if token in kind:
            return name
    raise AssertionError(token)


def scope_kind(scopes: tuple[str, ...]) -> str:
    scope = scopes[-1]
    for prefix, name in (("comment", "comment"), ("punctuation.definition.comment", "comment"), ("string", "string"),
                         ("keyword.other.unit", "unit"), ("constant.numeric", "number"), ("keyword.operator.logical", "keyword"),
                         ("keyword.operator", "operator"), ("keyword", "keyword"), ("storage", "keyword"),
                         ("constant.language", "keyword"), ("support.constant", "predefined"), ("support.function", "builtin"),
                         ("support.class", "shape"), ("entity.name.function", "function"), ("variable.language.axis", "axis"),
                         ("punctuation", "punctuation"), (BASE, "name")):
        if scope.startswith(prefix):
            return name
    raise AssertionError(scopes)


@pytest.mark.parametrize("path", [SAMPLE, *PROGRAMS], ids=lambda path: path.name)
def test_the_grammar_highlights_like_the_pygments_lexer(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    lexed = pygments_lexer.CosmosLexer(stripnl=False, ensurenl=False).get_tokens(text)
    expected = [" " if token is Whitespace else pygments_kind(token) for token, value in lexed for _ in value]
    got = []
    for line in TextMate(grammar()).tokenize(text):
        got += [" " if char.isspace() else scope_kind(scopes) for value, scopes in line for char in value] + [" "]
    got = got[: len(text)]
    for k, (mine, theirs) in enumerate(zip(got, expected)):
        if mine == " " or theirs == " ":
            continue
        where = f"{path.name}:{text.count(NEWLINE, 0, k) + 1}: {text[k:k + 20]!r}"
        # the lexer leaves every axis a name; the grammar marks one where the language reads an axis
        assert mine == theirs or (mine, theirs) == ("axis", "name"), f"{where} is {mine} here, {theirs} to Pygments"


# ---------------------------------------------------------------- the package


needs_npm = pytest.mark.skipif(not (shutil.which("npm") and shutil.which("node")), reason="needs Node.js and npm")


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of editors/vscode after build.sh: node_modules and the .vsix stay out of the tree."""
    folder = tmp_path_factory.mktemp("editors") / "vscode"
    shutil.copytree(EXTENSION, folder, ignore=shutil.ignore_patterns("node_modules", "*.vsix"))
    result = subprocess.run(["bash", "build.sh"], cwd=folder, capture_output=True, text=True, timeout=600, check=False)
    assert result.returncode == 0, f"build.sh failed:\n{result.stdout}\n{result.stderr}"
    return folder


@pytest.mark.slow
@needs_npm
def test_build_sh_packages_the_extension_with_its_dependencies(built: Path) -> None:
    vsix = built / f"{PACKAGE['name']}-{PACKAGE['version']}.vsix"
    with zipfile.ZipFile(vsix) as archive:
        names = set(archive.namelist())
    for name in ("package.json", "extension.js", "language-configuration.json", "syntaxes/cosmos.tmLanguage.json",
                 "node_modules/vscode-languageclient/package.json", "node_modules/vscode-languageclient/node.js"):
        name = f"extension/{name}"
        assert name in names, name
    assert not any(name.startswith(("extension/node_modules/@vscode/vsce", "extension/build.sh")) for name in names)


def host(built: Path, command: list[str]) -> dict:
    """What the extension did when activated with `command` as cosmos.server.command (tests/editors/vscode_host.js)."""
    result = subprocess.run(["node", str(HERE / "vscode_host.js"), str(built), json.dumps(command)],
                            capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


@pytest.mark.slow
@needs_npm
def test_the_extension_starts_the_server_with_the_command_as_written(built: Path, tmp_path: Path) -> None:
    log = tmp_path / "server.log"
    outcome = host(built, [sys.executable, str(HERE / "fake_lsp_server.py"), str(log), "lsp"])
    assert outcome == {"errors": [], "started": True}
    # no --stdio added; shutdown is a request, so it is logged before deactivate returns
    methods = log.read_text(encoding="utf-8").splitlines()[:3]
    assert methods == ["initialize ['lsp']", "initialized ['lsp']", "shutdown ['lsp']"]


@pytest.mark.slow
@needs_npm
@pytest.mark.skipif(importlib.util.find_spec("pygls") is None, reason="needs the [lsp] extra")
def test_the_extension_starts_cosmos_lsp(built: Path) -> None:
    cosmos = Path(sys.executable).parent / "cosmos"  # this environment's, whatever is on PATH
    assert host(built, [str(cosmos), "lsp"]) == {"errors": [], "started": True}


@pytest.mark.slow
@needs_npm
@pytest.mark.parametrize("command", [["cosmos-not-installed", "lsp"], [sys.executable, "-c", "pass"]],
                         ids=["not-found", "exits-at-once"])
def test_a_server_that_does_not_start_is_reported_with_the_install_hint(built: Path, command: list[str]) -> None:
    outcome = host(built, command)
    assert not outcome["started"]
    assert any("pip install 'cosmos-lang[lsp]'" in message for message in outcome["errors"]), outcome
