"""What the Python layer costs, measured in one run (docs/performance.md,
"Python"). Every measurement alternates its sides round by round, so a
change of load hits both, and reports CPU time (the process's, all
threads) beside wall time:

1. the default scene (512x512, phong), many renders on a kept renderer in
   one process: Python's ``Renderer.render()`` against the Rust API
   (``examples/python_peer.rs``), median and spread per render;
2. a ``--frames`` turntable of the torus, whole processes: ``shadelab
   render --turntable N`` (writing its PNGs) against a Python process
   taking the same frames as a list (and then saving each as PNG), and
   from an iterator (saving each as PNG as it comes), and the Rust API
   rendering the same frames and dropping them (``python_peer
   turntable``).

    python bench/python/api_overhead.py --peer target/release/examples/python_peer \\
        --cli target/release/shadelab [--also OTHER_VENV/bin/python]

Build the two Rust programs with ``cargo build --release --bin shadelab
--example python_peer`` and install the module with the README's command
(a release build). ``--also`` adds a second installation (say, the one
before a change) to every Python row.
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

LOOP = """
import json, sys, time
import shadelab
count = int(sys.argv[1])
rows = []
with shadelab.Renderer() as r:
    r.render()
    for _ in range(count):
        wall, cpu = time.perf_counter(), time.process_time()
        r.render()
        rows.append([(time.perf_counter() - wall) * 1e3, (time.process_time() - cpu) * 1e3])
print(json.dumps(rows))
"""

TURNTABLE = """
import json, sys, time
import shadelab
kind, frames, folder = sys.argv[1], int(sys.argv[2]), sys.argv[3]
wall, cpu = time.perf_counter(), time.process_time()
with shadelab.Renderer() as r:
    if kind in ("list", "listpng"):
        images = r.turntable(frames, "torus", eye=(0, 2, 4.5))
        assert len(images) == frames
        if kind == "listpng":
            for i, image in enumerate(images):
                image.save(f"{folder}/py-{i:03}.png")
    elif kind == "iter":
        for image in r.iter_turntable(frames, "torus", eye=(0, 2, 4.5)):
            pass
    else:
        for i, image in enumerate(r.iter_turntable(frames, "torus", eye=(0, 2, 4.5))):
            image.save(f"{folder}/py-{i:03}.png")
print(json.dumps({"wall": (time.perf_counter() - wall) * 1e3,
                  "cpu": (time.process_time() - cpu) * 1e3}))
"""

STARTUP = """
import shadelab
with shadelab.Renderer() as r:
    r.render(size=8)
