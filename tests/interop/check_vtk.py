"""Reads granmod export-vtk's files back with an XML parser (and with VTK's own reader where
Debian's python3-vtk9 is installed) and checks them against the packing file they came from:
counts, ids, radii, every contact's normal force, each particle's net force and coordination.

usage: check_vtk.py PACKING.json FOLDER NAME"""
import json
import math
import sys
import xml.etree.ElementTree as ET

packing_path, folder, name = sys.argv[1:4]
packing = json.load(open(packing_path))
particles, contacts = packing["particles"], packing["contacts"]
n, m = len(particles["id"]), len(contacts["first"])
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)


def arrays(path, data):
    piece = ET.parse(path).getroot().find("PolyData/Piece")
    found = {}
    for array in piece.find(data) if piece.find(data) is not None else []:
        values = [float(v) for v in array.text.split()]
        k = int(array.get("NumberOfComponents", "1"))
        found[array.get("Name")] = [values[i:i + k] for i in range(0, len(values), k)] if k > 1 else values
    return piece, found


piece, point_data = arrays(f"{folder}/{name}_particles.vtp", "PointData")
check(int(piece.get("NumberOfPoints")) == n, "particles: NumberOfPoints")
check(int(piece.get("NumberOfVerts")) == n, "particles: NumberOfVerts")
for field in ["id", "radius", "velocity", "angular_velocity", "force", "coordination", "rattler"]:
    check(field in point_data and len(point_data[field]) == n, f"particles: field {field}")
check([int(v) for v in point_data["id"]] == particles["id"], "particles: ids in the file's order")
check(point_data["radius"] == particles["radius"], "particles: radii exact")

# Net force and coordination from the packing file's contacts (force: on `second` by `first`).
force = [[0.0, 0.0, 0.0] for _ in range(n)]
carrying = [0] * n
for k in range(m):
    i, j = contacts["first"][k], contacts["second"][k]
    f = [contacts["force_x"][k], contacts["force_y"][k], contacts["force_z"][k]]
    for d in range(3):
        force[j][d] += f[d]
        force[i][d] -= f[d]
    if contacts["normal_force"][k] > 0:
        carrying[i] += 1
        carrying[j] += 1
scale = sum(contacts["normal_force"]) / m
worst = max(math.dist(a, b) for a, b in zip(force, point_data["force"]))
check(worst < 1e-10 * scale, f"particles: net force differs by {worst / scale} of the mean contact force")
check([int(c) for c in point_data["coordination"]] == carrying, "particles: coordination")
rattlers = sum(point_data["rattler"])
check(0 <= rattlers < n, "particles: rattler flags")

piece, cell_data = arrays(f"{folder}/{name}_contacts.vtp", "CellData")
check(int(piece.get("NumberOfLines")) == m and int(piece.get("NumberOfPoints")) == 2 * m, "contacts: counts")
# The packing measured again from the file's positions: the same to round-off.
check(max(abs(a - b) for a, b in zip(cell_data["normal_force"], contacts["normal_force"])) < 1e-10 * scale,
      "contacts: normal forces")
radius = max(particles["radius"])
check(max(abs(a - b) for a, b in zip(cell_data["overlap"], contacts["overlap"])) < 1e-14 * radius, "contacts: overlaps")
ids = particles["id"]
check([int(v) for v in cell_data["first_id"]] == [ids[i] for i in contacts["first"]], "contacts: first ids")
points = [float(v) for v in piece.find("Points/DataArray").text.split()]
lengths = [math.dist(points[6 * k:6 * k + 3], points[6 * k + 3:6 * k + 6]) for k in range(m)]
branch = [math.hypot(contacts["branch_x"][k], contacts["branch_y"][k], contacts["branch_z"][k]) for k in range(m)]
check(max(abs(a - b) for a, b in zip(lengths, branch)) < 1e-12 * max(branch), "contacts: lines are the branch vectors")

piece, _ = arrays(f"{folder}/{name}_cell.vtp", "CellData")
check(int(piece.get("NumberOfPoints")) == 8 and int(piece.get("NumberOfLines")) == 12, "cell: a box of 12 edges")

collection = ET.parse(f"{folder}/{name}.pvd").getroot().findall("Collection/DataSet")
check(sorted(d.get("file") for d in collection) == sorted(f"{name}_{p}.vtp" for p in ["cell", "contacts", "particles"]),
      "pvd: lists the three files")

try:
    import vtk  # Debian's python3-vtk9, where installed
except ImportError:
    print("check_vtk: python3-vtk9 not installed, VTK's own reader skipped")
else:
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(f"{folder}/{name}_contacts.vtp")
    reader.Update()
    data = reader.GetOutput()
    check(data.GetNumberOfLines() == m, "vtk reader: contact lines")
    check(data.GetCellData().GetArray("normal_force").GetNumberOfTuples() == m, "vtk reader: normal_force")
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(f"{folder}/{name}_particles.vtp")
    reader.Update()
    check(reader.GetOutput().GetNumberOfPoints() == n, "vtk reader: particles")

for f in failures:
    print("FAIL:", f)
print(f"check_vtk: {n} particles, {m} contacts, {len(failures)} failed")
sys.exit(1 if failures else 0)
