#!/usr/bin/env python3
"""check.py: the Vim syntax file against the VS Code grammar's annotated tests.

Every `editors/vscode/tests/*.egraph.test` holds source lines and assertion
lines (`//   ^^^ scope - excluded`). This script strips the assertions, has a
headless Vim highlight the source with `editors/vim`, and checks that each
asserted TextMate scope shows as the matching Vim syntax group (and that each
excluded one does not), so one set of annotated samples tests both editors.
Assertions on scopes Vim does not distinguish (punctuation, meta scopes) are
skipped. It also checks file type detection, the ftplugin's comment settings,
and the indent plugin: `gg=G` must leave `indent.egraph` (laid out by hand), and
`robot.egraph`, every example under `examples/` and every robot under `robots/` (laid
out by `egc fmt`) as they are, and must also give them back from flush-left lines (all but the continued lines of block comments, which the
indent plugin keeps as written).
"""

import glob
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
VIM_DIR = os.path.dirname(HERE)
TESTS = os.path.join(os.path.dirname(VIM_DIR), "vscode", "tests")
ROOT = os.path.dirname(os.path.dirname(VIM_DIR))
EXAMPLES = os.path.join(ROOT, "examples")
ROBOTS = os.path.join(ROOT, "robots")

# TextMate scope (prefix match, most specific first) -> Vim syntax group.
# "" is plain text: no group, or only the enclosing world/robot/learn block.
SCOPE_TO_GROUP = [
    ("constant.character.escape.eventgraph", "egEscape"),
    ("invalid.illegal.escape.eventgraph", "egEscapeError"),
    ("string.quoted.double.eventgraph", "egString"),
    ("comment.line.double-slash.eventgraph", "egLineComment"),
    ("comment.block.eventgraph", "egBlockComment"),
    ("storage.type.link.", "egEntryKeyword"),
    ("storage.type.joint.", "egEntryKeyword"),
    ("storage.type.", "egDeclaration"),
    ("entity.name.type.world.", "egWorldName"),
    ("entity.name.type.robot.", "egRobotName"),
    ("entity.name.type.link.", "egLinkName"),
    ("entity.name.type.joint.", "egJointName"),
    ("entity.name.type.port.", "egPortName"),
    ("entity.name.type.event.", "egEventName"),
    ("entity.name.type.control.", "egControlName"),
    ("keyword.other.on.", "egOn"),
    ("keyword.other.at.", "egAt"),
    ("keyword.other.learn.", "egLearnKeyword"),
    ("keyword.other.", "egKeyword"),
    ("keyword.operator.", "egOperator"),
    ("variable.other.port.", "egPortRef"),
    ("variable.other.event.", "egEventRef"),
    ("variable.other.link.", "egLinkRef"),
    ("constant.language.boolean.", "egBoolean"),
    ("constant.language.off.", "egOff"),
    ("constant.language.", "egConstant"),
    ("support.function.builtin.", "egBuiltin"),
    ("support.function.primitive.", "egPrimitive"),
    ("support.function.shape.", "egShape"),
    ("entity.name.function.primitive.", "egPrimitiveName"),
    ("constant.other.value.", "egLearnWord"),
    ("constant.numeric.", "egNumber"),
    ("variable.language.state.", "egState"),
    ("variable.language.link.", "egRobotPart"),
    ("variable.language.joint.", "egRobotPart"),
    ("variable.other.member.point.", "egPointSuffix"),
    ("variable.other.node.", "egPoint"),
    ("variable.parameter.property.", "egPropertyName"),
    ("variable.parameter.", "egArgName"),
    ("variable.other.property.world.", "egWorldKey"),
    ("variable.other.property.learn.", "egLearnKey"),
    ("variable.other.eventgraph", ""),
]
PLAIN = {"", "egWorldBlock", "egRobotBlock", "egLearnBlock"}

# `//`, carets or `<~~--`, then the required scopes, then ` - ` and the excluded ones.
ASSERTION = re.compile(r"^//(\s*)(\^+|<(~*)(-+))(.*)$")

