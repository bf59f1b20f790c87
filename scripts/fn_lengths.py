#!/usr/bin/env python3
"""Print the length in lines of every Rust `fn` with a body, longest first.

Usage: fn_lengths.py [--min N] [--only NAME[,NAME...]] PATH...
PATH is a .rs file or a directory (searched recursively). A function's
length runs from its `fn` line to the line of its closing brace, both
included (doc comments and attributes are not counted). Braces are matched
after blanking comments, string/char literals (raw strings included), so a
`{` inside a string or comment does not count; lifetimes are not char
literals.
"""
import os
import re
import sys

FN_RE = re.compile(
    r'^\s*(?:pub(?:\([^)]*\))?\s+)?(?:default\s+)?(?:const\s+)?(?:async\s+)?'
    r'(?:unsafe\s+)?(?:extern\s+"[^"]*"\s+)?fn\s+([A-Za-z_][A-Za-z0-9_]*)'
)


def blank(src):
    """Return src with comments and literals replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(src)

    def keep_newlines(s):
        return ''.join('\n' if c == '\n' else ' ' for c in s)

    while i < n:
        c = src[i]
        if src.startswith('//', i):
            j = src.find('\n', i)
            j = n if j < 0 else j
            out.append(' ' * (j - i))
            i = j
        elif src.startswith('/*', i):
            depth, j = 1, i + 2
            while j < n and depth:
                if src.startswith('/*', j):
                    depth, j = depth + 1, j + 2
                elif src.startswith('*/', j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(keep_newlines(src[i:j]))
            i = j
        elif (m := re.compile(r'b?r(#*)"').match(src, i)) and (
            i == 0 or not (src[i - 1].isalnum() or src[i - 1] == '_')
        ):
            end = '"' + m.group(1)
            j = src.find(end, m.end())
            j = n if j < 0 else j + len(end)
            out.append(keep_newlines(src[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and src[j] != '"':
                j += 2 if src[j] == '\\' else 1
            j += 1
            out.append(keep_newlines(src[i:j]))
            i = j
        elif c == "'":
            # char literal: 'x', '\n', '\u{..}', '\''; otherwise a lifetime/label
            m = re.compile(r"'(?:\\u\{[0-9a-fA-F]+\}|\\x[0-9a-fA-F]{2}|\\.|[^\\'\n])'").match(src, i)
            if m:
                out.append(' ' * (m.end() - i))
                i = m.end()
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return ''.join(out)


def functions(path):
    with open(path, encoding='utf-8') as f:
        text = f.read()
    lines = blank(text).split('\n')
    result = []
    for start, line in enumerate(lines):
        m = FN_RE.match(line)
        if not m:
            continue
        # Find the body's opening brace (or a `;` for a bodiless trait method),
        # skipping braces of generics/where clauses is unnecessary: they hold none.
        depth_paren = 0
        body_line = None
        for ln in range(start, len(lines)):
            col0 = m.end() if ln == start else 0
            for col in range(col0, len(lines[ln])):
                ch = lines[ln][col]
                if ch in '([':
                    depth_paren += 1
                elif ch in ')]':
                    depth_paren -= 1
                elif ch == ';' and depth_paren == 0:
                    body_line = -1
                    break
                elif ch == '{' and depth_paren == 0:
                    body_line = (ln, col)
                    break
            if body_line is not None:
                break
        if body_line is None or body_line == -1:
            continue
        depth = 0
        ln, col = body_line
        end = None
        while ln < len(lines):
            seg = lines[ln][col:]
            for ch in seg:
                if ch == '{':
                    depth += 1
                elif ch == '}':
                    depth -= 1
                    if depth == 0:
                        end = ln
                        break
            if end is not None:
                break
            ln, col = ln + 1, 0
        if end is None:
            continue
        result.append((end - start + 1, path, start + 1, m.group(1)))
    return result


def main(argv):
    min_len, only, paths = 0, None, []
    it = iter(argv)
    for a in it:
        if a == '--min':
            min_len = int(next(it))
        elif a == '--only':
            only = set(next(it).split(','))
        else:
            paths.append(a)
    files = []
    for p in paths:
        if os.path.isdir(p):
            for root, _, names in os.walk(p):
                files += [os.path.join(root, x) for x in names if x.endswith('.rs')]
        else:
            files.append(p)
    rows = []
    for f in sorted(files):
        rows += functions(f)
    rows = [r for r in rows if r[0] >= min_len and (only is None or r[3] in only)]
    for length, path, line, name in sorted(rows, key=lambda r: (-r[0], r[1], r[2])):
        print(f'{length:5d}  {path}:{line}  {name}')


if __name__ == '__main__':
    main(sys.argv[1:])
