#!/usr/bin/env python3
"""Fuzzing hyfrac's input paths (issue 40; doc/testing.md).

Mutates the shipped scenes, meshes and checkpoints and runs hyfrac on each
mutant under a time limit. A mutant fails the check when hyfrac
  - crashes (killed by a signal: a segmentation fault, an abort),
  - hangs (runs past the time limit),
  - ends with an exit status other than 0, 1 (bad input) or 2 (the run
    failed): 3 is an exception nobody turned into a message,
  - ends non-zero without exactly one line on stderr starting with
    "hyfrac: error: " (status 1) or "hyfrac: run failed: " (status 2),
  - writes bytes that are not text to the terminal (a file echoed),
  - writes to stderr and exits 0,
  - or exits 0 on a mutant that is broken for certain (a number replaced by
    garbage, an entry or subsection name mangled, an 'end' or 'subsection'
    line dropped, a mesh cut short before its end or missing a node or
    element line, every checkpoint corrupted under Resume computation =
    true, a checkpoint of another scene).
Mutants that may or may not be valid (a line dropped or repeated, a value
negated, scaled or zeroed, a digit of a mesh changed, the latest checkpoint
corrupted under auto) may end either way, as long as they end cleanly; a
run resumed past a corrupted checkpoint must say that it skipped it.

Every mutant also gets "Maximum number of steps = 30" appended, so that a
mutated end time or step cannot make a long run of it; hyfrac runs on one
rank. The mutants come from a seeded generator: the same seed, the same
mutants.

usage: fuzz.py --hyfrac build/hyfrac [--source .] [--mutants 1000]
               [--seed 1] [--jobs 2] [--timeout 60] [--keep DIR]
               [--mpirun mpirun --ranks 2]
With --ranks N every run (the base runs included) is "mpirun -np N":
then an error on one rank must end them all within the time limit, and
mpirun's own report of the exit status (its lines between rows of dashes)
is not counted.
Prints one line per failing mutant and a summary by kind; exit status 1 if
any failed. --keep DIR keeps each failing mutant's directory there.
"""
import argparse
import collections
import concurrent.futures
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile

# The scenes mutated, relative to the source directory; each small enough
# to set up and run 30 steps in about a second.
SCENES = [
    "prm/granite_drop.prm",
    "prm/plate_coarse.prm",
    "tests/contact_one_pass.prm",
    "tests/contact_parallel.prm",
    "tests/geo_mesh.prm",
    "tests/granite_drop_element.prm",
    "tests/parallel_drop.prm",
    "tests/parallel_inelastic.prm",
]
# The scene every checkpoint mutant resumes, and the one a foreign
# checkpoint comes from.
CHECKPOINT_SCENE = "prm/granite_drop.prm"
FOREIGN_SCENE = "tests/parallel_drop.prm"

LIMIT = """subsection Simulation
  set Maximum number of steps = {steps}
end
subsection Output
  set Directory = out
end
"""

GARBAGE = ["abc", "1..2", "--1", "1e", "0x1g", "one", "1,5"]
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class Mutant:
    """A scene to run in its own directory, what was done to it, and
    whether it is broken for certain."""

    def __init__(self, kind, what, broken):
        self.kind = kind
        self.what = what
        self.broken = broken
        self.files = {}  # name -> bytes, written into the directory
        self.copies = []  # (source path, name) copied into it
        self.scene = "scene.prm"
        self.expect_skip = False  # the output must say it skipped one


def read_lines(path):
    with open(path, encoding="utf-8") as f:
        return f.read().split("\n")


def set_line(line):
    """(indent, entry, value) of a 'set' line, else None."""
    m = re.match(r"^(\s*)set\s+([^=]+?)\s*=\s*(.*?)\s*(#.*)?$", line)
    return (m.group(1), m.group(2), m.group(3)) if m else None


def mesh_files(scene_path, lines):
    """The mesh files a scene names, as (path on disk, name in the scene)."""
    found = []
    for line in lines:
        s = set_line(line)
        if s and s[1] == "Mesh" and s[2] not in ("box", "cylinder", "sphere"):
            for base in (os.path.dirname(scene_path), os.getcwd()):
                path = os.path.join(base, s[2])
                if os.path.isfile(path):
                    found.append((path, s[2]))
                    break
    return found


