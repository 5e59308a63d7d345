"""Raw `mj_step` rate of several MuJoCo builds on the same models, in one process, in one run.

The env pool's rate beside EnvPool's (docs/PERFORMANCE.md) compares two stacks that also differ in their physics
library: ours steps Debian's MuJoCo 2.2.2, EnvPool 1.2.5 its own static MuJoCo 3.6.0. This benchmark measures the
libraries alone: each shared library is loaded with ctypes (so every build pays the same per-call cost, measured and
printed), the model is loaded from the same XML file with `mj_loadXML`, and the loop is `mj_step` with zero control
from `mj_resetData`'s initial state, reset every `--reset` steps, so every build simulates the same motion from the
same state. Builds take turns within each repeat (rotating which goes first) and each cell is the best repeat.

Models are Gymnasium 0.29.1's v4 XML files (found through the installed `gymnasium` package, or `--assets`). MuJoCo
3 changed some defaults, so a difference in rate is the build and the version together, not the compiler alone.

Usage::

    python crates/envs/benches/mujoco_builds.py \\
        --lib debian-2.2.2=/usr/lib/x86_64-linux-gnu/libmujoco.so.2.2.2 \\
        --lib wheel-3.6.0=/path/to/venv/lib/python3.11/site-packages/mujoco/libmujoco.so.3.6.0 \\
        --models hopper,ant,humanoid --seconds 1.0 --repeats 5
"""

import argparse
import ctypes
import os
import platform
import time


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


class Build:
    """One MuJoCo shared library, loaded privately (RTLD_LOCAL) so several builds live in one process."""

    def __init__(self, name, path):
        self.name = name
        self.lib = ctypes.CDLL(path, mode=os.RTLD_LOCAL | os.RTLD_NOW)
        self.lib.mj_versionString.restype = ctypes.c_char_p
        self.lib.mj_loadXML.restype = ctypes.c_void_p
        self.lib.mj_loadXML.argtypes = [ctypes.c_char_p, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int]
        self.lib.mj_makeData.restype = ctypes.c_void_p
        self.lib.mj_makeData.argtypes = [ctypes.c_void_p]
        self.lib.mj_step.restype = None
        self.lib.mj_step.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        self.lib.mj_resetData.restype = None
        self.lib.mj_resetData.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        self.lib.mj_deleteData.argtypes = [ctypes.c_void_p]
        self.lib.mj_deleteModel.argtypes = [ctypes.c_void_p]
        self.version = self.lib.mj_versionString().decode()

    def load(self, xml):
        error = ctypes.create_string_buffer(1000)
        model = self.lib.mj_loadXML(xml.encode(), None, error, len(error))
        if not model:
            raise SystemExit(f"{self.name}: mj_loadXML({xml}) failed: {error.value.decode()}")
        return model, self.lib.mj_makeData(model)

    def rate(self, model, data, seconds, reset):
        """mj_step calls per second over whole blocks of `reset` steps, until `seconds` have passed."""
        step, reset_data = self.lib.mj_step, self.lib.mj_resetData
        steps, start = 0, time.perf_counter()
        while True:
            reset_data(model, data)
            for _ in range(reset):
                step(model, data)
            steps += reset
            elapsed = time.perf_counter() - start
            if elapsed >= seconds:
                return steps / elapsed

    def call_overhead(self, calls=200_000):
        """Seconds per ctypes call of a function that does nothing (mj_version), the loop's fixed cost."""
        version = self.lib.mj_version
        start = time.perf_counter()
        for _ in range(calls):
            version()
        return (time.perf_counter() - start) / calls


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--lib", action="append", required=True, help="NAME=PATH of a libmujoco shared library")
    parser.add_argument("--models", default="hopper,ant,humanoid", help="Gymnasium v4 asset names, without .xml")
    parser.add_argument("--assets", help="folder of the XML files (default: the installed gymnasium's)")
    parser.add_argument("--seconds", type=float, default=1.0)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--reset", type=int, default=1000, help="mj_step calls between resets")
    args = parser.parse_args()
    if args.assets is None:
        import gymnasium

        args.assets = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets")
    builds = []
    for spec in args.lib:
        name, sep, path = spec.partition("=")
        if not sep:
            raise SystemExit(f"--lib `{spec}`: expected NAME=PATH")
        builds.append(Build(name, path))
    print(f"CPU: {cpu_model()}, {os.cpu_count()} cores; " + ", ".join(f"{b.name}: MuJoCo {b.version}" for b in builds))
    print("ctypes call overhead: " + ", ".join(f"{b.name} {b.call_overhead() * 1e6:.2f} µs" for b in builds))
    models = args.models.split(",")
    loaded = {(b, m): b.load(os.path.join(args.assets, f"{m}.xml")) for b in builds for m in models}
    best = {key: 0.0 for key in loaded}
    for repeat in range(args.repeats):
        order = builds[repeat % len(builds):] + builds[:repeat % len(builds)]
        for m in models:
            for b in order:
                model, data = loaded[(b, m)]
                best[(b, m)] = max(best[(b, m)], b.rate(model, data, args.seconds, args.reset))
    first = builds[0]
    print("| model | " + " | ".join(f"{b.name} mj_step/s" for b in builds) + " | "
          + " | ".join(f"{b.name} / {first.name}" for b in builds[1:]) + " |")
    print("|---|" + "---:|" * (2 * len(builds) - 1))
    for m in models:
        cells = [f"{best[(b, m)]:,.0f}" for b in builds]
        ratios = [f"{best[(b, m)] / best[(first, m)]:.2f}" for b in builds[1:]]
        print(f"| {m} | " + " | ".join(cells + ratios) + " |")
    for (b, _), (model, data) in loaded.items():
        b.lib.mj_deleteData(data)
        b.lib.mj_deleteModel(model)


if __name__ == "__main__":
    main()
