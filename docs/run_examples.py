#!/usr/bin/env python3
"""Runs every example of the README and the manual, so that the text cannot drift from the program.

Each page runs in a directory of its own (build/docs/examples/<page>), which links `build`,
`examples` and `scripts` to the project's, with build/apps on PATH and build/python on
PYTHONPATH. In page order:

- ```console blocks: every line `$ command` (continued by a trailing backslash) runs in bash;
  the lines after it, up to the next `$`, are its expected output (stdout, then stderr). A line
  `...` stands for any number of lines and `...` inside a line for any text. A command must exit
  0, unless its expected output ends with `[exit N]`.
- ```python blocks run in one namespace per page; ```pycon blocks are doctests in it.
- A block after `<!-- file: NAME -->` is written to NAME (a scenario, a law) instead of run.
- A block after `<!-- skip: reason -->` is not run (the reason is required).
- A table after `<!-- keys: ARGS | PREFIXES -->` must list exactly the scenario keys
  `hytrack keys ARGS` prints under those prefixes (`controllers[i]` for any index), and a default
  written as one literal (`1e-10`) must be the one the program prints.

The relative links of the README and the manual must name files that exist.
"""

import argparse
import doctest
import io
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time
import traceback
from contextlib import redirect_stdout

ROOT = pathlib.Path(__file__).resolve().parent.parent
FENCE = re.compile(r"^(`{3,})\s*([\w{}-]*)\s*$")
DIRECTIVE = re.compile(r"^<!--\s*(file|skip):\s*(.*?)\s*-->\s*$")
KEYS = re.compile(r"^<!--\s*keys:\s*(.*?)\s*\|\s*(.*?)\s*-->\s*$")
LINK = re.compile(r"\]\(([^)\s]+)\)")


class Block:
    def __init__(self, page, line, lang, text, directive):
        self.page, self.line, self.lang, self.text, self.directive = page, line, lang, text, directive

    def where(self):
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def blocks_of(page):
    """The fenced code blocks of a Markdown page, each with the directive comment before it."""
    lines = page.read_text(encoding="utf-8").splitlines()
    out, i, directive = [], 0, None
    while i < len(lines):
        m = DIRECTIVE.match(lines[i])
        if m:
            directive = (m.group(1), m.group(2))
            i += 1
            continue
        m = FENCE.match(lines[i])
        if not m:
            if lines[i].strip():
                directive = None
            i += 1
            continue
        fence, lang, start = m.group(1), m.group(2), i + 1
        j = start
        while j < len(lines) and lines[j].strip() != fence:
            j += 1
        out.append(Block(page, start, lang, "\n".join(lines[start:j]) + "\n", directive))
        directive, i = None, j + 1
    return out


def expected_matches(expected, actual):
    """Whether `actual` has the lines of `expected`, `...` standing for any lines or any text."""
    pattern = []
    for line in expected:
        if line.strip() == "...":
            pattern.append(r"(?:.*\n)*?")
        else:
            pattern.append(".*".join(re.escape(part) for part in line.rstrip().split("...")) + r"[ \t]*\n")
    text = "".join(l.rstrip() + "\n" for l in actual.splitlines())
    return re.fullmatch("".join(pattern), text) is not None


def console_commands(block):
    """(command, expected output lines) of a console block."""
    commands, current, continued = [], None, False
    for raw in block.text.splitlines():
        if continued:
            current[0] += "\n" + raw
            continued = raw.endswith("\\")
        elif raw.startswith("$ "):
            current = [raw[2:], []]
            commands.append(current)
            continued = raw.endswith("\\")
        elif current is None:
            raise ValueError(f"{block.where()}: a console block starts with '$ command'")
        else:
            current[1].append(raw)
    return commands


def run_console(block, cwd, env, log):
    for command, expected in console_commands(block):
        want_exit = 0
        if expected and re.fullmatch(r"\[exit \d+\]", expected[-1].strip()):
            want_exit = int(expected[-1].strip()[6:-1])
            expected = expected[:-1]
        started = time.monotonic()
        p = subprocess.run(["bash", "-o", "pipefail", "-c", command], cwd=cwd, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=900)
        log.write(f"$ {command}\n{p.stdout}{p.stderr}[exit {p.returncode}, {time.monotonic() - started:.1f} s]\n")
        output = p.stdout + p.stderr
        if p.returncode != want_exit:
            return f"{block.where()}: `{command}` exited {p.returncode}, the page says {want_exit}:\n{output}"
        if expected and not expected_matches(expected, output):
            return (f"{block.where()}: `{command}` printed\n{output}\nwhere the page shows\n" +
                    "\n".join(expected))
    return None


def run_python(block, namespace, cwd, log):
    previous = os.getcwd()
    os.chdir(cwd)
    try:
        if block.lang == "pycon":
            test = doctest.DocTestParser().get_doctest(block.text, namespace, block.where(), str(block.page),
                                                       block.line)
            report = io.StringIO()
            runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
            runner.run(test, out=report.write, clear_globs=False)
            namespace.update(test.globs)  # DocTest runs in a copy of the namespace
            log.write(block.text + report.getvalue())
            if runner.failures:
                return f"{block.where()}: doctest failed:\n{report.getvalue()}"
        else:
            out = io.StringIO()
            with redirect_stdout(out):
                exec(compile(block.text, block.where(), "exec"), namespace)
            log.write(block.text + out.getvalue())
    except Exception:  # the page's example failed: report it with its traceback
        return f"{block.where()}: the Python example raised\n{traceback.format_exc()}"
    finally:
        os.chdir(previous)
    return None