# ---------------------------------------------------------------- scenes
def mutate_scene(rng, scene_path):
    lines = read_lines(scene_path)
    structural = [i for i, l in enumerate(lines)
                  if re.match(r"^\s*(subsection|end)\b", l)]
    settings = [i for i, l in enumerate(lines) if set_line(l)]
    numeric = [i for i in settings
               if all(NUMBER.match(c.strip())
                      for c in set_line(lines[i])[2].split(","))]
    operator = rng.choice(["drop", "duplicate", "swap", "garbage", "entry",
                           "subsection", "structure", "scale", "bool"])
    name = os.path.basename(scene_path)
    if operator == "drop" and settings:
        i = rng.choice(settings)
        m = Mutant("scene: drop a line", f"{name}:{i + 1} dropped", False)
        del lines[i]
    elif operator == "duplicate":
        i = rng.randrange(len(lines))
        m = Mutant("scene: repeat a line", f"{name}:{i + 1} repeated", False)
        lines.insert(i, lines[i])
    elif operator == "swap" and len(lines) > 2:
        i = rng.randrange(len(lines) - 1)
        m = Mutant("scene: swap two lines", f"{name}:{i + 1} swapped", False)
        lines[i], lines[i + 1] = lines[i + 1], lines[i]
    elif operator == "garbage" and numeric:
        i = rng.choice(numeric)
        indent, entry, value = set_line(lines[i])
        parts = value.split(",")
        k = rng.randrange(len(parts))
        parts[k] = " " + rng.choice(GARBAGE) if k else rng.choice(GARBAGE)
        m = Mutant("scene: a number made garbage",
                   f"{name}:{i + 1} {entry} = {','.join(parts)}", True)
        lines[i] = f"{indent}set {entry} = {','.join(parts)}"
    elif operator == "entry" and settings:
        i = rng.choice(settings)
        indent, entry, value = set_line(lines[i])
        m = Mutant("scene: an entry's name mangled",
                   f"{name}:{i + 1} {entry}x", True)
        lines[i] = f"{indent}set {entry}x = {value}"
    elif operator == "subsection" and structural:
        opening = [i for i in structural
                   if lines[i].strip().startswith("subsection")]
        i = rng.choice(opening)
        m = Mutant("scene: a subsection's name mangled",
                   f"{name}:{i + 1} {lines[i].strip()}x", True)
        lines[i] = lines[i].rstrip() + "x"
    elif operator == "structure" and structural:
        i = rng.choice(structural)
        m = Mutant("scene: a subsection or end dropped",
                   f"{name}:{i + 1} '{lines[i].strip()}' dropped", True)
        del lines[i]
    elif operator == "scale" and numeric:
        i = rng.choice(numeric)
        indent, entry, value = set_line(lines[i])
        parts = [p.strip() for p in value.split(",")]
        k = rng.randrange(len(parts))
        how = rng.choice(["negated", "zero", "x1e6", "/1e6", "+1"])
        x = float(parts[k])
        integer = re.match(r"^[-+]?\d+$", parts[k]) is not None
        y = {"negated": -x, "zero": 0.0, "x1e6": x * 1e6, "/1e6": x / 1e6,
             "+1": x + 1}[how]
        parts[k] = str(int(y)) if integer else repr(y)
        m = Mutant("scene: a number changed",
                   f"{name}:{i + 1} {entry} {how}: {', '.join(parts)}", False)
        lines[i] = f"{indent}set {entry} = {', '.join(parts)}"
    elif operator == "bool":
        flags = [i for i in settings
                 if set_line(lines[i])[2] in ("true", "false")]
        if not flags:
            return mutate_scene(rng, scene_path)
        i = rng.choice(flags)
        indent, entry, value = set_line(lines[i])
        flipped = "false" if value == "true" else "true"
        m = Mutant("scene: a flag flipped",
                   f"{name}:{i + 1} {entry} = {flipped}", False)
        lines[i] = f"{indent}set {entry} = {flipped}"
    else:
        return mutate_scene(rng, scene_path)
    m.files["scene.prm"] = ("\n".join(lines) + "\n"
                            + LIMIT.format(steps=30)).encode()
    m.copies = mesh_files(scene_path, read_lines(scene_path))
    return m


