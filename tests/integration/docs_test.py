#!/usr/bin/python3
"""README.md and docs/*.md against the build: the commands they show must exist.

1. Every command `build/bin/PROGRAM --option ...` written in them (in a fenced code block, with
   backslash continuations joined, or in an inline code span) names a program that the build
   produced in BIN_DIR, and every `--option` after it (up to the next shell separator) is an
   option that the program's `--help` lists. A bare `ramone-... --option` at the start of a code
   line or span, or after a shell separator, is checked the same way when it names a built
   program.
2. No prose (code blocks and spans left out) states a count of tests or of lines ("308 tests",
   "840 lines", "a 131-line README"): such counts go stale with the next commit.
3. Every repository path in a code line or span (`control/score.{h,cc}`, `tests/integration/`,
   `sim/state`: a unit's stem stands for its .h/.cc) exists.

Prints what it checked; exits 1 naming every place that is wrong.

Usage: docs_test.py SOURCE_DIR BIN_DIR
"""

import glob
import os
import re
import subprocess
import sys

PROGRAM = re.compile(r"(?:^|(?<=[\s(\"'=]))(?:\./)?build/bin/([A-Za-z0-9_.+-]+)")
BARE = re.compile(r"(?:^\s*(?:\$\s+)?|[;&|]\s*|\bdo\s+)(ramone-[a-z0-9-]+)(?![\w./-])")
OPTION = re.compile(r"^\[?(--[A-Za-z][A-Za-z0-9_-]*)")
PATH = re.compile(r"^(?:sim|control|worker|coordinator|proto|tests|scripts|deploy|docs)/[\w./{},-]*$")
SEPARATORS = {"&&", "||", "|", ";", "&", ">", ">>", "<", "2>", "2>&1"}
COUNT = re.compile(
    r"\b\d[\d,]*(?:\s+|-)(?:(?:unit|integration|ctest|gtest|test|source|code)\s+)?"
    r"(?:tests?|lines?|test\s+(?:cases?|programs?))\b", re.I)


def doc_files(source):
    files = [os.path.join(source, "README.md")]
    files += sorted(glob.glob(os.path.join(source, "docs", "**", "*.md"), recursive=True))
    return [f for f in files if os.path.isfile(f)]


def code_and_prose(text):
    """(code lines with their line numbers, prose with code removed, line numbers kept)."""
    code, prose, fenced, pending, pending_line = [], [], False, "", 0
    indented = False  # in a code block of lines indented by four spaces after a blank line
    previous = ""
    joinable = None  # the line number of the fenced code line an indented line may continue
    for n, line in enumerate(text.splitlines(), 1):
        if line.lstrip().startswith("```"):
            fenced, joinable = not fenced, None
            prose.append("")
            continue
        if not fenced:
            indented = (line.startswith(("    ", "\t")) and (indented or not previous.strip())
                        and not pending) or (indented and not line.strip()) or bool(pending)
            previous = line
        if fenced or indented:
            line = re.sub(r"(^|\s)#.*$", "", line)  # a shell comment
            if not pending:
                pending_line = n
            if line.rstrip().endswith("\\"):
                pending += line.rstrip()[:-1] + " "
                prose.append("")
                continue
            if fenced and not pending and line[:1].isspace() and code and code[-1][0] == joinable:
                # A synopsis wrapped onto an indented line continues the command above it.
                code[-1] = (code[-1][0], code[-1][1] + " " + pending + line.strip())
            else:
                code.append((pending_line, pending + line))
                joinable = pending_line if fenced else None
            pending = ""
            prose.append("")
            continue
        for span in re.findall(r"`([^`\n]+)`", line):
            code.append((n, span))
        prose.append(re.sub(r"`[^`\n]*`", "", line))
    return code, prose


def commands(segment):
    """(program, explicit build/bin path?, [options]) for each command in one code line/span."""
    starts = [(m.start(), m.end(), m.group(1), True) for m in PROGRAM.finditer(segment)]
    starts += [(m.start(1), m.end(1), m.group(1), False) for m in BARE.finditer(segment)]
    starts.sort()
    out = []
    for _, end, name, explicit in starts:
        options = []
        for token in segment[end:].split():
            if token in SEPARATORS or token.startswith(("|", ";", "&", ">", ")")):
                break
            m = OPTION.match(token)
            if m:
                options.append(m.group(1).split("=")[0])
        out.append((name, explicit, options))
    return out


def missing_paths(source, segment):
    """(how many repository paths one code line or span names, those that do not exist)."""
    count, missing = 0, []
    for token in segment.split():
        token = token.strip("(),;:")
        if not PATH.match(token):
            continue
        brace = re.match(r"^(.*)\{(.*)\}(.*)$", token)
        names = [brace[1] + x + brace[3] for x in brace[2].split(",")] if brace else [token]
        for name in names:
            count += 1
            full = os.path.join(source, name)
            if not any(os.path.exists(full + ext) for ext in ("", ".h", ".cc", ".py")):
                missing.append(name)
    return count, missing


def help_text(path, cache):
    if path not in cache:
        try:
            p = subprocess.run([path, "--help"], capture_output=True, text=True, timeout=60,
                               stdin=subprocess.DEVNULL)
            cache[path] = p.stdout + p.stderr
        except (OSError, subprocess.TimeoutExpired) as e:
            cache[path] = None
            print(f"{path} --help: {e}", file=sys.stderr)
    return cache[path]


def main():
    source, bin_dir = sys.argv[1:3]
    errors, cache, checked_commands, checked_options, checked_paths = [], {}, 0, 0, 0
    programs = set()
    for path in doc_files(source):
        rel = os.path.relpath(path, source)
        with open(path, encoding="utf-8") as f:
            code, prose = code_and_prose(f.read())
        for n, segment in code:
            for name, explicit, options in commands(segment):
                exe = os.path.join(bin_dir, name)
                if not (os.path.isfile(exe) and os.access(exe, os.X_OK)):
                    if explicit:
                        errors.append(f"{rel}:{n}: build/bin/{name}: the build has no such program")
                    continue
                checked_commands += 1
                programs.add(name)
                text = help_text(exe, cache)
                if text is None:
                    errors.append(f"{rel}:{n}: {name} --help did not run")
                    continue
                for option in options:
                    checked_options += 1
                    if option != "--help" and not re.search(re.escape(option) + r"(?![\w-])", text):
                        errors.append(f"{rel}:{n}: {name} {option}: not an option of {name} "
                                      f"(its --help does not list it)")
        for n, segment in code:
            names, missing = missing_paths(source, segment)
            checked_paths += names
            errors += [f"{rel}:{n}: {name}: no such file or directory" for name in missing]
        text = "\n".join(prose)  # a count may break across lines
        for m in COUNT.finditer(text):
            n = text.count("\n", 0, m.start()) + 1
            count = " ".join(m.group(0).split())
            errors.append(f"{rel}:{n}: a hand-written count in prose: '{count}'")
    print(f"docs_test: {checked_commands} commands of {len(programs)} programs, "
          f"{checked_options} options checked against --help, {checked_paths} paths; "
          f"{len(doc_files(source))} files checked for counts of tests or lines")
    if checked_commands == 0:
        errors.append("no command found: the test looks at nothing")
    for e in errors:
        print(f"FAIL: {e}", file=sys.stderr)
    sys.exit(1 if errors else 0)


if __name__ == "__main__":
    main()
