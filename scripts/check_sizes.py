#!/usr/bin/env python3
"""The library's sizes, kept within bounds (issue 33): no file under lib/ over MAX_FILE_LINES lines
and no function over MAX_FUNCTION_LINES, counted from the line of its opening brace's signature to
its closing brace (lambdas count with the function that holds them). A file or a function that
grows past them is split into concepts of their own; the test LibrarySizesWithinBounds runs this.

  python3 scripts/check_sizes.py [ROOT]      exit 1 and one line per excess, 0 when none
"""
import os
import re
import sys

MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 120


def code_only(text):
    """The text with comments, string and character literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith('//', i):
            j = text.find('\n', i)
            j = n if j < 0 else j
            out.append(' ' * (j - i))
            i = j
        elif text.startswith('/*', i):
            j = text.find('*/', i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r'[^\n]', ' ', text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(')' + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r'[^\n]', ' ', text[i:j]))
            i = j
        elif c in '"\'':
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == '\\' else 1
            j = min(j + 1, n)
            out.append(re.sub(r'[^\n]', ' ', text[i:j]))
            i = j
        else:
            out.append(c)
            i += 1
    return ''.join(out)


def long_functions(text):
    """(first line, lines, signature) of every function longer than MAX_FUNCTION_LINES."""
    code = code_only(text)
    stack = []  # per open brace: ('function', start line, signature) or ('scope'|'block',)
    header_start = 0
    line = 1
    found = []
    for i, c in enumerate(code):
        if c == '\n':
            line += 1
        elif c in ';':
            header_start = i + 1
        elif c == '{':
            header = code[header_start:i]
            in_function = any(kind[0] == 'function' for kind in stack)
            if re.search(r'\b(namespace|class|struct|enum|union)\b', header) and '(' not in header.split('{')[0]:
                stack.append(('scope',))
            elif not in_function and '(' in header and not re.search(r'=\s*$', header.strip()):
                start = line - header.strip().count('\n')
                stack.append(('function', start, ' '.join(header.split())[:100]))
            else:
                stack.append(('block',))
            header_start = i + 1
        elif c == '}':
            if stack:
                kind = stack.pop()
                if kind[0] == 'function' and line - kind[1] + 1 > MAX_FUNCTION_LINES:
                    found.append((kind[1], line - kind[1] + 1, kind[2]))
            header_start = i + 1
    return found


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'lib')
    excess = []
    for folder, _, files in os.walk(root):
        for name in sorted(files):
            if not name.endswith(('.cpp', '.hpp')):
                continue
            path = os.path.join(folder, name)
            text = open(path, encoding='utf-8').read()
            where = os.path.relpath(path, os.path.join(root, '..'))
            lines = text.count('\n')
            if lines > MAX_FILE_LINES:
                excess.append(f'{where}: {lines} lines (at most {MAX_FILE_LINES})')
            for start, length, signature in long_functions(text):
                excess.append(f'{where}:{start}: a function of {length} lines (at most {MAX_FUNCTION_LINES}): {signature}')
    for e in sorted(excess):
        print(e)
    return 1 if excess else 0


if __name__ == '__main__':
    sys.exit(main())