# ---------------------------------------------------------------- meshes
def msh_scene(mesh_name):
    return f"""subsection Bodies
  set Names = block
  subsection block
    set Mesh = {mesh_name}
    set Velocity = 0, 0, -10
    subsection Material
      set Library material = granite
    end
  end
end
subsection Ground
  set Planes = floor
  subsection floor
    set Point = 0, 0, -0.01
  end
end
""" + LIMIT.format(steps=30)


def section_lines(lines, section):
    """Indices of the lines strictly inside $section ... $Endsection,
    after its count line(s)."""
    try:
        start = lines.index("$" + section)
        end = lines.index("$End" + section)
    except ValueError:
        return []
    return list(range(start + 2, end))


def mutate_mesh(rng, meshes):
    mesh_name, text = rng.choice(sorted(meshes.items()))
    lines = text.split("\n")
    v2 = lines[1].startswith("2")
    operator = rng.choice(["truncate", "digit", "swap", "drop_node",
                           "drop_element", "duplicate"])
    if operator == "truncate":
        end = text.index("$EndElements")
        cut = rng.randrange(1, end)
        m = Mutant("mesh: cut short", f"{mesh_name} cut at byte {cut}", True)
        data = text[:cut]
    elif operator == "digit":
        digits = [i for i, c in enumerate(text) if c.isdigit()]
        i = rng.choice(digits)
        new = rng.choice([d for d in "0123456789" if d != text[i]])
        m = Mutant("mesh: a digit changed",
                   f"{mesh_name} byte {i}: {text[i]} -> {new}", False)
        data = text[:i] + new + text[i + 1:]
    elif operator == "swap":
        i = rng.randrange(len(lines) - 1)
        m = Mutant("mesh: two lines swapped",
                   f"{mesh_name} lines {i + 1}, {i + 2}", False)
        lines[i], lines[i + 1] = lines[i + 1], lines[i]
        data = "\n".join(lines)
    elif operator in ("drop_node", "drop_element") and v2:
        section = "Nodes" if operator == "drop_node" else "Elements"
        i = rng.choice(section_lines(lines, section))
        m = Mutant(f"mesh: a line of {section} dropped",
                   f"{mesh_name} line {i + 1} dropped", True)
        del lines[i]
        data = "\n".join(lines)
    elif operator == "duplicate":
        i = rng.randrange(len(lines))
        m = Mutant("mesh: a line repeated",
                   f"{mesh_name} line {i + 1} repeated", False)
        lines.insert(i, lines[i])
        data = "\n".join(lines)
    else:
        return mutate_mesh(rng, meshes)
    m.files[mesh_name] = data.encode()
    m.files["scene.prm"] = msh_scene(mesh_name).encode()
    return m


# ---------------------------------------------------------- checkpoints
def checkpoint_parts(run_directory):
    parts = []
    root = os.path.join(run_directory, "checkpoints")
    for step in sorted(os.listdir(root)):
        for f in sorted(os.listdir(os.path.join(root, step))):
            parts.append(os.path.join("checkpoints", step, f))
    return parts


