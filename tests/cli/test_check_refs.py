#!/usr/bin/env python3
"""scripts/check-refs, the check that every relative link and every file a comment names exists.

Usage: test_check_refs.py SOURCE_ROOT repository|fixture

  repository: the checker on the repository itself passes (exit code 0, "no problem").
  fixture:    the checker on a small tree made here (a temporary folder) reports exactly the
              broken references planted in it (a missing file behind a link, a missing anchor,
              an anchor in the wrong case, a missing file and a missing section named in
              comments of C++, CMake, Python and shell, a missing path in Markdown prose) and
              none of the good ones or the look-alikes in strings and code blocks; the same
              tree without the broken ones passes. So the check cannot pass vacuously.
"""
import os
import subprocess
import sys
import tempfile

GOOD = {
    "README.md": (
        "# Intro\n"
        "\n"
        "[a page](docs/page.md), [its heading](docs/page.md#a-heading-with-code-and-punctuation),\n"
        "[the second Twice](docs/page.md#twice-1), [here](#intro), [a folder](src/),\n"
        "[a link over\n"
        "two lines](docs/page.md#twice) and `src/a.cpp` in a code span.\n"
        "\n"
        "```sh\n"
        "[not a link](nowhere.md) build/apps/x docs/NAME.md src/run.sh\n"
        "```\n"),
    "docs/page.md": (
        "# Page\n"
        "\n"
        "## A heading with `code`, and punctuation!\n"
        "\n"
        "## Twice\n"
        "\n"
        "## Twice\n"
        "\n"
        "Back to [the start](../README.md#intro).\n"),
    "src/a.cpp": (
        "// The rules: docs/page.md, \"Twice\"; the protocol: b.hpp, \"Some\n"
        "// section\" (two comment lines). An include path: fjr/src/c.hpp; an output:\n"
        "// DIR/report.md; a word with a slash: plant/reference.\n"
        "#include <string>\n"
        "const char* s = \"docs/absent.md, ARCHIVE.md\";  // ../README.md\n"
        "/* A block comment naming src/b.hpp\n"
        " * and docs/page.md#twice. */\n"
        "int digits = 1'000'000;  // docs/page.md\n"),
    "src/b.hpp": "// Some section: what b is.\n",
    "src/fjr/src/c.hpp": "#pragma once\n",
    "src/CMakeLists.txt": "# ../docs/page.md\nset(X \"#docs/absent.md\")  # src/a.cpp\n",
    "src/s.py": '"""Reads docs/page.md."""\nX = "docs/absent.md"  # README.md\n',
    "src/run.sh": 'echo "#docs/absent.md" ${#x}  # docs/page.md\n',
}

BROKEN = {
    "README.md": (
        "[gone](docs/nope.md) and [no heading](docs/page.md#no-such-heading),\n"
        "[wrong case](docs/page.md#Twice), prose naming src/missing.hpp.\n"
        "[a broken link over\n"
        "two lines](docs/nope2.md).\n"),
    "src/a.cpp": (
        "// See docs/page.md, \"Not a heading\", and MISSING_NOTES.md.\n"
        "// b.hpp, \"Absent section\"\n"
        "/* src/gone.hpp, fjr/src/none.hpp */\n"),
    "src/CMakeLists.txt": "# ../docs/missing.md\n",
    "src/s.py": 'def f():\n    """Writes docs/ghost.md."""\n',
    "src/run.sh": "# docs/ghost3.md\n",
}

# (file:line, words of its problem line): what the checker must report for BROKEN.
EXPECTED = [
    ("README.md:11:", "docs/nope.md"),
    ("README.md:11:", "#no-such-heading"),
    ("README.md:12:", "anchors are lowercase: #twice"),
    ("README.md:12:", "src/missing.hpp"),
    ("README.md:14:", "link 'docs/nope2.md'"),
    ("src/a.cpp:9:", 'section "Not a heading" of docs/page.md'),
    ("src/a.cpp:9:", "MISSING_NOTES.md"),
    ("src/a.cpp:10:", 'section "Absent section" of src/b.hpp'),
    ("src/a.cpp:11:", "src/gone.hpp"),
    ("src/a.cpp:11:", "fjr/src/none.hpp"),
    ("src/CMakeLists.txt:3:", "../docs/missing.md"),
    ("src/s.py:4:", "docs/ghost.md"),
    ("src/run.sh:2:", "docs/ghost3.md"),
]


def write_tree(root, broken):
    for rel, text in GOOD.items():
        path = os.path.join(root, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        if broken and rel in BROKEN:
            text += BROKEN[rel]
        with open(path, "w") as f:
            f.write(text)


def run(checker, root):
    p = subprocess.run([sys.executable, checker, "--root", root], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=60)
    return p.returncode, p.stdout


def main():
    if len(sys.argv) != 3 or sys.argv[2] not in ("repository", "fixture"):
        print(__doc__)
        return 2
    source, case = sys.argv[1], sys.argv[2]
    checker = os.path.join(source, "scripts", "check-refs")
    if case == "repository":
        rc, out = run(checker, source)
        print(out, end="")
        if rc != 0:
            print(f"FAIL: scripts/check-refs found stale references (exit code {rc}): "
                  "fix the file names above or the links")
            return 1
        return 0
    failures = []
    with tempfile.TemporaryDirectory(prefix="fjr-check-refs-") as tmp:
        good = os.path.join(tmp, "good")
        write_tree(good, broken=False)
        rc, out = run(checker, good)
        print("-- the good tree:\n" + out, end="")
        if rc != 0 or "no problem" not in out:
            failures.append(f"the good tree: exit code {rc}, expected 0 and 'no problem'")
        bad = os.path.join(tmp, "bad")
        write_tree(bad, broken=True)
        rc, out = run(checker, bad)
        print("-- the tree with broken references:\n" + out, end="")
        if rc != 1:
            failures.append(f"the broken tree: exit code {rc}, expected 1")
        lines = [ln for ln in out.splitlines() if not ln.startswith("check-refs:")]
        for where, words in EXPECTED:
            if not any(ln.startswith(where) and words in ln for ln in lines):
                failures.append(f"not reported: {where} {words}")
        if len(lines) != len(EXPECTED):
            failures.append(f"{len(lines)} problem lines, expected {len(EXPECTED)}")
    for f in failures:
        print("FAIL: " + f)
    if not failures:
        print(f"ok: {len(EXPECTED)} planted problems reported, the good tree passes")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
