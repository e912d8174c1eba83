"""Other tools read what granmod writes and granmod reads what they write: extended XYZ through
ASE (python3-ase) in a sheared triclinic cell, and VTK through VTK's own reader (python3-vtk9).

The references are ASE's convention (atoms.cell's rows are the cell vectors), the physics of a
periodic packing (the same spheres in an equivalent sheared cell have the same stiffness), and
VTK's parsing of the files.
"""
import numpy as np
import pytest

import granmod

ase_io = pytest.importorskip("ase.io")
from ase import Atoms  # noqa: E402


@pytest.fixture(scope="module")
def sheared():
    """A packing whose cell is given by sheared vectors, b' = b + a: an equivalent lattice of the
    same periodic packing, so nothing physical changes."""
    packing = granmod.pack(n=80, mu_prep=0, seed=7)
    reference = granmod.linear_response(packing)
    lattice = packing.lattice.copy()
    lattice[:, 1] += lattice[:, 0]  # b + a: the same lattice of images, a triclinic cell
    tilted = packing.copy()
    tilted.lattice = lattice
    fractional = np.linalg.solve(lattice, packing.position.T).T
    tilted.position = (lattice @ (fractional - np.floor(fractional)).T).T  # the images inside the new cell
    return tilted, reference


def test_ase_reads_the_xyz_granmod_writes_in_a_sheared_cell(sheared, tmp_path):
    packing, _ = sheared
    path = tmp_path / "p.xyz"
    granmod.export_xyz(packing, path)
    atoms = ase_io.read(path)
    assert np.array_equal(atoms.cell.array, packing.lattice.T)  # ASE's rows are granmod's columns
    assert abs(atoms.cell.array[1, 0]) > 0.5 * atoms.cell.array[0, 0], "the cell is sheared"
    assert atoms.pbc.all()
    assert np.array_equal(atoms.positions, packing.position)
    assert np.array_equal(atoms.arrays["radius"], packing.radius)
    assert np.array_equal(atoms.arrays["id"], packing.id)
    assert atoms.info["friction"] == packing.friction
    # The contacts per particle: twice the contacts over the particles is Z.
    assert atoms.arrays["coordination"].sum() == 2 * len(packing.contacts()["first"])


def test_granmod_reads_back_its_own_xyz_to_the_bit_and_the_same_stiffness(sheared, tmp_path):
    packing, reference = sheared
    path = tmp_path / "p.xyz"
    granmod.export_xyz(packing, path)
    back = granmod.import_packing(path, friction=0.0)
    for name in ("position", "radius", "id", "lattice"):
        assert np.array_equal(getattr(back, name), getattr(packing, name)), name
    # The sheared description of the cell is the same packing: its stiffness is unchanged.
    assert granmod.linear_response(back)["bulk"] == pytest.approx(reference["bulk"], rel=1e-9)
    assert granmod.linear_response(back)["shear_iso"] == pytest.approx(reference["shear_iso"], rel=1e-9)


def test_granmod_reads_what_ase_writes(sheared, tmp_path):
    packing, reference = sheared
    # ASE writes positions with 8 decimals: in micrometres that is 1e-14 m, so write them so.
    atoms = Atoms(positions=packing.position * 1e6, cell=packing.lattice.T * 1e6, pbc=True)
    atoms.new_array("radius", packing.radius * 1e6)
    atoms.info["units"] = "micro"
    path = tmp_path / "ase.xyz"
    ase_io.write(path, atoms, format="extxyz")
    back = granmod.import_packing(path, friction=0.0)
    assert back.provenance["format"] == "extended XYZ" and back.provenance["units"] == "micro"
    assert np.allclose(back.lattice, packing.lattice, rtol=1e-12, atol=0)
    image = back.position - packing.position
    fractional = np.linalg.solve(packing.lattice, image.T).T
    assert np.allclose(fractional - np.round(fractional), 0, atol=1e-9)  # the same points, maybe another image
    assert np.allclose(back.radius, packing.radius, rtol=1e-9)
    assert granmod.linear_response(back)["bulk"] == pytest.approx(reference["bulk"], rel=1e-4)
    # Without the unit key, --units (units=) says it.
    del atoms.info["units"]
    ase_io.write(path, atoms, format="extxyz")
    assert np.allclose(granmod.import_packing(path, friction=0.0, units="micro").radius, packing.radius, rtol=1e-9)


def test_vtk_reads_what_export_vtk_writes_in_both_encodings(sheared, tmp_path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    packing, _ = sheared
    path = tmp_path / "p.json"
    packing.write(path)
    import os
    import subprocess

    cli = os.environ.get("GRANMOD", "granmod")
    contacts = packing.contacts()
    for encoding in ("ascii", "binary"):
        folder = tmp_path / encoding
        subprocess.run([cli, "export-vtk", str(path), "--out", str(folder), "--encoding", encoding], check=True,
                       capture_output=True)
        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(folder / "p_particles.vtp"))
        reader.Update()
        data = reader.GetOutput()
        assert data.GetNumberOfPoints() == len(packing)
        assert np.array_equal(vtk_to_numpy(data.GetPointData().GetArray("radius")), packing.radius)
        assert np.array_equal(vtk_to_numpy(data.GetPointData().GetArray("id")), packing.id.astype(np.int64))
        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(folder / "p_contacts.vtp"))
        reader.Update()
        lines = reader.GetOutput()
        assert lines.GetNumberOfCells() == len(contacts["first"])
        assert np.allclose(np.sort(vtk_to_numpy(lines.GetCellData().GetArray("normal_force"))),
                           np.sort(contacts["normal_force"]), rtol=1e-12, atol=0)
        # Each line is a branch vector: its length the centres' distance.
        ends = vtk_to_numpy(lines.GetPoints().GetData()).reshape(-1, 2, 3)
        assert np.allclose(np.sort(np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1)),
                           np.sort(np.linalg.norm(contacts["branch"], axis=1)), rtol=1e-12, atol=0)
