#!/usr/bin/env python3
"""The paper's Table 1, measured (issue 7): runs the full scenes (node rule,
then the element rule for the particle counts), times them, rebuilds the
fragment shapes of the frames shown, renders the figures and writes
doc/scenes_table.md.

usage: python3 contrib/benchmark/scenes.py [--scenes vase,plate]
       [--hyfrac build/hyfrac] [--surface build/hyfrac-surface]
       [--skip-element] [--skip-runs] [--skip-surfaces]

Release build, 2 threads (DEAL_II_NUM_THREADS as set). The vase takes
about 14 minutes and its element-rule run (3 ms) 4, the plate 1 and 2, the
fragment shapes and figures 2.
"""
import argparse
import datetime
import os
import platform
import re
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(root, "contrib", "figures"))
from scene import statistics  # noqa: E402

# Paper (Zhang et al. 2006, Table 1): tets, nodes, particles at the end,
# frames, frame interval (s), CPU s per frame (2.8 GHz Xeon).
paper = {"vase": (40400, 13800, 3445, 650, 40e-6, 37.2),
         "plate": (23100, 5400, 644, 220, 50e-6, 21.5)}
# How long the element-rule runs go (s; None: the whole scene): the vase's
# makes ten times the particles and runs at a third of the speed.
element_end = {"vase": 3e-3, "plate": None}
# The frames the figures show (s) and the camera.
series = {"vase": ([3e-3, 6e-3, 9e-3, 12e-3, 15e-3], -75, 20, 2.6),
          "plate": ([1e-3, 3e-3, 6e-3, 11e-3], -60, 30, 1.0)}


def run(command, log):
    print("scenes.py: " + " ".join(command), flush=True)
    with open(log, "w") as f:
        subprocess.run(command, stdout=f, stderr=subprocess.STDOUT,
                       check=True, cwd=root)
    with open(log) as f:
        return f.read()