"""


def children_cpu_ms():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (usage.ru_utime + usage.ru_stime) * 1e3


def process(argv):
    """Runs a whole process: (wall ms, CPU ms, its stdout)."""
    cpu, wall = children_cpu_ms(), time.perf_counter()
    out = subprocess.run(argv, check=True, capture_output=True, text=True).stdout
    return (time.perf_counter() - wall) * 1e3, children_cpu_ms() - cpu, out


def spread(values):
    """Median, and the 10th and 90th percentiles."""
    values = sorted(values)
    pick = lambda q: values[min(len(values) - 1, int(q * len(values)))]
    return statistics.median(values), pick(0.1), pick(0.9)


def more(a, b):
    return f"{100 * (a / b - 1):+.1f} %"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--peer", required=True, help="the python_peer example, built --release")
    parser.add_argument("--cli", required=True, help="the shadelab binary, built --release")
    parser.add_argument("--also", action="append", default=[],
                        help="another Python with shadelab installed (e.g. before a change)")
    parser.add_argument("--renders", type=int, default=200, help="renders per process and round")
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    pythons = [sys.executable] + args.also
    label = {p: ("this" if i == 0 else f"also {i}") for i, p in enumerate(pythons)}

    # 1. Single renders, alternating processes round by round.
    single = {"rust new scene": [], "rust same scene": []}
    single.update({f"python ({label[p]})": [] for p in pythons})
    rounds = {k: [] for k in single}
    for _ in range(args.rounds):
        _, _, out = process([args.peer, str(args.renders)])
        peer = json.loads(out)
        for key, rows in (("rust new scene", peer["new_scene"]),
                          ("rust same scene", peer["same_scene"])):
            single[key] += rows
            rounds[key].append(statistics.median(r[1] for r in rows))
        for p in pythons:
            _, _, out = process([p, "-c", LOOP, str(args.renders)])
            rows = json.loads(out.strip().splitlines()[-1])
            single[f"python ({label[p]})"] += rows
            rounds[f"python ({label[p]})"].append(statistics.median(r[1] for r in rows))

    print(f"## Default scene, {args.rounds} rounds x {args.renders} renders per side "
          "(ms per render: median [10th-90th percentile])\n")
    print("| side | CPU ms | wall ms | round medians of CPU (min-max) |")
    print("|---|---|---|---|")
    for key, rows in single.items():
        c, w = spread([r[1] for r in rows]), spread([r[0] for r in rows])
        print(f"| {key} | {c[0]:.2f} [{c[1]:.2f}-{c[2]:.2f}] | {w[0]:.2f} [{w[1]:.2f}-{w[2]:.2f}] "
              f"| {min(rounds[key]):.2f}-{max(rounds[key]):.2f} |")
    rust = spread([r[1] for r in single["rust new scene"]])[0]
    same = spread([r[1] for r in single["rust same scene"]])[0]
    print()
    for p in pythons:
        py = spread([r[1] for r in single[f"python ({label[p]})"]])[0]
        print(f"- python ({label[p]}) CPU: {more(py, rust)} against Rust making the scene per "
              f"call, {more(py, same)} against Rust keeping one scene")
    # The noise floor: how far the same side's round medians stray from
    # each other, against the effect being measured.
    floor = max((max(v) - min(v)) / statistics.median(v) for v in rounds.values())
    print(f"- noise floor (largest spread of one side's round medians): {100 * floor:.1f} %\n")

    # 2. The turntable, whole processes, alternating.
    sides = [("cli", None), ("rust", None)]
    for p in pythons:
        sides += [("list", p), ("list+png", p), ("iter", p), ("iter+png", p)]
    sides.append(("startup", sys.executable))
    results = {s: [] for s in sides}
    for _ in range(args.rounds):
        for kind, p in sides:
            with tempfile.TemporaryDirectory() as folder:
                if kind == "cli":
                    argv = [args.cli, "render", "--turntable", str(args.frames), "--mesh",
                            "torus", "--eye", "0,2,4.5", "-o", os.path.join(folder, "spin.png")]
                elif kind == "rust":
                    argv = [args.peer, "turntable", str(args.frames)]
                elif kind == "startup":
                    argv = [p, "-c", STARTUP]
                else:
                    argv = [p, "-c", TURNTABLE, kind.replace("+png", "png"), str(args.frames),
                            folder]
                try:
                    wall, cpu, out = process(argv)
                except subprocess.CalledProcessError:
                    continue  # an installation without iterators
                inside = json.loads(out.strip().splitlines()[-1]) if kind not in (
                    "cli", "startup") else {}
                results[(kind, p)].append((wall, cpu, inside.get("wall"), inside.get("cpu")))

    print(f"## {args.frames}-frame turntable, whole processes, median of {args.rounds} rounds\n")
    print("| side | CPU ms | wall ms | CPU vs CLI | wall vs CLI | in-process CPU ms | "
          "in-process wall ms |")
    print("|---|---|---|---|---|---|---|")
    cli_cpu = statistics.median(r[1] for r in results[("cli", None)])
    cli_wall = statistics.median(r[0] for r in results[("cli", None)])
    for (kind, p), rows in results.items():
        if not rows:
            continue
        wall = statistics.median(r[0] for r in rows)
        cpu = statistics.median(r[1] for r in rows)
        if kind == "cli":
            name = "shadelab render --turntable (PNGs)"
        elif kind == "rust":
            name = "Rust API, frames dropped (python_peer turntable)"
        else:
            name = f"python ({label[p]}) {kind}"
        inner = [r for r in rows if r[2] is not None]
        in_cpu = f"{statistics.median(r[3] for r in inner):.0f}" if inner else ""
        in_wall = f"{statistics.median(r[2] for r in inner):.0f}" if inner else ""
        print(f"| {name} | {cpu:.0f} | {wall:.0f} | {more(cpu, cli_cpu)} | "
              f"{more(wall, cli_wall)} | {in_cpu} | {in_wall} |")
    print("\n(startup: `import shadelab`, a renderer and one 8x8 render, the fixed cost in "
          "every Python row's whole-process figures)")


if __name__ == "__main__":
    main()
