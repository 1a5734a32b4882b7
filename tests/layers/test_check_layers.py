#!/usr/bin/env python3
"""check_layers.py must refuse each kind of breach it claims to catch: a tree that obeys the order
passes, and each planted breach (an upward include, an include between two rooms of one rank, a
private header used from another room, a missing or an extra link) fails with its own message."""
import pathlib
import subprocess
import sys
import tempfile

CHECK = pathlib.Path(__file__).with_name("check_layers.py")


def tree(root: pathlib.Path, files: dict):
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")


def libraries(links: dict) -> dict:
    """A CMakeLists.txt per room declaring its library and the libraries it links."""
    out = {}
    for room, libs in links.items():
        folder = "" if "/" not in room else f" FOLDER {room}"
        cmake_dir = room.split("/")[0]
        name = "cranebench_" + room.replace("/", "_")
        out.setdefault(f"{cmake_dir}/CMakeLists.txt", "")
        out[f"{cmake_dir}/CMakeLists.txt"] += (
            f"cranebench_library({name}{folder} SOURCES x.cpp PUBLIC_LIBS {' '.join(libs)})\n")
    return out


# Every room of the order, each linking the rooms it includes below (core, plant: nothing).
GOOD_LINKS = {
    "core": [], "json": ["cranebench_core"], "plant": ["cranebench_core"],
    "controllers": ["cranebench_plant"], "sim": ["cranebench_controllers"],
    "scenarios/reader": ["cranebench_sim", "cranebench_json"], "output": ["cranebench_scenarios_reader"],
    "harness/check": ["cranebench_json"], "harness/batch": ["cranebench_output"],
    "harness/tune": ["cranebench_harness_batch"],
}
GOOD_FILES = {
    "core/a.hpp": "#pragma once\n", "json/j.hpp": '#include "core/a.hpp"\n',
    "json/j_internal.hpp": "#pragma once\n", "json/j.cpp": '#include "json/j_internal.hpp"\n',
    "plant/p.hpp": '#include "core/a.hpp"\n', "controllers/c.hpp": '#include "plant/p.hpp"\n',
    "sim/s.hpp": '#include "controllers/c.hpp"\n',
    "scenarios/reader/r.hpp": '#include "sim/s.hpp"\n#include "json/j.hpp"\n',
    "output/o.hpp": '#include "scenarios/reader/r.hpp"\n', "harness/check/k.hpp": '#include "json/j.hpp"\n',
    "harness/batch/b.hpp": '#include "output/o.hpp"\n',
    "harness/tune/t.hpp": '#include "harness/batch/b.hpp"\n',
    "cli/main.cpp": '#include "harness/tune/t.hpp"\n', "bench/b.cpp": '#include "sim/s.hpp"\n',
}


def run(files: dict, links: dict):
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        tree(root, {**files, **libraries(links)})
        result = subprocess.run([sys.executable, str(CHECK), str(root)], capture_output=True,
                                text=True, check=False)
        return result.returncode, result.stdout


def expect(name: str, files: dict, links: dict, code: int, message: str):
    got_code, out = run(files, links)
    if got_code != code or message not in out:
        print(f"FAIL {name}: exit {got_code} (want {code}); want {message!r} in:\n{out}")
        return False
    print(f"ok   {name}")
    return True


def main() -> int:
    cases = [
        ("an ordered tree passes", GOOD_FILES, GOOD_LINKS, 0, "check_layers: ok"),
        ("an upward include fails", {**GOOD_FILES, "plant/up.cpp": '#include "sim/s.hpp"\n'},
         {**GOOD_LINKS, "plant": ["cranebench_core", "cranebench_sim"]}, 1,
         'plant (rank 1) includes "sim/s.hpp" of sim (rank 3)'),
        ("an include between rooms of one rank fails",
         {**GOOD_FILES, "json/side.cpp": '#include "plant/p.hpp"\n'},
         {**GOOD_LINKS, "json": ["cranebench_core", "cranebench_plant"]}, 1,
         'json (rank 1) includes "plant/p.hpp" of plant (rank 1)'),
        ("a private header from another room fails",
         {**GOOD_FILES, "scenarios/reader/r.cpp": '#include "json/j_internal.hpp"\n'}, GOOD_LINKS, 1,
         'includes "json/j_internal.hpp", a private header of json'),
        ("an include without its link fails",
         {**GOOD_FILES, "sim/s.cpp": '#include "core/a.hpp"\n'}, GOOD_LINKS, 1,
         "sim: cranebench_sim includes headers of cranebench_core but does not link it"),
        ("a link without an include fails", GOOD_FILES,
         {**GOOD_LINKS, "harness/check": ["cranebench_json", "cranebench_sim"]}, 1,
         "harness/check: cranebench_harness_check links cranebench_sim but includes nothing of it"),
    ]
    results = [expect(*case) for case in cases]
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main())
