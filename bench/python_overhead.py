#!/usr/bin/env python3
"""What Python costs over C++: the example shot at 1920 x 1080 (make_character's drawing, the
shadow group, the preview composite), two loops run in each language on the same graph file,
alternating C++ and Python process by process (pairs), each loop in its own process:
  edit   - the shadow's light azimuth set to a new value, then the preview's whole picture pulled
           (Python: Graph.set + Evaluator.evaluate; C++: parseParamValue in place + pullImage);
  cached - the preview pulled again with no edit (hashing and the cache lookup).
Reports each side's median of per-process medians and Python's time over C++'s.

  PYTHONPATH=build/release/python /usr/bin/python3 bench/python_overhead.py [PAIRS] [ITERATIONS]
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

BUILD = os.environ.get("KAGE_BUILD", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "release"))
W, H = 1920, 1080

PY_LOOP = r"""
import json, math, sys, time
import kage
path, mode, iterations, warmup = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
g = kage.Graph.load(path)
ev = kage.Evaluator(g)
value = 0.0
ms = []
for i in range(warmup + iterations):
    start = time.perf_counter()
    if mode == "edit":
        value += 1
        g.set("shadow", "light_azimuth", 20 + math.fmod(value, 40.0) + value * 1e-6)
    ev.evaluate("preview", 1)
    t = (time.perf_counter() - start) * 1e3
    if i >= warmup:
        ms.append(t)
ms.sort()
print(json.dumps({"side": "Python", "mode": mode, "median_ms": ms[len(ms) // 2], "p90_ms": ms[len(ms) * 9 // 10]}))
"""


def shot(folder):
    frames = os.path.join(folder, "frames")
    subprocess.run([os.path.join(BUILD, "examples", "make_character"), frames, "--frames", "1", "--width", str(W), "--height", str(H)],
                   check=True, stdout=subprocess.DEVNULL)
    path = os.path.join(folder, "shot.kage")
    with open(path, "w") as f:
        json.dump({"kage": 1, "nodes": {
            "character": {"type": "Read", "params": {"file": "frames/walk.####.png"}},
            "background": {"type": "Constant", "params": {"width": W, "height": H}},
            "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
                       "params": {"blur_sigma": 2.0, "simplify_sigma": 1.5, "opacity": 0.6, "light_azimuth": 30.0}},
            "under": {"type": "Composite", "inputs": {"A": "shadow", "B": "background"}},
            "preview": {"type": "Composite", "inputs": {"A": "character", "B": "under"}}}}, f)
    return path


def run(side, path, mode, iterations, warmup):
    if side == "C++":
        cmd = [os.path.join(BUILD, "bench", "kage_edit_loop"), path, mode, str(iterations), str(warmup)]
    else:
        cmd = [sys.executable, "-c", PY_LOOP, path, mode, str(iterations), str(warmup)]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)["median_ms"]


def main():
    pairs = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    iterations = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    with tempfile.TemporaryDirectory() as d:
        path = shot(d)
        print(f"{W} x {H}, {pairs} pairs of processes, {iterations} iterations each (after a warm-up), load {os.getloadavg()[0]:.2f}")
        for mode, warmup in (("edit", 50), ("cached", 50)):
            times = {"C++": [], "Python": []}
            for p in range(pairs):
                order = ("C++", "Python") if p % 2 == 0 else ("Python", "C++")
                for side in order:
                    times[side].append(run(side, path, mode, iterations, warmup))
            c, py = statistics.median(times["C++"]), statistics.median(times["Python"])
            print(f"{mode:7s} C++ {c:9.4f} ms  Python {py:9.4f} ms  Python / C++ {py / c:6.3f}  (+{(py - c) * 1e3:.1f} us)")
            print(f"        per pair: C++ {[round(x, 4) for x in times['C++']]}, Python {[round(x, 4) for x in times['Python']]}")
        print(f"load {os.getloadavg()[0]:.2f} after")


if __name__ == "__main__":
    main()