DUMP_VIM = r"""
let s:out = []
call add(s:out, 'filetype ' . &filetype)
call add(s:out, 'commentstring ' . &commentstring)
call add(s:out, 'comments ' . &comments)
for s:l in range(1, line('$'))
  let s:names = []
  for s:c in range(1, max([1, col([s:l, '$']) - 1]))
    call add(s:names, synIDattr(synID(s:l, s:c, 1), 'name'))
  endfor
  call add(s:out, join(s:names, ' '))
endfor
call writefile(s:out, $EG_DUMP)
"""


def group_of(scope):
    for prefix, group in SCOPE_TO_GROUP:
        if scope.startswith(prefix):
            return group
    return None


def parse(path):
    """Source lines, and assertions (source index, from, to, required, excluded)."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    source, assertions = [], []
    for n, line in enumerate(lines[1:], start=2):
        m = ASSERTION.match(line)
        if m is None:
            source.append(line)
            continue
        if not source:
            sys.exit(f"{path}:{n}: assertion before any source line")
        if m.group(2).startswith("^"):
            start = 2 + len(m.group(1))
            end = start + len(m.group(2))
        else:
            start = len(m.group(3))
            end = start + len(m.group(4))
        parts = re.split(r"(?:^|\s)-(?:\s|$)", m.group(5), maxsplit=1)
        required = parts[0].split()
        excluded = parts[1].split() if len(parts) > 1 else []
        assertions.append((n, len(source) - 1, start, end, required, excluded))
    return source, assertions


def highlight(source):
    """Vim's settings, and per source line the syntax group name at each byte."""
    out = vim_run("\n".join(source) + "\n", DUMP_VIM)
    settings = dict(line.split(" ", 1) for line in out[:3])
    rows = [row.split(" ") for row in out[3 : 3 + len(source)]]
    return settings, rows


INDENT_VIM = r"""
silent normal! gg=G
call writefile(getline(1, '$'), $EG_DUMP)
"""


def vim_run(text, script_text):
    """Open `text` as an .egraph buffer in a headless Vim, run `script_text`, return $EG_DUMP."""
    with tempfile.TemporaryDirectory() as tmp:
        sample = os.path.join(tmp, "sample.egraph")
        dump = os.path.join(tmp, "dump.txt")
        script = os.path.join(tmp, "script.vim")
        with open(sample, "w", encoding="utf-8") as f:
            f.write(text)
        with open(script, "w", encoding="utf-8") as f:
            f.write(script_text)
        cmd = [
            "vim", "-N", "-u", "NONE", "-i", "NONE", "-n", "-es",
            "--cmd", "set rtp^=" + VIM_DIR.replace(" ", "\\ "),
            "-c", "filetype plugin indent on", "-c", "syntax on",
            "-c", "edit " + sample.replace(" ", "\\ "),
            "-c", "source " + script.replace(" ", "\\ "),
            "-c", "qa!",
        ]
        env = dict(os.environ, EG_DUMP=dump)
        subprocess.run(cmd, env=env, stdin=subprocess.DEVNULL, timeout=60, check=False)
        if not os.path.exists(dump):
            sys.exit("vim wrote nothing: is it installed and working?")
        with open(dump, encoding="utf-8") as f:
            return f.read().split("\n")


def block_comment_lines(lines):
    """Per line, whether it starts inside a `/* */` comment, read as egc's scanner reads
    them: block comments do not nest, `//` and strings hide `/*`, a string ends at the
    end of its line."""
    flags, inside = [], False
    for line in lines:
        flags.append(inside)
        i = 0
        while i < len(line):
            if inside:
                end = line.find("*/", i)
                if end < 0:
                    break
                inside, i = False, end + 2
            elif line.startswith("//", i):
                break
            elif line.startswith("/*", i):
                inside, i = True, i + 2
            elif line[i] == '"':
                i += 1
                while i < len(line) and line[i] != '"':
                    i += 2 if line[i] == "\\" else 1
                i += 1
            else:
                i += 1
    return flags


