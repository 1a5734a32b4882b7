#!/usr/bin/python3
"""Follows every relative link of Markdown documents and reports those that do not resolve.

Usage: check_doc_links.py ROOT PATH...

PATH is a Markdown file or a folder (its *.md files, recursively). A link is a Markdown link or
image, `[text](target)` or `![alt](target)`, a reference definition `[label]: target`, or an HTML
`<a href>` / `<img src>`; links inside code (fenced blocks, inline spans) are text, not links.
Links with a scheme (https:, mailto:) are not followed. A relative target must name a file or
folder that exists inside ROOT (symbolic links followed); a `#fragment` must name a heading (its
GitHub anchor) or an explicit anchor of the Markdown file it points to. Prints one line per broken
link, `FILE:LINE: broken link 'TARGET': reason`, and exits 1 if there is any.
"""

import os
import re
import sys
from urllib.parse import unquote

INLINE_LINK = re.compile(r"\]\(\s*(<[^>\n]*>|[^)\s]+)(?:\s+(?:\"[^\"]*\"|'[^']*'))?\s*\)")
REFERENCE_DEFINITION = re.compile(r"^ {0,3}\[[^\]]+\]:\s*(<[^>]*>|\S+)")
HTML_LINK = re.compile(r"<(?:a|img)\b[^>]*?\b(?:href|src)\s*=\s*[\"']([^\"']+)[\"']", re.I)
HTML_ANCHOR = re.compile(r"<[a-z]+\b[^>]*?\b(?:name|id)\s*=\s*[\"']([^\"']+)[\"']", re.I)
SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:|^//")
FENCE = re.compile(r"^ {0,3}(`{3,}|~{3,})")
ATX_HEADING = re.compile(r"^ {0,3}#{1,6}\s+(.*?)\s*#*\s*$")
SETEXT_UNDERLINE = re.compile(r"^ {0,3}(=+|-+)\s*$")
CODE_SPAN = re.compile(r"(`+)(.+?)\1")
HTML_COMMENT = re.compile(r"<!--.*?-->")


def prose_lines(text):
    """(line number, line) of the text outside fenced code blocks, code spans and HTML comments
    blanked (so that neither links nor headings are seen there)."""
    fence = None
    text = HTML_COMMENT.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    for number, line in enumerate(text.split("\n"), start=1):
        opening = FENCE.match(line)
        if fence is not None:
            if opening and opening.group(1)[0] == fence[0] and len(opening.group(1)) >= len(fence):
                fence = None
            continue
        if opening:
            fence = opening.group(1)
            continue
        yield number, line


def github_anchor(heading):
    """The anchor GitHub (and most Markdown viewers) give a heading: its rendered text in lower
    case, without punctuation, each space a hyphen."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link renders as its text
    text = re.sub(r"<[^>]+>", "", text)
    text = text.replace("`", "").replace("*", "")
    return re.sub(r"[^\w\- ]", "", text.lower()).replace(" ", "-")


def anchors(path, cache={}):
    """Every anchor of a Markdown file: its headings' (duplicates numbered -1, -2, ... as GitHub
    does) and its explicit <a name> / id attributes."""
    if path not in cache:
        with open(path, encoding="utf-8") as f:
            text = f.read()
        found, seen, previous = set(), {}, ""
        for _, line in prose_lines(text):
            found.update(HTML_ANCHOR.findall(line))
            atx = ATX_HEADING.match(line)
            heading = atx.group(1) if atx else None
            if heading is None and previous.strip() and SETEXT_UNDERLINE.match(line) \
                    and not previous.lstrip().startswith(("|", "-", "*", ">")):
                heading = previous.strip()
            if heading is not None:
                anchor = github_anchor(heading)
                count = seen.get(anchor, 0)
                seen[anchor] = count + 1
                found.add(anchor if count == 0 else f"{anchor}-{count}")
            previous = line
        cache[path] = found
    return cache[path]


def links(text):
    """(line number, target) of every link of a Markdown text."""
    for number, line in prose_lines(text):
        line = CODE_SPAN.sub(lambda m: " " * len(m.group(0)), line)
        for pattern in (INLINE_LINK, REFERENCE_DEFINITION, HTML_LINK):
            for target in pattern.findall(line):
                yield number, target[1:-1] if target.startswith("<") else target


def broken_links(root, document):
    """(line, target, reason) of every relative link of one document that does not resolve."""
    with open(document, encoding="utf-8") as f:
        text = f.read()
    for number, target in links(text):
        if SCHEME.match(target):
            continue
        path, _, fragment = target.partition("#")
        resolved = os.path.realpath(os.path.join(os.path.dirname(document), unquote(path))) \
            if path else os.path.realpath(document)
        if not os.path.exists(resolved):
            yield number, target, f"no {resolved}"
        elif os.path.commonpath([resolved, root]) != root:
            yield number, target, f"{resolved} is outside {root}"
        elif fragment and resolved.endswith(".md") and unquote(fragment) not in anchors(resolved):
            yield number, target, f"no heading or anchor '{fragment}' in {resolved}"


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().split("\n\n")[1], file=sys.stderr)
        return 2
    root = os.path.realpath(argv[1])
    documents = []
    for path in argv[2:]:
        if os.path.isdir(path):
            for folder, _, names in os.walk(path):
                documents += [os.path.join(folder, n) for n in names if n.endswith(".md")]
        else:
            documents.append(path)
    checked = failures = 0
    for document in sorted(documents):
        with open(document, encoding="utf-8") as f:
            checked += sum(1 for _, target in links(f.read()) if not SCHEME.match(target))
        for number, target, reason in broken_links(root, document):
            print(f"{document}:{number}: broken link '{target}': {reason}")
            failures += 1
    print(f"{checked} relative links in {len(documents)} documents, {failures} broken")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
