#!/usr/bin/env python3
"""The stability stress matrix (issue 8, doc/stability.md).

A 10 cm cube dropped flat onto a frictional floor, 50 us of impact, for every
combination of
  impact speed   1, 10, 100, 500, 1000, 2000 m/s,
  mesh           4^3, 8^3, 16^3 hexahedra (5 tetrahedra each),
  CFL factor     0.3, 0.6, 0.9, 1.0 (the largest the code accepts),
  physics        elastic (hypoelastic steel) and full (4340 steel: Johnson-
                 Cook plasticity and damage, Mie-Grueneisen, artificial
                 viscosity, failure, debris, contact).
For every run: finished or not, why not (hyfrac's one-line message), the
energy balance error, the deepest penetration, the mass error and the time.
A run that ends with exit status 0 but a non-finite number in its statistics
is a silent failure: --check makes the script fail on any, and on a run that
stops where it is expected to finish (every run but the elastic cube at
2000 m/s on the finest mesh, whose elements invert at 93 GPa: an elastic
material cannot fail, see doc/stability.md).

usage: matrix.py [--quick] [--check] [--hyfrac build/hyfrac]
                 [--markdown doc/stability.md]
--quick: 2 speeds x 1 mesh x 2 CFL factors x 2 physics (the ctest version).
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

MATERIALS = {
    "elastic": """    subsection Material
      set Density = 7850
      set Young's modulus = 200e9
      set Poisson's ratio = 0.3
    end
""",
    "full": """    subsection Material
      set Library material = 4340 steel
    end
""",
}


def scene(directory, speed, cells, cfl, physics):
    return f"""subsection Simulation
  set End time = 5e-5
  set CFL factor = {cfl}
  set Gravity = 0, 0, -9.81
end
subsection Output
  set Directory = {directory}
  set Write frames = false
  set Write snapshots = false
  set Frame interval = 1e-5
  set Progress interval = 0
end
subsection Bodies
  set Names = cube
  subsection cube
    set Box lower corner = -0.05, -0.05, 0.0001
    set Box upper corner = 0.05, 0.05, 0.1001
    set Box subdivisions = {cells}, {cells}, {cells}
    set Velocity = 0, 0, -{speed}
{MATERIALS[physics]}  end
end
subsection Ground
  set Planes = floor
  subsection floor
    set Friction coefficient = 0.3
  end
end
"""


def last_row(statistics):
    names, row = [], None
    with open(statistics) as f:
        for line in f:
            if line.startswith("#"):
                names.append(line.split(":", 1)[1].strip())
            elif line.strip():
                row = [float(v) for v in line.split()]
    return dict(zip(names, row)) if row else {}


def run(hyfrac, work, speed, cells, cfl, physics):
    name = f"v{speed}_n{cells}_c{cfl}_{physics}"
    directory = os.path.join(work, name)
    prm = directory + ".prm"
    with open(prm, "w") as f:
        f.write(scene(directory, speed, cells, cfl, physics))
    start = time.time()
    p = subprocess.run([hyfrac, prm], capture_output=True, text=True,
                       env=dict(os.environ, DEAL_II_NUM_THREADS="1"))
    seconds = time.time() - start
    result = dict(speed=speed, cells=cells, cfl=cfl, physics=physics,
                  status=p.returncode, seconds=seconds, why="",
                  energy=math.nan, penetration=math.nan, mass=math.nan)
    stderr = p.stderr.strip().splitlines()
    if p.returncode != 0:
        result["why"] = stderr[-1] if stderr else f"exit {p.returncode}"
    stats = os.path.join(directory, "statistics.txt")
    if os.path.exists(stats):
        row = last_row(stats)
        result["energy"] = row.get("energy balance error (relative)",
                                   math.nan)
        result["penetration"] = row.get("max penetration (m)", math.nan)
        result["mass"] = row.get("mass error (relative)", 0.0)
        result["finite"] = all(math.isfinite(v) for v in row.values())
    else:
        result["finite"] = p.returncode != 0
    return result


def expected_to_stop(r):
    """The elastic cube at 2000 m/s on 16^3 hexahedra: its elements invert
    (93 GPa of impact stress in a material that cannot fail), and the run
    says so and stops (doc/stability.md)."""
    return r["physics"] == "elastic" and r["speed"] == 2000 \
        and r["cells"] == 16 and r["cfl"] < 0.9


def markdown(results, command):
    lines = [
        "| speed (m/s) | tets | CFL | physics | finished | energy error |"
        " penetration (m) | mass error | time (s) | why not |",
        "|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        why = r["why"].replace("|", "/")
        why = why.replace("hyfrac: run failed: ", "")
        lines.append(
            f"| {r['speed']} | {5 * r['cells'] ** 3} | {r['cfl']} | "
            f"{r['physics']} | {'yes' if r['status'] == 0 else 'no'} | "
            f"{r['energy']:.2e} | {r['penetration']:.2e} | "
            f"{r['mass']:.1e} | {r['seconds']:.1f} | {why} |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--hyfrac", default="build/hyfrac")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--check", action="store_true")
    parser.add_argument("--markdown")
    a = parser.parse_args()
    if a.quick:
        speeds, meshes, cfls = [10, 2000], [4], [0.3, 1.0]
    else:
        speeds, meshes = [1, 10, 100, 500, 1000, 2000], [4, 8, 16]
        cfls = [0.3, 0.6, 0.9, 1.0]
    results = []
    silent = 0
    with tempfile.TemporaryDirectory() as work:
        for physics in ["elastic", "full"]:
            for cells in meshes:
                for speed in speeds:
                    for cfl in cfls:
                        r = run(a.hyfrac, work, speed, cells, cfl, physics)
                        results.append(r)
                        bad = r["status"] == 0 and not r["finite"]
                        # A failed run must say why, in one line.
                        bad = bad or (r["status"] != 0 and not r["why"])
                        # A stop where the matrix finishes is a failure.
                        bad = bad or (r["status"] != 0
                                      and not expected_to_stop(r))
                        silent += bad
                        print(f"{physics:8s} n={cells:2d} v={speed:5d} "
                              f"cfl={cfl:.1f}: "
                              f"{'finished' if r['status'] == 0 else 'stopped'}"
                              f" energy {r['energy']:.2e} penetration "
                              f"{r['penetration']:.2e} mass {r['mass']:.1e}"
                              f" {r['seconds']:.1f} s "
                              f"{'FAILURE ' if bad else ''}{r['why']}",
                              flush=True)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(markdown(results, " ".join(sys.argv)))
    if a.check and silent:
        sys.exit(f"matrix.py: {silent} runs failed silently or stopped "
                 "where they should finish")


if __name__ == "__main__":
    main()