def mutate_checkpoint(rng, base, foreign):
    """A copy of the base run's output with its checkpoints mutated."""
    steps = sorted(os.listdir(os.path.join(base, "checkpoints")),
                   key=lambda s: int(s.split("-")[1]))
    operator = rng.choice(["flip", "truncate", "empty", "flip_all",
                           "foreign", "drop_complete"])
    resume = "auto"
    files = {}
    latest = os.path.join("checkpoints", steps[-1], "rank-0000.bin")
    data = open(os.path.join(base, latest), "rb").read()

    def flipped(blob):
        i = rng.randrange(len(blob))
        return blob[:i] + bytes([blob[i] ^ (1 << rng.randrange(8))]) \
            + blob[i + 1:], i

    if operator == "flip":
        files[latest], i = flipped(data)
        m = Mutant("checkpoint: the latest corrupted (auto)",
                   f"{latest}: a bit of byte {i} flipped", False)
        m.expect_skip = True
    elif operator == "truncate":
        cut = rng.randrange(len(data))
        files[latest] = data[:cut]
        m = Mutant("checkpoint: the latest cut short (auto)",
                   f"{latest} cut at byte {cut}", False)
        m.expect_skip = True
    elif operator == "empty":
        files[latest] = b""
        m = Mutant("checkpoint: the latest empty (auto)", latest, False)
        m.expect_skip = True
    elif operator == "flip_all":
        resume = "true"
        for s in steps:
            part = os.path.join("checkpoints", s, "rank-0000.bin")
            files[part], i = flipped(
                open(os.path.join(base, part), "rb").read())
        m = Mutant("checkpoint: every one corrupted (true)",
                   "a bit flipped in each of " + ", ".join(steps), True)
    elif operator == "foreign":
        resume = "true"
        m = Mutant("checkpoint: of another scene (true)",
                   f"the checkpoints of {FOREIGN_SCENE}", True)
    else:
        resume = "true"
        for s in steps:
            files[os.path.join("checkpoints", s, "complete")] = None
        m = Mutant("checkpoint: none complete (true)",
                   "every 'complete' removed", True)
    m.base = foreign if operator == "foreign" else base
    m.checkpoint_files = files
    scene = read_lines(CHECKPOINT_SCENE_PATH)
    m.files["scene.prm"] = ("\n".join(scene) + "\n" + LIMIT.format(steps=60)
                            + "subsection Checkpoints\n  set Interval = 0\n"
                            f"  set Resume computation = {resume}\nend\n"
                            ).encode()
    return m


# ------------------------------------------------------------ running
LAUNCH = []  # the MPI launcher and its arguments, or nothing


def run(hyfrac, directory, scene, timeout):
    process = subprocess.Popen(LAUNCH + [hyfrac, scene], cwd=directory,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               start_new_session=True)
    try:
        out, err = process.communicate(timeout=timeout)
        return process.returncode, out, err
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        out, err = process.communicate()
        return None, out, err


TEXT = re.compile(rb"^[\t\n\r\x20-\x7e\x80-\xff]*$")


def without_launcher(err):
    """stderr without mpirun's reports, which it frames by rows of
    dashes."""
    if not LAUNCH:
        return err
    kept, inside = [], False
    for line in err.split(b"\n"):
        if re.match(rb"^-{20,}$", line):
            inside = not inside
        elif not inside:
            kept.append(line)
    return b"\n".join(kept)


def judge(m, status, out, err):
    """What is wrong with how hyfrac ended, or None."""
    if status is None:
        return "hang"
    if status < 0:
        return f"crash (signal {-status})"
    if not TEXT.match(out) or not TEXT.match(err):
        return "bytes that are not text on the terminal"
    err = without_launcher(err)
    lines = err.decode(errors="replace").strip("\n").split("\n") \
        if err.strip() else []
    if status == 0:
        if m.broken:
            return "exit 0 on a broken input"
        if lines:
            return "stderr on exit 0: " + lines[0][:200]
        if m.expect_skip and b"skipped checkpoints" not in out:
            return "resumed past a corrupted checkpoint without a word"
        return None
    if status not in (1, 2):
        return f"exit status {status}: " + (lines[0][:200] if lines else "")
    prefix = "hyfrac: error: " if status == 1 else "hyfrac: run failed: "
    if len(lines) != 1:
        return f"{len(lines)} lines on stderr: " + " | ".join(lines)[:300]
    if not lines[0].startswith(prefix):
        return f"exit {status} without '{prefix}': " + lines[0][:200]
    return None


