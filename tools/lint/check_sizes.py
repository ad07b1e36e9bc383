#!/usr/bin/python3
"""Size limits of Flotilla's sources (python3 standard library only).

- No source file (.cpp .hpp .h .py, and Python scripts without an extension such as
  tools/flotilla) over MAX_FILE_LINES lines.
- No function over MAX_FUNCTION_LINES lines, from the first line of its signature to its closing
  line. C++: a brace-matching scan after comments, string and character literals and
  preprocessor lines are blanked; a function body is a `{` at namespace or class scope that
  follows `)` plus optional qualifiers (const, noexcept, override, final, &, &&), a trailing return
  type or a constructor's initialiser list. Lambdas and local classes count toward the function
  that holds them. Python: the ast module, end_lineno - lineno + 1 of every def and async def
  (methods named Class.method, nested functions outer.inner, each also counted in its parent).

Exceptions: a README.md in the file's folder or above (below the root) lists, under a heading
`## Size exceptions`, a bullet naming the file (its line limit) or `file:function` (that
function), as a path from that README's folder or from the root, with the reason on the same
bullet:

    ## Size exceptions
    - `scenario_loader.cpp:load_fleet`: one table of keys, read in order; splitting it hides the order

A listed exception without a reason is itself a violation. Prints each violation as
`file:line: [rule] ...`, exits 1 when there is any, 0 when none, 2 on a usage error.

    tools/lint/check_sizes.py [--root DIR]

Self-test: tests/system/lint_test.py.
"""

import argparse
import ast
import os
import re
import sys
from collections import namedtuple

MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 60
CPP_EXTENSIONS = (".cpp", ".hpp", ".h", ".cc", ".cxx")
SKIP_DIRS = ("build", "runs", "__pycache__", "node_modules")
EXCEPTIONS_HEADING = "## Size exceptions"

Function = namedtuple("Function", "name first last")
Offence = namedtuple("Offence", "path line rule text")
Exception_ = namedtuple("Exception_", "readme line path function reason")


# ---- C++ ---------------------------------------------------------------------------------------

def blank_cpp(text):
    """The text with comments, string/char literals (raw strings too) and preprocessor lines
    replaced by spaces, newlines kept, so that only code braces and parentheses remain."""
    out, i, n = [], 0, len(text)
    at_line_start = True
    while i < n:
        c = text[i]
        if at_line_start and c == "#":
            j = i
            while True:  # a directive, with its backslash continuations
                k = text.find("\n", j)
                k = n if k < 0 else k
                if k > 0 and text[k - 1] == "\\" and k < n:
                    j = k + 1
                    continue
                break
            out.append(re.sub(r"[^\n]", " ", text[i:k]))
            i = k
            continue
        if c == "\n":
            at_line_start = True
        elif not c.isspace():
            at_line_start = False
        if text.startswith("//", i):
            k = text.find("\n", i)
            k = n if k < 0 else k
        elif text.startswith("/*", i):
            k = text.find("*/", i + 2)
            k = n if k < 0 else k + 2
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(\s]{0,16})\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i)
            k = n if end < 0 else end + len(m.group(1)) + 2
        elif c in "\"'" and not (c == "'" and i > 0 and text[i - 1].isalnum()):  # 1'000 digit separators
            k = i + 1
            while k < n and text[k] != c and text[k] != "\n":
                k += 2 if text[k] == "\\" else 1
            k = min(k + 1, n)
        else:
            out.append(c)
            i += 1
            continue
        out.append(re.sub(r"[^\n]", " ", text[i:k]))
        i = k
    return "".join(out)


QUALIFIERS = r"(?:const|volatile|noexcept(?:\s*\([^()]*(?:\([^()]*\)[^()]*)*\))?|override|final|&&|&|throw\s*\(\s*\))"
FUNCTION_HEAD = re.compile(r"\)\s*(?:" + QUALIFIERS + r"\s*)*(?:->\s*[^;{}]*)?$", re.S)
CTOR_INIT = re.compile(r"\)\s*(?:" + QUALIFIERS + r"\s*)*:(?!:)", re.S)
CLASS_HEAD = re.compile(r"\b(?:class|struct|union|enum)\b[^()]*$", re.S)
NAMESPACE_HEAD = re.compile(r"\bnamespace\b|\bextern\s*$", re.S)  # extern "C": the literal is blanked
ACCESS = re.compile(r"^\s*(?:(?:public|private|protected)\s*:(?!:)\s*)+")
NAME_BEFORE_PAREN = re.compile(r"((?:[A-Za-z_]\w*(?:<[^<>]*>)?::)*(?:operator\s*(?:\(\s*\)|[^\s(\w]+|\w+)|~?[A-Za-z_]\w*))\s*$")


