#!/usr/bin/python3
"""Runs the code blocks of the user docs (README.md, docs/*.md; not docs/studies/), so the
docs cannot drift from the program. What each fence means (docs/cli.md, "Docs that run"):

  ```toml          parsed as TOML
  ```toml case     a complete case: run with `liquefy <its command>` (with --reduced when it
                   has a [reduced] table); must exit 0
  ```console       lines starting with "$ " are run with bash in a scratch folder holding
                   the repository's examples/ (and `liquefy` on PATH); the lines after one,
                   up to the next "$ ", are its expected stdout+stderr: "..." inside a line
                   matches any text, a line "..." any number of lines; the exit status must
                   be 0 unless an expected line starts with "error:" (then not 0), or the
                   last expected line is "[exit N]" (then N)
  ```python        compiled
  ```cpp           compiled (-fsyntax-only, C++20, against src/) when --cxx is given
  ```sh            not run, but each `liquefy SUBCOMMAND ...` line must name a subcommand
                   this build has (`liquefy SUBCOMMAND --help` exits 0)
  anything else    not run; but every examples/... path named in any block must exist

Usage: check_doc_blocks.py --liquefy PATH --source DIR [--cxx COMPILER --include DIR]...
                           [FILE.md ...]
Exit 0 when every block passes; 1 with one line per failure otherwise.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

FENCE = re.compile(r"^(\s*)(```+|~~~+)\s*([^`\s]*)\s*(.*)$")
EXAMPLE_PATH = re.compile(r"(?<![\w/.-])(examples/[\w./-]+\.(?:toml|csv))")


class Block:
    def __init__(self, path, line, lang, flags, text):
        self.path, self.line, self.lang, self.flags, self.text = path, line, lang, flags, text

    def where(self):
        return f"{self.path}:{self.line}"


def blocks(path):
    """Fenced code blocks of a Markdown file, with the line of their opening fence."""
    lines = Path(path).read_text().splitlines()
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, lang, flags = m.group(1), m.group(2), m.group(3), m.group(4).split()
        start = i + 1
        j = start
        while j < len(lines) and not lines[j].strip().startswith(fence[0] * len(fence)):
            j += 1
        body = [l[len(indent):] if l.startswith(indent) else l for l in lines[start:j]]
        yield Block(path, i + 1, lang.lower(), flags, "\n".join(body) + "\n")
        i = j + 1


def line_matches(expected, actual):
    parts = [re.escape(p) for p in expected.rstrip().split("...")]
    return re.fullmatch(".*".join(parts), actual.rstrip()) is not None


def output_matches(expected, actual):
    """Expected lines against actual ones; a line "..." matches any number of lines."""
    if not expected:
        return True
    if expected[0].strip() == "...":
        rest = expected[1:]
        return any(output_matches(rest, actual[k:]) for k in range(len(actual) + 1))
    return bool(actual) and line_matches(expected[0], actual[0]) and output_matches(
        expected[1:], actual[1:])


class Checker:
    def __init__(self, liquefy, source, cxx=None, includes=()):
        self.liquefy = Path(liquefy).resolve()
        self.source = Path(source).resolve()
        self.cxx, self.includes = cxx, list(includes)
        self.failures = []
        self.counts = {"toml": 0, "case": 0, "console": 0, "python": 0, "cpp": 0,
                       "subcommands": 0, "paths": 0}
        self.subcommands = {}
        self.scratch = Path(tempfile.mkdtemp(prefix="liquefy-doc-blocks-"))
        bin_dir = self.scratch / "bin"
        bin_dir.mkdir()
        (bin_dir / "liquefy").symlink_to(self.liquefy)
        self.env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}",
                        LIQUEFY_THREADS="1", OMP_NUM_THREADS="1")

    def fail(self, block, message):
        self.failures.append(f"{block.where()}: ```{block.lang}: {message}")

    def workdir(self):
        """A fresh scratch folder that sees the repository's examples/ as its own."""
        work = Path(tempfile.mkdtemp(dir=self.scratch, prefix="work-"))
        (work / "examples").symlink_to(self.source / "examples")
        return work

    def check_paths(self, block):
        for name in EXAMPLE_PATH.findall(block.text):
            self.counts["paths"] += 1
            if not (self.source / name).exists():
                self.fail(block, f"{name} does not exist")

    def check_toml(self, block):
        self.counts["toml"] += 1
        try:
            case = tomllib.loads(block.text)
        except tomllib.TOMLDecodeError as e:
            self.fail(block, f"not valid TOML: {e}")
            return
        if "case" not in block.flags:
            return
        self.counts["case"] += 1
        command = case.get("command")
        if not isinstance(command, str):
            self.fail(block, 'a "toml case" block needs a top-level command = "..." key')
            return
        work = self.workdir()
        (work / "case.toml").write_text(block.text)
        args = [str(self.liquefy), command, "case.toml", "--out", "out", "--quiet"]
        if "reduced" in case:
            args.append("--reduced")
        r = subprocess.run(args, cwd=work, env=self.env, capture_output=True, text=True,
                           timeout=600)
        if r.returncode != 0:
            self.fail(block, f"`liquefy {command}` exited {r.returncode}: "
                      f"{(r.stderr or r.stdout).strip()[:400]}")

    def check_console(self, block):
        work = self.workdir()
        commands = []  # (command, expected lines)
        for line in block.text.splitlines():
            if line.startswith("$ "):
                commands.append((line[2:], []))
            elif commands:
                commands[-1][1].append(line)
        if not commands:
            self.fail(block, 'a console block needs at least one "$ " command line')
        for command, expected in commands:
            self.counts["console"] += 1
            while expected and not expected[-1].strip():
                expected.pop()
            exit_line = re.fullmatch(r"\[exit (\d+)\]", expected[-1].strip()) if expected else None
            if exit_line:
                expected.pop()
            r = subprocess.run(["bash", "-c", "(" + command + ") 2>&1"], cwd=work, env=self.env,
                               capture_output=True, text=True, timeout=600)
            actual = r.stdout.splitlines()
            wants_error = any(l.startswith("error:") for l in expected)
            if exit_line and r.returncode != int(exit_line.group(1)):
                self.fail(block, f"`{command}` exited {r.returncode}, not {exit_line.group(1)}: "
                          f"{r.stdout.strip()[:400]}")
            elif not exit_line and (r.returncode != 0) != wants_error:
                self.fail(block, f"`{command}` exited {r.returncode}"
                          f"{' (an error was expected)' if wants_error else ''}: "
                          f"{r.stdout.strip()[:400]}")
            elif not output_matches(expected, actual):
                self.fail(block, f"`{command}` printed\n    " + "\n    ".join(actual[:20]) +
                          "\n  expected\n    " + "\n    ".join(expected))

    def check_python(self, block):
        self.counts["python"] += 1
        try:
            compile(block.text, block.where(), "exec")
        except SyntaxError as e:
            self.fail(block, f"does not compile: {e}")

    def check_cpp(self, block):
        if not self.cxx:
            return
        self.counts["cpp"] += 1
        source = self.scratch / f"block-{self.counts['cpp']}.cpp"
        source.write_text(block.text)
        args = [self.cxx, "-std=c++20", "-fsyntax-only", "-fopenmp", str(source)]
        for include in self.includes:
            args += ["-I", include]
        r = subprocess.run(args, capture_output=True, text=True, timeout=300)
        if r.returncode != 0:
            self.fail(block, "does not compile:\n    " + "\n    ".join(
                r.stderr.strip().splitlines()[:20]))

    def check_sh(self, block):
        for line in block.text.splitlines():
            words = line.split()
            if len(words) < 2 or words[0] != "liquefy" or words[1].startswith("-"):
                continue
            sub = words[1]
            if sub not in self.subcommands:
                self.counts["subcommands"] += 1
                r = subprocess.run([str(self.liquefy), sub, "--help"], env=self.env,
                                   capture_output=True, text=True, timeout=60)
                self.subcommands[sub] = r.returncode == 0
            if not self.subcommands[sub]:
                self.fail(block, f"`liquefy {sub}` is not a subcommand of this build")

    def check_file(self, path):
        for block in blocks(path):
            self.check_paths(block)
            if block.lang == "toml":
                self.check_toml(block)
            elif block.lang == "console":
                self.check_console(block)
            elif block.lang == "python":
                self.check_python(block)
            elif block.lang == "cpp":
                self.check_cpp(block)
            elif block.lang == "sh":
                self.check_sh(block)


def default_files(source):
    files = [source / "README.md"] + sorted((source / "docs").glob("*.md"))
    return [f for f in files if f.is_file()]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--liquefy", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--cxx", help="C++ compiler for the ```cpp blocks")
    parser.add_argument("--include", action="append", default=[],
                        help="include folder for the ```cpp blocks (repeatable)")
    parser.add_argument("files", nargs="*")
    args = parser.parse_args(argv)
    checker = Checker(args.liquefy, args.source, args.cxx, args.include)
    source = Path(args.source).resolve()
    files = [Path(f) for f in args.files] or default_files(source)
    for f in files:
        checker.check_file(f)
    c = checker.counts
    print(f"{len(files)} files: {c['toml']} TOML blocks ({c['case']} cases run), "
          f"{c['console']} console commands, {c['python']} Python blocks, "
          f"{c['cpp']} C++ blocks, {c['subcommands']} subcommands, {c['paths']} example paths")
    shutil.rmtree(checker.scratch, ignore_errors=True)
    for failure in checker.failures:
        print(f"FAIL {failure}")
    return 1 if checker.failures else 0


if __name__ == "__main__":
    sys.exit(main())