def check_links(page):
    """Relative links (not URLs, not anchors within the page) must name existing files."""
    errors = []
    text = page.read_text(encoding="utf-8")
    text = re.sub(r"^(`{3,}).*?^\1", "", text, flags=re.M | re.S)  # not inside code blocks
    for target in LINK.findall(text):
        if re.match(r"^[a-z]+:", target) or target.startswith("#"):
            continue
        path = target.split("#")[0]
        if path and not (page.parent / path).exists():
            errors.append(f"{page.relative_to(ROOT)}: the link {target} names no file")
    return errors


def key_tables(page):
    """(line, args, prefixes, rows) per keys directive; rows are (keys, default cell)."""
    lines = page.read_text(encoding="utf-8").splitlines()
    out = []
    for i, line in enumerate(lines):
        m = KEYS.match(line)
        if not m:
            continue
        j = i + 1
        while j < len(lines) and not lines[j].startswith("|"):
            j += 1
        rows = []
        while j < len(lines) and lines[j].startswith("|"):
            cells = [c.strip() for c in lines[j].strip().strip("|").split("|")]
            if not re.fullmatch(r"[-: ]+", cells[0]) and cells[0] != "key" and not cells[0].startswith("key "):
                rows.append((re.findall(r"`([^`]+)`", cells[0]), cells[1] if len(cells) > 1 else ""))
            j += 1
        out.append((i + 1, m.group(1), m.group(2).split(), rows))
    return out


def check_keys(page, cwd, env):
    """The tables after keys directives against `hytrack keys`."""
    errors = []
    for line, args, prefixes, rows in key_tables(page):
        p = subprocess.run(f"hytrack keys {args}", shell=True, cwd=cwd, env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        where = f"{page.relative_to(ROOT)}:{line}"
        if p.returncode != 0:
            errors.append(f"{where}: hytrack keys {args} failed:\n{p.stdout}")
            continue
        program = {}
        for entry in p.stdout.splitlines():
            key, _, fallback = entry.partition(" ")
            program[re.sub(r"\[\d+\]", "[i]", key)] = fallback.strip()

        def covered(key):
            return any(key == q or key.startswith(q + ".") or key.startswith(q + "[") or
                       (q.endswith(".") and key.startswith(q)) for q in prefixes)

        wanted = {k for k in program if covered(k)}
        listed = {k for keys, _ in rows for k in keys}
        for k in sorted(wanted - listed):
            errors.append(f"{where}: the table does not list the key {k} (hytrack keys {args})")
        for k in sorted(listed - set(program)):
            errors.append(f"{where}: the table lists {k}, which hytrack keys {args} does not know")
        for keys, cell in rows:
            literal = re.fullmatch(r"`([^`]+)`", cell)
            if (len(keys) == 1 and literal and literal.group(1) not in program and
                    program.get(keys[0], "-") not in ("-", literal.group(1))):
                errors.append(f"{where}: {keys[0]} defaults to {program[keys[0]]}, the table says {literal.group(1)}")
    return errors


def pages(args):
    if args.pages:
        return [pathlib.Path(p).resolve() for p in args.pages]
    found = [ROOT / "README.md"] + sorted((ROOT / "docs").rglob("*.md"))
    return [p for p in found if "_build" not in p.parts]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default=str(ROOT / "build"), help="the build directory (default: build/)")
    parser.add_argument("pages", nargs="*", help="Markdown pages (default: README.md and docs/**/*.md)")
    args = parser.parse_args()
    build = pathlib.Path(args.build).resolve()
    work = build / "docs" / "examples"
    env = dict(os.environ)
    env["PATH"] = f"{build / 'apps'}:{env.get('PATH', '')}"
    env["PYTHONPATH"] = str(build / "python")
    env["HYTRACK_SOURCE_DIR"] = str(ROOT)
    sys.path.insert(0, str(build / "python"))
    os.environ.update({k: env[k] for k in ("PYTHONPATH", "HYTRACK_SOURCE_DIR")})

    failures, counts = [], {"commands": 0, "python": 0, "files": 0, "skipped": 0}
    for page in pages(args):
        failures += check_links(page)
        blocks = blocks_of(page)
        if not key_tables(page) and not any(b.lang in ("console", "python", "pycon") or b.directive for b in blocks):
            continue
        name = str(page.relative_to(ROOT)).replace("/", "_").removesuffix(".md")
        cwd = work / name
        shutil.rmtree(cwd, ignore_errors=True)
        cwd.mkdir(parents=True)
        for link in ("examples", "scripts"):
            (cwd / link).symlink_to(ROOT / link)
        (cwd / "build").symlink_to(build)
        namespace = {"__name__": "__main__"}
        with open(cwd / "examples.log", "w", encoding="utf-8") as log:
            for block in blocks:
                kind, value = block.directive or (None, None)
                if kind == "skip":
                    if not value:
                        failures.append(f"{block.where()}: a skip needs its reason")
                    counts["skipped"] += 1
                    continue
                if kind == "file":
                    target = cwd / value
                    target.parent.mkdir(parents=True, exist_ok=True)
                    target.write_text(block.text, encoding="utf-8")
                    counts["files"] += 1
                    continue
                error = None
                if block.lang == "console":
                    counts["commands"] += len(console_commands(block))
                    error = run_console(block, cwd, env, log)
                elif block.lang in ("python", "pycon"):
                    counts["python"] += 1
                    error = run_python(block, namespace, cwd, log)
                if error:
                    failures.append(error)
                    break  # the page's later examples build on this one
        failures += check_keys(page, cwd, env)
        print(f"{page.relative_to(ROOT)}: examples run in {cwd}", flush=True)
    for f in failures:
        print(f"\n{f}", file=sys.stderr)
    print(f"docs: {counts['commands']} commands, {counts['python']} Python examples, {counts['files']} files, "
          f"{counts['skipped']} skipped; {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