def function_name(head):
    """The name in a function's head: `Foo::bar`, `operator()`, or `TEST(Suite, Name)` for a macro."""
    m = re.match(r"\s*([A-Z][A-Z0-9_]*)\s*\(([^()]*)\)", head)
    if m and m.group(1).startswith("TEST"):
        args = re.sub(r"\s+", " ", m.group(2).strip())
        return f"{m.group(1)}({args})"
    op = re.search(r"operator\s*\(\s*\)\s*\(", head)
    paren = op.end() - 1 if op else head.find("(")
    m = NAME_BEFORE_PAREN.search(head[:paren]) if paren >= 0 else None
    return re.sub(r"\s+", "", m.group(1)) if m else "?"


def classify_brace(head, prev_char):
    """What a `{` at namespace or class scope opens: namespace, class, function, init (a member's
    brace initialiser inside a constructor's initialiser list) or block (any other braces)."""
    if NAMESPACE_HEAD.search(head) and "(" not in head:
        return "namespace"
    if CLASS_HEAD.search(head):
        return "class"
    if CTOR_INIT.search(head):
        return "init" if (prev_char.isalnum() or prev_char in "_>") else "function"
    if FUNCTION_HEAD.search(head):
        return "function"
    return "block"


def cpp_functions(text):
    """The functions of a C++ source: name, first and last line (1-based)."""
    code = blank_cpp(text)
    line_at = [0] * (len(code) + 1)
    line = 1
    for i, ch in enumerate(code):
        line_at[i] = line
        if ch == "\n":
            line += 1
    functions, stack = [], []   # stack of (kind, index of '{', head start)
    head_start = 0
    for i, ch in enumerate(code):
        inside_function = any(kind == "function" for kind, _, _ in stack)
        if ch == "{":
            if inside_function or (stack and stack[-1][0] in ("block", "init")):
                stack.append(("block", i, head_start))
                continue
            head = code[head_start:i]
            prev = head.rstrip()[-1:] or " "
            kind = classify_brace(head, prev)
            stack.append((kind, i, head_start))
            if kind != "init":
                head_start = i + 1
        elif ch == "}":
            if not stack:
                continue  # unbalanced (a macro's brace): ignore
            kind, _, start = stack.pop()
            if kind == "function":
                head = code[start:]
                lead = ACCESS.match(head)
                offset = start + (lead.end() if lead else 0)
                while offset < i and code[offset].isspace():
                    offset += 1
                functions.append(Function(function_name(code[offset:i]), line_at[offset], line_at[i]))
            if kind != "init" and (not stack or stack[-1][0] in ("namespace", "class")):
                head_start = i + 1  # a brace at namespace or class scope closed: a new head starts
        elif ch == ";" and not inside_function and not (stack and stack[-1][0] in ("block", "init")):
            head_start = i + 1
    return functions


# ---- Python ------------------------------------------------------------------------------------

def python_functions(text, path):
    tree = ast.parse(text, filename=path)
    found = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = prefix + child.name
                found.append(Function(name, child.lineno, child.end_lineno))
                visit(child, name + ".")
            elif isinstance(child, ast.ClassDef):
                visit(child, prefix + child.name + ".")
            else:
                visit(child, prefix)

    visit(tree, "")
    return found


# ---- the tree ----------------------------------------------------------------------------------

def is_python_script(path):
    try:
        with open(path, "rb") as f:
            first = f.readline(200)
    except OSError:
        return False
    return first.startswith(b"#!") and b"python" in first


