"""granmod.import_packing on files LAMMPS itself wrote (tests/interop/data, make_fixture.lmp):
the packing read from a dump and its contact dump has LAMMPS's virial stress, and the data
file, the dump and the scaled dump are one packing."""
import os

import numpy as np
import pytest

import granmod

DATA = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "interop", "data")


def fixture(name):
    return os.path.join(DATA, name)


def lammps_virial():
    """LAMMPS's compute pressure NULL virial: p, then xx yy zz xy xz yz (Pa)."""
    row = open(fixture("lammps_thermo.txt")).read().split("\n")[1].split()
    return [float(v) for v in row[2:9]]


def test_dump_with_contacts_gives_lammps_stress():
    p = granmod.import_packing(fixture("lammps_atoms.dump"), friction=0.3, contacts=fixture("lammps_contacts.dump"))
    summary = p.provenance["contacts"]
    assert summary["springs"] == summary["touching"] == summary["entries"] == 835
    assert summary["largest_normal_force_difference"] < 1e-10
    c = p.contacts()
    assert len(c["first"]) == 835
    # sigma = (1/V) sum f (x) l; LAMMPS's xy is sum l_x f_y.
    stress = np.einsum("ka,kb->ab", c["force"], c["branch"]) / p.volume
    virial = lammps_virial()
    pressure = virial[0]
    assert np.trace(stress) / 3 == pytest.approx(pressure, rel=1e-10)
    for k, (a, b) in enumerate([(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]):
        assert abs(stress[b, a] - virial[1 + k]) < 1e-10 * pressure


def test_data_file_dump_and_scaled_dump_are_one_packing():
    data = granmod.import_packing(fixture("lammps_packing.data"), friction=0.3)
    dump = granmod.import_packing(fixture("lammps_atoms.dump"), friction=0.3)
    scaled = granmod.import_packing(fixture("lammps_scaled.dump"), friction=0.3, format="lammps-dump")
    edge = dump.volume ** (1 / 3)
    order = np.argsort(dump.id)
    for other in (data, scaled):
        assert np.allclose(other.lattice, dump.lattice, rtol=0, atol=1e-15 * edge)
        mine = np.argsort(other.id)
        delta = other.position[mine] - dump.position[order]
        # minimum image in the shared cell
        fractional = delta @ np.linalg.inv(dump.lattice).T
        delta = (fractional - np.round(fractional)) @ dump.lattice.T
        assert np.abs(delta).max() < 1e-13 * edge
        assert np.array_equal(other.radius[mine], dump.radius[order])
    assert data.material["density"] == 2500.0


def test_bad_input_names_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.data"
    bad.write_text("LAMMPS data file\n\n1 atoms\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # atomic\n\n1 1 0 0 0\n")
    with pytest.raises(ValueError, match=r"bad.data:9: Atoms: atom style 'atomic'"):
        granmod.import_packing(bad, friction=0)
    table = tmp_path / "spheres.txt"
    table.write_text("0.1 0.1 0.1 0.1\n")
    with pytest.raises(ValueError, match="cell: a table needs the periodic cell"):
        granmod.import_packing(table, friction=0)
    p = granmod.import_packing(table, friction=0, cell=[1, 1, 1])
    assert p.radius[0] == 0.1


def test_a_dump_without_radii_takes_the_diameter_given(tmp_path):
    lines, atoms = [], False
    for line in open(fixture("lammps_scaled.dump")):
        if line.startswith("ITEM: ATOMS"):
            lines.append("ITEM: ATOMS id type xs ys zs\n")
            atoms = True
        elif line.startswith("ITEM:"):
            atoms = False
            lines.append(line)
        else:
            lines.append(" ".join(line.split()[:5]) + "\n" if atoms else line)
    path = tmp_path / "atom.dump"
    path.write_text("".join(lines))
    with pytest.raises(ValueError, match="diameter"):
        granmod.import_packing(path, friction=0.3)
    packing = granmod.import_packing(path, friction=0.3, diameter=2e-4)
    reference = granmod.import_packing(fixture("lammps_scaled.dump"), friction=0.3)
    assert (packing.radius == 1e-4).all() and (packing.position == reference.position).all()