def variant(scene, directory, extra):
    """A copy of prm/<scene>.prm writing to @p directory, plus @p extra."""
    text = open(os.path.join(root, "prm", scene + ".prm")).read()
    text = re.sub(r"set Directory = .*", f"set Directory = {directory}", text)
    path = os.path.join(root, "prm", f".{scene}-{os.path.basename(directory)}.prm")
    with open(path, "w") as f:
        f.write(text + extra)
    return path


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--scenes", default="vase,plate")
    parser.add_argument("--hyfrac", default="build/hyfrac")
    parser.add_argument("--surface", default="build/hyfrac-surface")
    parser.add_argument("--skip-element", action="store_true")
    parser.add_argument("--skip-runs", action="store_true")
    parser.add_argument("--skip-surfaces", action="store_true")
    a = parser.parse_args()
    rows, stats_of = [], {}
    for scene in a.scenes.split(","):
        out = os.path.join(root, "output", scene)
        log = os.path.join(root, "output", scene + ".log")
        if not a.skip_runs:
            text = run([a.hyfrac, f"prm/{scene}.prm"], log)
        else:
            text = open(log).read()
        head = re.search(r"(\d+) tetrahedra, (\d+) nodes", text)
        tail = re.search(r"(\d+) steps in ([0-9.e+]+) s", text)
        tets, nodes = int(head.group(1)), int(head.group(2))
        steps, wall = int(tail.group(1)), float(tail.group(2))
        s = statistics(os.path.join(out, "statistics.txt"))
        frames = len(s["time (s)"]) - 1
        last = {n: s[n][-1] for n in s.names}
        element = None
        d = os.path.join(root, "output", scene + "_element")
        if a.skip_element:
            # An earlier run's, if there is one.
            if os.path.exists(os.path.join(d, "statistics.txt")):
                element = statistics(os.path.join(d, "statistics.txt"))
        else:
            prm = variant(scene, d,
                          "subsection Fracture\n  set Conversion rule = "
                          "element\nend\nsubsection Output\n  set Write "
                          "frames = false\n  set Write snapshots = false\n"
                          "end\n"
                          + (f"subsection Simulation\n  set End time = "
                             f"{element_end[scene]}\nend\n"
                             if element_end[scene] else ""))
            run([a.hyfrac, prm], d + ".log")
            os.remove(prm)
            element = statistics(os.path.join(d, "statistics.txt"))
        # The fragment shapes of the frames shown, then the figures.
        times, elevation, azimuth, zoom = series[scene]
        shown = [min(range(len(s["time (s)"])),
                     key=lambda k: abs(s["time (s)"][k] - t)) for t in times]
        prm = None if a.skip_surfaces else variant(scene, out,
                      "subsection Surface reconstruction\n  set First frame "
                      f"= {min(shown)}\n  set Last frame = {max(shown)}\n"
                      "end\n")
        if prm:
            run([a.surface, prm], os.path.join(root, "output",
                                               scene + "-surface.log"))
            os.remove(prm)
        stem = os.path.join(root, "doc", scene)
        subprocess.run(["xvfb-run", "-a", sys.executable,
                        os.path.join(root, "contrib", "figures", "scene.py"),
                        out, stem, "--times", ",".join(map(str, times)),
                        "--elevation", str(elevation), "--azimuth",
                        str(azimuth), "--zoom", str(zoom),
                        "--title", f"prm/{scene}.prm"],
                       check=True)
        subprocess.run(["xvfb-run", "-a", sys.executable,
                        os.path.join(root, "contrib", "figures",
                                     "fragments.py"), out, str(shown[-1]),
                        stem, "--elevation", str(elevation), "--azimuth",
                        str(azimuth)], check=True)
        rows.append((scene, tets, nodes, last, frames, steps, wall, element))
        stats_of[scene] = s

    date = datetime.date.today().isoformat()
    cpu = platform.processor() or platform.machine()
    threads = os.environ.get("DEAL_II_NUM_THREADS", "all (2)")
    with open(os.path.join(root, "doc", "scenes_table.md"), "w") as f:
        f.write(f"<!-- written by contrib/benchmark/scenes.py on {date}, "
                f"{cpu}, threads: {threads} -->\n\n"
                "# The paper's scenes, measured\n\n")
        f.write("| | tets | nodes | particles (end) | frames | frame "
                "interval | wall s per frame |\n|---|---|---|---|---|---|---|\n")
        for scene, tets, nodes, last, frames, steps, wall, element in rows:
            p = paper[scene]
            alive = int(last["particles"])
            born = alive + int(last["lost particles"])
            f.write(f"| {scene}, paper | {p[0]} | {p[1]} | {p[2]} | {p[3]} | "
                    f"{1e6 * p[4]:g} us | {p[5]} (CPU, 2.8 GHz Xeon) |\n")
            f.write(f"| {scene}, hyfrac | {tets} | {nodes} | {born} born, "
                    f"{alive} in the region | {frames} | "
                    f"{1e6 * p[4]:g} us | {wall / frames:.2f} |\n")
        f.write("\n| | steps | nodes turned into particles | particles, element "
                "rule | fragments (>= 1 % of the mass) | largest fragment | "
                "particles left inside | mass error | balance error |\n"
                "|---|---|---|---|---|---|---|---|---|\n")
        for scene, tets, nodes, last, frames, steps, wall, element in rows:
            el = "-"
            if element:
                # At the element run's end, against the node rule then.
                t = element["time (s)"][-1]
                k = min(range(len(stats_of[scene]["time (s)"])),
                        key=lambda i: abs(stats_of[scene]["time (s)"][i] - t))
                node = stats_of[scene]
                el = (f"{int(element['particles'][-1])} "
                      f"(node rule {int(node['particles'][k] + node['lost particles'][k])})"
                      f" at {1e3 * t:g} ms")
            turned = (last["particles"] + last["lost particles"]
                      + last["merged births"])
            f.write(f"| {scene} | {steps} | "
                    f"{100 * turned / nodes:.0f} % | {el} | "
                    f"{int(last['fragments'])} "
                    f"({int(last['large fragments (>= 1 % of the mass)'])}) | "
                    f"{100 * last['largest fragment (mass fraction)']:.0f} % | "
                    f"{int(last['particles inside intact material'])} | "
                    f"{last['mass error (relative)']:.1e} | "
                    f"{100 * last['energy balance error (relative)']:.1f} % |\n")
    print("scenes.py: wrote doc/scenes_table.md")


if __name__ == "__main__":
    main()