def prepare(m, directory):
    os.makedirs(directory)
    for source, name in m.copies:
        target = os.path.join(directory, name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copy(source, target)
    if hasattr(m, "base"):
        shutil.copytree(m.base, os.path.join(directory, "out"))
        for part, data in m.checkpoint_files.items():
            path = os.path.join(directory, "out", part)
            if data is None:
                os.remove(path)
            else:
                with open(path, "wb") as f:
                    f.write(data)
    for name, data in m.files.items():
        with open(os.path.join(directory, name), "wb") as f:
            f.write(data)


def base_runs(hyfrac, source, work):
    """The runs the checkpoint mutants start from: each with two
    checkpoints, and the meshes the mesh mutants start from."""
    runs = {}
    for scene in (CHECKPOINT_SCENE, FOREIGN_SCENE):
        directory = os.path.join(work, "base-" + os.path.basename(scene))
        os.makedirs(directory)
        path = os.path.join(source, scene)
        for mesh, name in mesh_files(path, read_lines(path)):
            shutil.copy(mesh, os.path.join(directory, name))
        with open(os.path.join(directory, "scene.prm"), "w") as f:
            f.write(open(path).read() + LIMIT.format(steps=30)
                    + "subsection Checkpoints\n  set Interval = 1e-6\n"
                    "  set Resume computation = false\nend\n")
        status, out, err = run(hyfrac, directory, "scene.prm", 300)
        if status != 0:
            sys.exit(f"fuzz.py: the base run of {scene} failed: {err}")
        os.remove(os.path.join(directory, "out", ".hyfrac.lock"))
        runs[scene] = os.path.join(directory, "out")
    meshes = {}
    for fmt, name in (("msh22", "cube22.msh"), ("msh41", "cube41.msh")):
        target = os.path.join(work, name)
        subprocess.run(["gmsh", "-3", "-format", fmt, "-o", target,
                        os.path.join(source, "tests/cube.geo")],
                       stdout=subprocess.DEVNULL, check=True)
        meshes[name] = open(target).read()
    return runs, meshes


def main():
    global CHECKPOINT_SCENE_PATH
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--hyfrac", required=True)
    parser.add_argument("--source", default=".")
    parser.add_argument("--mutants", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--timeout", type=float, default=60)
    parser.add_argument("--keep")
    parser.add_argument("--mpirun", default="mpirun")
    parser.add_argument("--ranks", type=int, default=1)
    args = parser.parse_args()
    if args.ranks > 1:
        LAUNCH.extend([args.mpirun, "-np", str(args.ranks)])
    hyfrac = os.path.abspath(args.hyfrac)
    source = os.path.abspath(args.source)
    CHECKPOINT_SCENE_PATH = os.path.join(source, CHECKPOINT_SCENE)

    work = tempfile.mkdtemp(prefix="hyfrac-fuzz-")
    try:
        runs, meshes = base_runs(hyfrac, source, work)
        rng = random.Random(args.seed)
        mutants = []
        for _ in range(args.mutants):
            r = rng.random()
            if r < 0.6:
                scene = os.path.join(source, rng.choice(SCENES))
                mutants.append(mutate_scene(rng, scene))
            elif r < 0.85:
                mutants.append(mutate_mesh(rng, meshes))
            else:
                mutants.append(mutate_checkpoint(
                    rng, runs[CHECKPOINT_SCENE], runs[FOREIGN_SCENE]))

        def one(index):
            m = mutants[index]
            directory = os.path.join(work, f"mutant-{index:04d}")
            prepare(m, directory)
            status, out, err = run(hyfrac, directory, m.scene, args.timeout)
            verdict = judge(m, status, out, err)
            if verdict and args.keep:
                shutil.copytree(directory,
                                os.path.join(args.keep, f"mutant-{index:04d}"),
                                dirs_exist_ok=True)
            shutil.rmtree(directory, ignore_errors=True)
            return index, status, verdict

        kinds = collections.Counter()
        ends = collections.Counter()
        failures = []
        with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
            for index, status, verdict in pool.map(one, range(len(mutants))):
                m = mutants[index]
                kinds[m.kind] += 1
                ends[(m.kind, "exit %s" % status)] += 1
                if verdict:
                    failures.append((index, m, verdict))
                    print(f"FAILED mutant {index} ({m.kind}; {m.what}): "
                          f"{verdict}", flush=True)
        print(f"fuzz.py: {len(mutants)} mutants (seed {args.seed}), "
              f"{len(failures)} failed")
        for kind in sorted(kinds):
            how = ", ".join(f"{e}: {n}" for (k, e), n in sorted(ends.items())
                            if k == kind)
            print(f"  {kind}: {kinds[kind]} ({how})")
        return 1 if failures else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
