"""Real cranebench outputs for the reader's tests, made once per test process by the binary.

The binary is $CRANEBENCH_BINARY (CTest passes $<TARGET_FILE:cranebench>), else build/cli/cranebench
of this checkout; without either the tests are skipped. Outputs go to a temporary folder removed at
exit.
"""
import atexit
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT / "python") not in sys.path:
    sys.path.insert(0, str(ROOT / "python"))

DURATION_S = 2.0
SAMPLE_PERIOD_S = 0.001
CONTROLLERS = ["proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc"]
SWEEP_AXES = ["impact_peak_N", "mass"]
SWEEP_POINTS = 4

_root = None
_made = {}


def binary() -> Path:
    env = os.environ.get("CRANEBENCH_BINARY")
    path = Path(env).resolve() if env else ROOT / "build" / "cli" / "cranebench"
    if not path.is_file():
        if env:
            raise RuntimeError(f"CRANEBENCH_BINARY={env}: no such file")
        raise unittest.SkipTest(f"no cranebench binary ({path}); set CRANEBENCH_BINARY")
    return path


def temp_root() -> Path:
    global _root
    if _root is None:
        _root = Path(tempfile.mkdtemp(prefix="cranebench_pyreader_"))
        atexit.register(shutil.rmtree, _root, True)
    return _root


def scratch(name: str) -> Path:
    """A fresh empty folder for one test."""
    d = temp_root() / "scratch" / name
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    return d


def cranebench(*args, expect=0) -> str:
    """Runs the binary in the temporary folder; returns stdout, fails unless it exits `expect`."""
    r = subprocess.run([str(binary()), *map(str, args)], cwd=temp_root(), capture_output=True,
                       text=True, timeout=300)
    if r.returncode != expect:
        raise AssertionError(f"cranebench {' '.join(map(str, args))}: exit {r.returncode}, "
                             f"expected {expect}\n{r.stdout}\n{r.stderr}")
    return r.stdout


def version() -> str:
    return cranebench("--version").split()[-1]


def _once(name, make):
    if name not in _made:
        out = temp_root() / name
        make(out)
        _made[name] = out
    return _made[name]


def batch() -> Path:
    """`run harsh` for 2 s: three ok runs, traced every 10th sample."""
    return _once("batch", lambda out: cranebench(
        "run", "harsh", "--set", f"/simulation/duration_s={DURATION_S:g}", "--out", out,
        "--jobs", "2", "--quiet"))


def failed_at_start() -> Path:
    """`run harsh --gains paper` for 2 s: both ASMCs fail at t = 0 (K ~ 1e25 N), the SMC runs."""
    return _once("failed", lambda out: cranebench(
        "run", "harsh", "--gains", "paper", "--set", f"/simulation/duration_s={DURATION_S:g}",
        "--out", out, "--jobs", "2", "--quiet", expect=1))


def diverging() -> Path:
    """c1-waves on a 1 km crane for 1 s: the SMC's swing diverges, the passive run stays ok."""
    return _once("diverging", lambda out: cranebench(
        "run", "c1-waves", "--controllers", "passive,ngo-hong-smc", "--set",
        "/simulation/duration_s=1", "--set", "/plant/crane_height_m=1e3", "--out", out,
        "--jobs", "2", "--quiet", expect=1))


def decimated() -> Path:
    """rig-harsh (sensor noise, seed 1), the SMC alone, 1 s traced every 7th sample."""
    return _once("decimated", lambda out: cranebench(
        "run", "rig-harsh", "--controllers", "ngo-hong-smc", "--set", "/simulation/duration_s=1",
        "--trace-every", "7", "--out", out, "--jobs", "1", "--quiet"))


def sweep() -> Path:
    """scenarios/sweeps/impact-force.json shortened to 2 s (impact at 1 s), two of its impact
    values x two payload masses: 4 points x 3 controllers, traced every 10th sample."""
    def make(out):
        definition = temp_root() / "short-impact-force.json"
        definition.write_text(json.dumps({
            "extends": str(ROOT / "scenarios" / "sweeps" / "impact-force.json"),
            "description": "impact-force, shortened for the Python reader's tests",
            "set": [f"/simulation/duration_s={DURATION_S:g}",
                    "/disturbances/payload_pulses/0/start_s=1"],
            "axes": [
                {"name": "impact_peak_N", "pointer": "/disturbances/payload_pulses/0/peak_N",
                 "values": [[2, -2, 0], [6, -6, 0]]},
                {"name": "mass", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1.0]},
            ],
        }))
        cranebench("sweep", definition, "--jobs", "2", "--trace-every", "10", "--out", out, "-q")
    return _once("sweep", make)


def full_samples(duration_s=DURATION_S) -> int:
    """Controller samples of a run of `duration_s` at 1 kHz (t = 0 and the end included)."""
    return round(duration_s / SAMPLE_PERIOD_S) + 1


def trace_rows(samples: int, trace_every: int) -> int:
    """Rows of a trace keeping samples 0, k, 2k, ... of `samples`."""
    return (samples - 1) // trace_every + 1


def without_pandas(code: str) -> subprocess.CompletedProcess:
    """Runs `code` in a fresh interpreter in which `import pandas` fails."""
    prelude = ("import sys\nsys.modules['pandas'] = None\n"
               f"sys.path.insert(0, {str(ROOT / 'python')!r})\n")
    return subprocess.run([sys.executable, "-c", prelude + code], capture_output=True, text=True,
                          timeout=120)


def law_library() -> Path:
    """The example law pd-swing.so (CRANEBENCH_TEST_LAW), copied into the temporary folder (the
    binary loads only a library that its owner alone can write, in such a folder)."""
    law = os.environ.get("CRANEBENCH_TEST_LAW")
    if not law:
        raise unittest.SkipTest("CRANEBENCH_TEST_LAW is not set")
    d = temp_root() / "laws"
    d.mkdir(mode=0o755, exist_ok=True)
    copy = d / Path(law).name
    shutil.copyfile(law, copy)
    copy.chmod(0o755)
    return copy


def plugin_run() -> Path:
    """c3-initial-swing for 2 s with pd-swing.so beside the Ngo-Hong SMC, traced every 10th."""
    return _once("plugin", lambda out: cranebench(
        "run", "c3-initial-swing", "--controllers", f"ngo-hong-smc,{law_library()}", "--no-isolate", "--set",
        f"/simulation/duration_s={DURATION_S:g}", "--out", out, "--jobs", "2", "--quiet"))
