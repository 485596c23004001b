#!/usr/bin/env bash
# Reads sand's VTK frames back with an independent reader (the Python package meshio): every
# frame listed in frames.pvd opens, with one point per disc and the radius, velocity, spin,
# material and layer values. Installs meshio with pip if it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -c "import meshio" 2>/dev/null || python3 -m pip install --quiet meshio
cargo build --release --quiet
out=$(mktemp -d)
target/release/sand run assets/scenes/settling_box.json --steps 200 --every 50 --format vtk \
    --contacts --out "$out" --quiet > /dev/null
python3 - "$out" <<'PY'
import sys, pathlib, xml.etree.ElementTree as ET
import meshio
out = pathlib.Path(sys.argv[1])
sets = ET.parse(out / "frames.pvd").getroot().find("Collection").findall("DataSet")
discs = [d for d in sets if d.get("file").startswith("discs_")]
assert len(discs) == 5, f"5 frames expected (0, 50, ..., 200 steps), the pvd lists {len(discs)}"
times = [float(d.get("timestep")) for d in discs]
assert times == sorted(times) and times[0] == 0.0, times
for d in sets:
    m = meshio.read(out / d.get("file"))
    if d.get("file").startswith("discs_"):
        assert m.points.shape == (600, 3), m.points.shape
        for name, comps in [("radius", 1), ("velocity", 3), ("spin", 1), ("material", 1), ("layer", 1)]:
            a = m.point_data[name]
            assert a.shape[0] == 600 and (a.ndim == 1 or a.shape[1] == comps), (name, a.shape)
        assert (m.point_data["radius"] > 0.002).all()
    elif d.get("file").startswith("walls_"):
        assert sum(len(c.data) for c in m.cells) == 3, "the box is three segments"
    else:
        assert "normal_force" in m.cell_data
print(f"meshio read {len(sets)} files of {len(discs)} frames: points, radius, velocity, spin, material, layer")
PY
