"""cosmic-ray's test command with coverage selection (``tests/mutation/run.py --select``).

    python selected.py PRISTINE MUTATED MAP TEST...

Runs ``pytest -x`` on those of ``TEST...`` that executed a line the mutation changed, as the
baseline's coverage map (``MAP``) records them, in the list's order. A test that never runs a
line cannot see it changed, so the verdict is the full list's. Where the map cannot say (a
line that no test ran, one outside a function body, whose effect shows in code that never runs
it again, or a Taichi kernel's body, which Python never executes), the whole list runs."""

import ast
import difflib
import json
import subprocess
import sys


def changed_lines(before, after):
    """Line numbers (1-based, of ``before``) that the mutation replaced or removed."""
    a, b = before.splitlines(), after.splitlines()
    lines = set()
    for tag, i1, i2, _, _ in difflib.SequenceMatcher(None, a, b, autojunk=False).get_opcodes():
        if tag != "equal":
            lines.update(range(i1 + 1, max(i2, i1 + 1) + 1))
    return lines


def body_lines(source):
    """Lines inside function bodies (not their decorators, signatures or defaults)."""
    lines = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            lines.update(range(node.body[0].lineno, node.end_lineno + 1))
    return lines


def statement_lines(source, line):
    """The lines of the innermost simple statement holding ``line`` (a compound statement's
    header only): coverage marks a statement on some of its lines, not always on each."""
    best = None
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.stmt) and node.lineno <= line <= node.end_lineno:
            body = getattr(node, "body", None)
            end = body[0].lineno - 1 if isinstance(body, list) and body and hasattr(body[0], "lineno") else node.end_lineno
            if line <= end and (best is None or end - node.lineno < best[1] - best[0]):
                best = (node.lineno, end)
    return range(best[0], best[1] + 1) if best else range(line, line + 1)


def select(tests, contexts, order):
    """The list entries (files or node ids) narrowed to the node ids in ``contexts``; ``order``
    is the baseline's run order."""
    out = []
    for t in tests:
        if "::" in t:
            if t in contexts:
                out.append(t)
        else:
            out += [n for n in order if n in contexts and n.split("::", 1)[0] == t and n not in out]
    return out


def main(argv):
    pristine, mutated, cov_map, *tests = argv
    with open(cov_map) as f:
        m = json.load(f)
    with open(pristine) as f:
        before = f.read()
    with open(mutated) as f:
        after = f.read()
    contexts = set()
    full = False
    inside = body_lines(before)
    for line in changed_lines(before, after):
        ctx = set()
        for n in statement_lines(before, line):
            ctx.update(m["lines"].get(str(n), ()))
        if line not in inside or not ctx or "" in ctx:
            full = True
            break
        contexts.update(ctx)
    chosen = tests if full else select(tests, contexts, m["order"]) or tests
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "no:randomly", *chosen]
    return subprocess.run(cmd).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
