#!/usr/bin/env python3
"""Symmetric plate impact through contact (issue 35, item 5): two copper
columns of 10 mm (200 x 2 x 2 hexahedra of 5 tetrahedra each, lateral
rollers: uniaxial strain) meet at +-up, against the same impact in one body
(the `shock` test's column, whose mid-plane is a rigid wall by symmetry)
and against Rankine-Hugoniot (Us = c0 + s up, p = rho0 Us up; copper's
c0 = 3940 m/s, s = 1.489, doc/references.md).

For each up and material (hydrodynamic: Johnson-Cook A = 1 Pa, B = 0; and
the library's OFHC copper with its strength) it prints the shock speed from
the kinetic energy's slope after 0.4 us (each half loses rho0 A Us up^2 / 2
per second), the interface pressure (the surface contact force over the
section) against rho0 Us up, its range after 0.3 us, the deepest
penetration, how far the step fell, and the largest energy balance error.

usage: python3 contrib/benchmark/plate_impact.py [--hyfrac build/hyfrac]
       [--speeds 250,500,1000] [--out DIR] [--law penalty|constraint]

Release build; each run takes a few seconds.
"""
import argparse
import os
import subprocess
import tempfile

RHO0, C0, S = 8960.0, 3940.0, 1.489
SECTION = 2e-4 * 2e-4

MATERIAL = """      set Library material = OFHC copper
      set Equation of state = Mie-Grueneisen
{strength}"""
HYDRO = """      subsection Johnson-Cook
        set A = 1
        set B = 0
      end"""
ROLLERS = """    subsection Boundary conditions
      set Fixed velocity components = 2: y, 3: y, 4: z, 5: z
    end"""


def body(name, lower, upper, cells, velocity, material):
    return f"""  subsection {name}
    set Box lower corner = {lower}, 0, 0
    set Box upper corner = {upper}, 0.0002, 0.0002
    set Box subdivisions = {cells}, 2, 2
{velocity}
{ROLLERS}
    subsection Material
{material}
    end
  end
"""


def scene(directory, up, two_bodies, hydro, law="penalty"):
    material = MATERIAL.format(strength=HYDRO if hydro else "")
    if two_bodies:
        bodies = ("  set Names = a, b\n"
                  + body("a", -0.01, 0, 200, f"    set Velocity = {up}, 0, 0",
                         material)
                  + body("b", 1e-6, 0.010001, 200,
                         f"    set Velocity = {-up}, 0, 0", material))
    else:
        bodies = ("  set Names = column\n"
                  + body("column", -0.01, 0.01, 401,
                         "    set Initial velocity function = "
                         f"if(x < 0, {up}, {-up}); 0; 0", material))
    return f"""subsection Contact
  set Normal law = {law}
end
subsection Simulation
  set End time = 1.6e-6
  set Gravity = 0, 0, 0
end
subsection Output
  set Directory = {directory}
  set Frame interval = 2e-8
  set Write frames = false
  set Write snapshots = false
  set Progress interval = 0
end
subsection Bodies
{bodies}end
"""


def statistics(path):
    names = [line.split(":", 1)[1].strip()
             for line in open(path) if line.startswith("#")]
    rows = [[float(x) for x in line.split()]
            for line in open(path) if not line.startswith("#")]
    return {n: [row[i] for row in rows] for i, n in enumerate(names)}


def analyse(stats, up):
    us_rh = C0 + S * up
    p_rh = RHO0 * us_rh * up
    t = stats["time (s)"]
    ke = stats["kinetic energy (J)"]
    fit = [(1e6 * a, b) for a, b in zip(t, ke) if a >= 4e-7]
    n = len(fit)
    sx = sum(a for a, _ in fit)
    sy = sum(b for _, b in fit)
    sxx = sum(a * a for a, _ in fit)
    sxy = sum(a * b for a, b in fit)
    slope = 1e6 * (n * sxy - sx * sy) / (n * sxx - sx * sx)
    us = -slope / (RHO0 * SECTION * up * up)
    steps = stats["time step (s)"][1:]
    result = {"Us": us / us_rh - 1,
              "step fall": steps[0] / min(steps),
              "balance": max(abs(e) for e in
                             stats["energy balance error (relative)"])}
    if "surface contact force (N)" in stats:
        p = [f / SECTION for a, f in
             zip(t, stats["surface contact force (N)"]) if a > 3e-7]
        result["p"] = sum(p) / len(p) / p_rh - 1
        result["p range"] = (min(p) / p_rh, max(p) / p_rh)
        result["penetration"] = max(stats["max penetration (m)"])
    return result


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--hyfrac", default="build/hyfrac")
    parser.add_argument("--speeds", default="250,500,1000")
    parser.add_argument("--out", default=None)
    parser.add_argument("--law", default="penalty",
                        help="Contact/Normal law of the two-body runs")
    args = parser.parse_args()
    out = args.out or tempfile.mkdtemp(prefix="plate_impact.")
    os.makedirs(out, exist_ok=True)
    print("| up (m/s) | material | bodies | Us - RH | interface p - RH "
          "(range) | deepest penetration | step fell | largest balance "
          "error |")
    print("|---|---|---|---|---|---|---|---|")
    for up in [float(s) for s in args.speeds.split(",")]:
        for hydro in (True, False):
            for two in (False, True):
                name = (f"{'two' if two else 'one'}-{up:g}-"
                        f"{'hydro' if hydro else 'strength'}")
                directory = os.path.join(out, name)
                prm = directory + ".prm"
                with open(prm, "w") as f:
                    f.write(scene(directory, up, two, hydro, args.law))
                with open(directory + ".log", "w") as log:
                    code = subprocess.run([args.hyfrac, prm], stdout=log,
                                          stderr=subprocess.STDOUT).returncode
                if code != 0:
                    print(f"| {up:g} | {name}: exit status {code}, see "
                          f"{directory}.log |")
                    continue
                r = analyse(statistics(
                    os.path.join(directory, "statistics.txt")), up)
                contact = ("| {:+.2f} % ({:.0f} to {:.0f} %) | {:.0f} um "
                           .format(100 * r["p"], 100 * r["p range"][0],
                                   100 * r["p range"][1],
                                   1e6 * r["penetration"])
                           if two else "| | ")
                print(f"| {up:g} | {'hydrodynamic' if hydro else 'strength'} "
                      f"| {'two' if two else 'one'} | {100 * r['Us']:+.2f} % "
                      + contact
                      + f"| {r['step fall']:.1f}x | {r['balance']:.1e} |")
    print(f"plate_impact.py: runs in {out}")


if __name__ == "__main__":
    main()