def source_files(root):
    """(path from root, language) of every file the limits apply to."""
    for directory, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d not in SKIP_DIRS
                         and not d.startswith("build-") and not d.startswith("build_"))
        for name in sorted(files):
            full = os.path.join(directory, name)
            rel = os.path.relpath(full, root).replace(os.sep, "/")
            if name.endswith(CPP_EXTENSIONS):
                yield rel, "cpp"
            elif name.endswith(".py") or ("." not in name and is_python_script(full)):
                yield rel, "python"


def parse_exceptions(root, readme_rel):
    """The bullets under `## Size exceptions` of one README.md."""
    with open(os.path.join(root, readme_rel), encoding="utf-8", errors="replace") as f:
        lines = f.read().split("\n")
    folder = os.path.dirname(readme_rel)
    found, inside = [], False
    for number, text in enumerate(lines, start=1):
        if text.startswith("#"):
            inside = text.strip() == EXCEPTIONS_HEADING
            continue
        m = re.match(r"\s*[-*]\s+(`[^`]+`|\S+)(.*)$", text) if inside else None
        if not m:
            continue
        entry = m.group(1).strip("`").rstrip(":,")
        reason = re.sub(r"^[\s:,;.\-\u2013\u2014]+", "", m.group(2)).strip()
        path, _, function = entry.partition(":")
        found.append(Exception_(readme_rel, number, path, function, reason))
        found[-1] = found[-1]._replace(path=path if os.path.isfile(os.path.join(root, path))
                                       else os.path.normpath(os.path.join(folder, path)).replace(os.sep, "/"))
    return found


def exceptions_for(root, rel, cache):
    """The exceptions of the README.md files in rel's folder and above (below the root)."""
    found = []
    folder = os.path.dirname(rel)
    while folder:
        readme = folder + "/README.md"
        if readme not in cache:
            cache[readme] = parse_exceptions(root, readme) if os.path.isfile(os.path.join(root, readme)) else []
        found.extend(e for e in cache[readme] if e.path == rel)
        folder = os.path.dirname(folder)
    return found


def function_listed(name, listed):
    return listed == name or name.endswith("::" + listed) or name.endswith("." + listed)


def check_file(root, rel, language, cache):
    with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
        text = f.read()
    offences = []
    listed = [e for e in exceptions_for(root, rel, cache) if e.reason]
    line_count = text.count("\n") + (0 if text.endswith("\n") or not text else 1)
    if line_count > MAX_FILE_LINES and not any(not e.function for e in listed):
        offences.append(Offence(rel, 1, "file-lines", f"{line_count} lines (limit {MAX_FILE_LINES})"))
    try:
        functions = cpp_functions(text) if language == "cpp" else python_functions(text, rel)
    except SyntaxError as e:
        return offences + [Offence(rel, e.lineno or 1, "python-syntax", f"cannot parse: {e.msg}")]
    for fn in functions:
        length = fn.last - fn.first + 1
        if length > MAX_FUNCTION_LINES and not any(e.function and function_listed(fn.name, e.function) for e in listed):
            offences.append(Offence(rel, fn.first, "function-lines",
                                    f"{fn.name}: {length} lines (limit {MAX_FUNCTION_LINES})"))
    return offences


def check_tree(root):
    cache, offences = {}, []
    for rel, language in source_files(root):
        offences.extend(check_file(root, rel, language, cache))
    for entries in cache.values():
        offences.extend(Offence(e.readme, e.line, "exception-without-reason",
                                f"{e.path}{':' + e.function if e.function else ''} is listed without a reason")
                        for e in entries if not e.reason)
    return offences


def default_root():
    return os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def main(argv=None):
    parser = argparse.ArgumentParser(description="Flotilla's source size limits")
    parser.add_argument("--root", default=default_root(), help="the source tree (default: this script's ../..)")
    args = parser.parse_args(argv)
    if not os.path.isdir(args.root):
        print(f"check_sizes: {args.root} is not a folder", file=sys.stderr)
        return 2
    offences = check_tree(args.root)
    for o in offences:
        print(f"{o.path}:{o.line}: [{o.rule}] {o.text}")
    if offences:
        print(f"check_sizes: {len(offences)} offence(s) in {len({o.path for o in offences})} files", file=sys.stderr)
        return 1
    print("check_sizes: every file and function within the limits", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