def reindent_failures(name, want):
    """Failures of `gg=G` on the lines `want`, as they are and from flush-left lines."""
    kept = block_comment_lines(want)
    flush = [line if keep else line.lstrip() for line, keep in zip(want, kept)]
    failures = []
    for how, lines in (("as laid out", want), ("from flush-left lines", flush)):
        got = vim_run("\n".join(lines) + "\n", INDENT_VIM)
        if got and got[-1] == "":
            got.pop()
        if len(got) != len(want):
            failures.append(f"{name}: re-indented {how}, {len(got)} lines come out of {len(want)}")
            continue
        wrong = [(n, w, g) for n, (w, g) in enumerate(zip(want, got), start=1) if w != g]
        for n, w, g in wrong[:5]:
            failures.append(f"{name}:{n}: re-indented {how}: `{g}`, want `{w}`")
        if len(wrong) > 5:
            failures.append(f"{name}: re-indented {how}, {len(wrong) - 5} more lines differ")
    return failures


def check_indent():
    """Failures of re-indenting the samples, the examples and the robots, and how many
    files were re-indented."""
    files = [os.path.join(HERE, "indent.egraph"), os.path.join(HERE, "robot.egraph")]
    failures = []
    for where in (EXAMPLES, ROBOTS):
        found = sorted(glob.glob(os.path.join(where, "**", "*.egraph"), recursive=True))
        if not found:
            failures.append(f"no .egraph files in {where}")
        files += found
    for path in files:
        with open(path, encoding="utf-8") as f:
            want = f.read().rstrip("\n").split("\n")
        name = os.path.relpath(path, ROOT)
        failures += reindent_failures(name, want)
    return failures, len(files)


def main():
    files = sorted(glob.glob(os.path.join(TESTS, "*.egraph.test")))
    if not files:
        sys.exit(f"no tests in {TESTS}")
    failures, checked, skipped = [], 0, 0
    settings = None
    for path in files:
        name = os.path.basename(path)
        source, assertions = parse(path)
        settings, rows = highlight(source)
        for n, src, start, end, required, excluded in assertions:
            want = [g for g in map(group_of, required) if g is not None]
            # Scopes that Vim does not tell apart (`==` and `=` are both
            # egOperator) cannot be excluded there.
            avoid = [g for g in map(group_of, excluded) if g is not None and g not in want]
            if not want and not avoid:
                skipped += 1
                continue
            checked += 1
            text = source[src]
            for col in range(start, min(end, len(text))):
                got = rows[src][col] if col < len(rows[src]) else ""
                got_class = "" if got in PLAIN else got
                if want and got_class != want[-1]:
                    failures.append(f"{name}:{n}: `{text[col]}` at column {col + 1} of "
                                    f"`{text.strip()}` is {got or 'plain'}, want {want[-1] or 'plain'}")
                    break
                if got_class in avoid:
                    failures.append(f"{name}:{n}: `{text[col]}` at column {col + 1} of "
                                    f"`{text.strip()}` must not be {got_class or 'plain'}")
                    break
    expected = {
        "filetype": "eventgraph",
        "commentstring": "// %s",
    }
    for key, value in expected.items():
        if settings.get(key) != value:
            failures.append(f"&{key} is `{settings.get(key)}`, want `{value}`")
    if "://" not in settings.get("comments", "").split(","):
        failures.append(f"&comments `{settings.get('comments')}` lacks `//` line comments")
    indent_failures, reindented = check_indent()
    failures += indent_failures
    for failure in failures:
        print(failure)
    status = "FAILED" if failures else "ok"
    print(f"vim syntax: {status}: {checked} assertions checked, {skipped} skipped "
          f"(no Vim counterpart), re-indent {'ok' if not indent_failures else 'FAILED'} "
          f"on {reindented} files, {len(failures)} failures, {len(files)} files")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
