#!/usr/bin/env python3
"""Checks every relative link and image in the project's Markdown: the file
it names must exist, and a #fragment must name a heading of that file (the
GitHub anchor of a heading). Prints each dead link as FILE:LINE: and exits 1.
Usage: tools/check-doc-links.py [ROOT]
External links (http:, https:, mailto:) are not fetched."""
import os
import re
import sys

root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
skip_dirs = {".git", "build", "node_modules"}
link = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def anchors(path):
    out = set()
    in_code = False
    for line in open(path, encoding="utf-8"):
        if line.startswith("```"):
            in_code = not in_code
        if in_code or not line.startswith("#"):
            continue
        text = line.lstrip("#").strip().lower()
        text = re.sub(r"[^\w\- ]", "", text)
        out.add(text.replace(" ", "-"))
    return out


def markdown_files():
    for top, dirs, files in os.walk(root):
        dirs[:] = [d for d in dirs if d not in skip_dirs and not d.startswith("build")]
        for f in files:
            if f.endswith(".md"):
                yield os.path.join(top, f)


dead = 0
checked = 0
for md in sorted(markdown_files()):
    in_code = False
    for number, line in enumerate(open(md, encoding="utf-8"), 1):
        if line.startswith("```"):
            in_code = not in_code
        if in_code:
            continue
        for target in link.findall(re.sub(r"`[^`]*`", "", line)):
            if re.match(r"[a-z]+:", target):
                continue
            checked += 1
            path, _, fragment = target.partition("#")
            resolved = os.path.normpath(os.path.join(os.path.dirname(md), path)) if path else md
            where = os.path.relpath(md, root) + ":" + str(number)
            if not os.path.exists(resolved):
                print(f"{where}: {target}: no such file")
                dead += 1
            elif fragment and resolved.endswith(".md") and fragment not in anchors(resolved):
                print(f"{where}: {target}: no heading #{fragment} in {os.path.relpath(resolved, root)}")
                dead += 1
# The README is the front door: short, and no history by issue number.
readme = os.path.join(root, "README.md")
readme_lines = open(readme, encoding="utf-8").read().splitlines()
if len(readme_lines) > 220:
    print(f"README.md: {len(readme_lines)} lines; the front door has at most 220")
    dead += 1
for number, line in enumerate(readme_lines, 1):
    if re.search(r"\bissues? \d+", line, re.IGNORECASE):
        print(f"README.md:{number}: an issue number: {line.strip()}")
        dead += 1
print(f"shellik docs: {checked} links checked, {dead} problems")
sys.exit(1 if dead else 0)
