#!/usr/bin/env python3
"""The layer order of the source tree, checked from the files themselves (ARCHITECTURE.md).

Three rules, each printed with the file and line that breaks it:
1. A room includes only rooms below it: `#include "<room>/..."` in a file of room R names R itself
   or a room of lower rank in RANKS (two rooms of one rank are independent of each other).
2. A private header (`*_internal.hpp`, or one below a `detail/` folder) is included only from its
   own room.
3. Each library links exactly the rooms its sources include: the cranebench_* libraries given to
   cranebench_library(... PUBLIC_LIBS/PRIVATE_LIBS ...) in the room's CMakeLists.txt are the
   libraries of the rooms it includes, no more and no fewer.

The build enforces the other half (an include of a room the target does not link does not
compile: every library exports an include root holding its own folder alone).

Usage: check_layers.py [REPO]   (exit 0: the order holds; 1: it does not, every breach printed)
"""
import pathlib
import re
import sys

# Rank of each room; a room may include rooms of lower rank only.
RANKS = {
    "core": 0,
    "json": 1,
    "plant": 1,
    "controllers": 2,
    "sim": 3,
    "scenarios/reader": 4,
    "output": 5,
    "harness/check": 6,
    "harness/batch": 6,
    "harness/tune": 7,
    "bench": 8,
    "cli": 8,
}
SOURCE_SUFFIXES = {".cpp", ".hpp", ".h", ".c"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)
LIBRARY_CALL = re.compile(r"cranebench_library\((.*?)\)", re.DOTALL)


def room_of(path: str):
    """The room a repository-relative path belongs to (the longest matching prefix), or None."""
    best = None
    for room in RANKS:
        if path == room or path.startswith(room + "/"):
            if best is None or len(room) > len(best):
                best = room
    return best


def is_private(header: str) -> bool:
    return header.endswith("_internal.hpp") or "/detail/" in header


def sources(repo: pathlib.Path):
    for path in sorted(repo.rglob("*")):
        rel = path.relative_to(repo).as_posix()
        if path.suffix in SOURCE_SUFFIXES and room_of(rel) and path.is_file():
            yield rel, path.read_text(encoding="utf-8", errors="replace")


def line_of(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def libraries(repo: pathlib.Path):
    """{room: (library, {cranebench_* libraries it links})} from the cranebench_library calls."""
    out = {}
    for cmake in sorted(repo.rglob("CMakeLists.txt")):
        rel_dir = cmake.parent.relative_to(repo).as_posix()
        if rel_dir.startswith(("build", "tests", ".")):
            continue
        for call in LIBRARY_CALL.finditer(cmake.read_text(encoding="utf-8")):
            words = call.group(1).split()
            name = words[0]
            folder = rel_dir
            if "FOLDER" in words:
                folder = words[words.index("FOLDER") + 1]
            links = set()
            section = None
            for word in words[1:]:
                if word in ("SOURCES", "PUBLIC_LIBS", "PRIVATE_LIBS", "DEFINITIONS", "FOLDER"):
                    section = word
                elif section in ("PUBLIC_LIBS", "PRIVATE_LIBS") and word.startswith("cranebench_"):
                    links.add(word)
            out[folder] = (name, links)
    return out


def main() -> int:
    repo = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    problems = []
    included = {room: set() for room in RANKS}
    for rel, text in sources(repo):
        room = room_of(rel)
        for match in INCLUDE.finditer(text):
            header = match.group(1)
            target = room_of(header)
            where = f"{rel}:{line_of(text, match.start())}"
            if target is None:
                # The public C interface of a law (include/cranebench/), below every room.
                if header.startswith("cranebench/"):
                    continue
                if "/" in header:
                    problems.append(f'{where}: includes "{header}", which is in no room of the layer order')
                continue
            if target != room:
                included[room].add(target)
                if RANKS[target] >= RANKS[room]:
                    problems.append(
                        f'{where}: {room} (rank {RANKS[room]}) includes "{header}" of {target} '
                        f"(rank {RANKS[target]}): a room includes only rooms below it")
                if is_private(header):
                    problems.append(f'{where}: includes "{header}", a private header of {target}')
    libs = libraries(repo)
    for room, (name, links) in sorted(libs.items()):
        if room not in RANKS:
            problems.append(f"{room}: library {name} is in no room of the layer order (add it to RANKS)")
            continue
        wanted = set()
        for target in included[room]:
            if target not in libs:
                problems.append(f"{room}: includes {target}, which has no library")
                continue
            wanted.add(libs[target][0])
        for extra in sorted(links - wanted):
            problems.append(f"{room}: {name} links {extra} but includes nothing of it")
        for missing in sorted(wanted - links):
            problems.append(f"{room}: {name} includes headers of {missing} but does not link it")
    for room in RANKS:
        if room not in libs and room not in ("bench", "cli"):
            problems.append(f"{room}: a room of the layer order without a cranebench_library")
    for problem in problems:
        print(problem)
    if problems:
        print(f"check_layers: {len(problems)} breach(es) of the layer order")
        return 1
    print(f"check_layers: ok ({len(libs)} libraries, {len(RANKS)} rooms)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
