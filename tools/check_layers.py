#!/usr/bin/env python3
"""Fails when a folder of src/ or bindings/ includes a folder above it.

The layers, bottom first, as CMakeLists.txt builds them (one target a folder):
model < control < params < physics < sim < viz < scripting (bindings/) < app.
physics sits beside control: neither includes the other. A quoted include names its
folder ("control/Cpg.h"); a bare name ("LuaSandbox.h") is a file of bindings/.

The scripting layer has one door into a run, sim/ScenarioPort.h: bindings/ must not
include the run's internals (NARROW_DOOR) and walk Simulation -> Controller ->
DecisionLayer.
"""
import pathlib
import re
import sys

ORDER = ["model", "control", "params", "physics", "sim", "viz", "bindings", "app"]
# Pairs that are not ordered although one comes before the other in ORDER.
UNRELATED = {("physics", "control"), ("physics", "params")}
# What bindings/ reaches only through sim/ScenarioPort.h.
NARROW_DOOR = {"sim/Simulation.h", "sim/Runner.h", "control/Controller.h", "control/DecisionLayer.h",
               "control/Cpg.h", "control/StepPlanner.h", "control/HeadingControl.h"}

# The tree to check: the repository, or a folder given as the first argument (the tests).
root = pathlib.Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent
include = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
bad = []
for path in sorted(list((root / "src").rglob("*.[ch]*")) + list((root / "bindings").glob("*.[ch]*"))):
    rel = path.relative_to(root)
    folder = "bindings" if rel.parts[0] == "bindings" else rel.parts[1]
    if folder not in ORDER:
        bad.append(f"{rel}: folder '{folder}' is not a layer (tools/check_layers.py ORDER)")
        continue
    for m in include.finditer(path.read_text()):
        inc = m.group(1)
        target = inc.split("/")[0] if "/" in inc else "bindings"
        if folder == "bindings" and inc in NARROW_DOOR:
            bad.append(f"{rel}: includes \"{inc}\": the scripting layer reaches a run through sim/ScenarioPort.h only")
            continue
        if target == folder:
            continue
        if target not in ORDER:
            bad.append(f"{rel}: includes \"{inc}\" from unknown folder '{target}'")
        elif ORDER.index(target) > ORDER.index(folder) or (folder, target) in UNRELATED:
            bad.append(f"{rel}: {folder} includes \"{inc}\" ({target} is not below {folder})")
if bad:
    print("\n".join(bad))
    print(f"{len(bad)} include(s) against the layer order {' < '.join(ORDER)}")
    sys.exit(1)
print(f"layers ok: {' < '.join(ORDER)}")
