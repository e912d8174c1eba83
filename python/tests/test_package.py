"""The package layer: pickling, numpy matrices, to_frame(), Python warnings, ASE's cell, Ctrl-C.

The expected values come from the documents themselves (the same numbers in another shape), from
numpy and pickle, and from ASE's convention (atoms.cell's rows are the cell vectors).
"""
import multiprocessing
import pickle
import warnings

import numpy as np
import pytest

import granmod


@pytest.fixture(scope="module")
def packing():
    return granmod.pack(n=80, mu_prep=0.3, seed=5)


def bulk_of(p):
    return granmod.linear_response(p)["bulk"]


def test_a_packing_pickles_to_the_same_numbers_and_springs(packing):
    copy = pickle.loads(pickle.dumps(packing))
    for name in ("position", "velocity", "angular_velocity", "radius", "id", "lattice"):
        assert np.array_equal(getattr(copy, name), getattr(packing, name)), name
    for key, value in packing.springs.items():
        assert np.array_equal(copy.springs[key], value), key
    assert copy.friction == packing.friction and copy.material == packing.material
    assert copy.provenance == packing.provenance
    # Through a process pool, as joblib and multiprocessing send it.
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        assert pool.map(bulk_of, [packing]) == [bulk_of(packing)]


def test_predict_to_frame_has_a_row_per_point_in_numpy_s_order():
    z, phi = np.array([[4.5], [6.0]]), np.array([0.6, 0.62, 0.64])
    result = granmod.predict(z, phi)
    frame = result.to_frame()
    assert len(frame) == 6
    assert frame["Z"].tolist() == np.broadcast_to(z, (2, 3)).ravel().tolist()
    assert frame["phi"].tolist() == np.broadcast_to(phi, (2, 3)).ravel().tolist()
    assert frame["bulk_fluctuation_Pa"].tolist() == result["bulk_fluctuation_Pa"].ravel().tolist()


def test_ladder_and_modes_frames_have_a_row_per_rung_and_reading(packing):
    ladder = granmod.ladder(packing)
    frame = ladder.to_frame()
    assert frame["model"].tolist() == [rung["model"] for rung in ladder["ladder"]]
    assert frame["bulk"].tolist() == [rung["bulk"] for rung in ladder["ladder"]]
    modes = granmod.modes(packing, count=2).to_frame()
    assert modes["law"].tolist() == ["frictionless", "no-slip"]
    assert modes["whole.particles"].tolist() == [80, 80]


def test_the_ladder_with_modes_carries_the_kinematic_counts_of_modes(packing):
    got = granmod.ladder(packing, modes=True)
    assert "kinematics" not in granmod.ladder(packing)
    k = got["kinematics"]
    # The same counts as granmod.modes's no-slip reading of the same packing, and the 20 lowest modes.
    frictionless, no_slip = granmod.modes(packing, count=20)["readings"]
    backbone = no_slip["backbone"]
    assert k["backbone_particles"] == backbone["particles"] and k["mechanisms"] == backbone["mechanisms"]
    assert k["mechanisms_per_particle"] == backbone["mechanisms"] / backbone["particles"]
    assert k["self_stresses_per_particle"] == backbone["self_stresses"] / backbone["particles"]
    assert k["rollers"] == no_slip["mechanisms_by_class"]["rollers"]
    assert k["isostatic_z"] == no_slip["isostatic_z"]
    assert k["negative_modes_of_20"] == no_slip["modes"]["negative"]
    # omega* is the density of states' with the tangential turning.
    turned = granmod.modes(packing, count=0, density_of_states=True, tangential_turning=True)["readings"][1]
    peak = turned["density_of_states"]["omega_star_rad_per_s"]
    assert k["omega_star_rad_per_s"] is None if peak is None else k["omega_star_rad_per_s"] == pytest.approx(peak, rel=1e-9)
    # This packing's frictionless reading has no backbone (every sphere a rattler at Z < 6 + 1).
    assert frictionless["backbone"]["particles"] == 0 and k["frictionless_backbone_mechanisms"] is None


def test_matrices_come_back_as_numpy_arrays(packing):
    linear = granmod.linear_response(packing)
    tensor = granmod.probe(packing, mode="tensor")
    for result in (linear, tensor):
        c = result["stiffness_voigt"]
        assert isinstance(c, np.ndarray) and c.shape == (6, 6) and c.dtype == np.float64
    c = linear["stiffness_voigt"]
    assert np.allclose(c, c.T, rtol=0, atol=1e-6 * abs(c).max())  # symmetric to the solve's tolerance
    stress = granmod.probe(packing, mode="shear")["stress"]["R"]
    assert stress.shape == (3, 3) and np.trace(stress) / 3 == pytest.approx(1e5, rel=2e-3)


def test_a_result_s_warnings_are_python_warnings():
    with pytest.warns(granmod.GranmodWarning, match="Z = 3 is outside"):
        result = granmod.predict(np.array([3.0, 3.0, 6.0]), extrapolate=True)
    assert result["warnings"][0], "the document keeps them too"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        granmod.predict(6.0)  # no warning for a point inside every range


def test_ase_s_cell_is_taken_by_rows():
    ase_cell = pytest.importorskip("ase.cell")
    rows = np.array([[1e-3, 0, 0], [4e-4, 1e-3, 0], [0, 0, 1e-3]])  # a sheared cell, ASE's rows
    p = granmod.Packing(np.full((1, 3), 5e-4), [1e-4], ase_cell.Cell(rows))
    assert np.array_equal(p.lattice, rows.T)
    assert np.array_equal(granmod.Packing(np.full((1, 3), 5e-4), [1e-4], rows.T).lattice, rows.T)


def test_ctrl_c_stops_pack_and_writes_nothing(tmp_path):
    out = tmp_path / "p.json"

    def interrupt(report):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        granmod.pack(str(out), n=200, mu_prep=0.3, progress=interrupt)
    assert not out.exists()


def test_relax_brings_a_disturbed_packing_back_to_balance(packing):
    disturbed = packing.copy()
    # A hundredth of a typical overlap (about 3e-8 m at 100 kPa): every contact still touches.
    disturbed.position += np.random.default_rng(3).normal(scale=3e-10, size=disturbed.position.shape)
    relaxed = granmod.relax(disturbed, tolerance=1e-5)
    report = relaxed.provenance
    assert report["command"] == "relax" and report["relaxation"]["converged"]
    assert report["as_read"]["unbalanced_force_ratio"] > 1e-5, "the disturbance put it out of balance"
    assert report["relaxed"]["unbalanced_force_ratio"] <= 1e-5
    # Back near the state it was disturbed from: the same stiffness to the disturbance's order.
    assert granmod.linear_response(relaxed)["bulk"] == pytest.approx(granmod.linear_response(packing)["bulk"], rel=0.02)
    assert report["before"] == packing.provenance


def test_relax_under_a_pressure_reaches_it():
    frictionless = granmod.pack(n=80, mu_prep=0, seed=2)
    squeezed = granmod.relax(frictionless, p0=2e5, tolerance=1e-5)
    assert squeezed.provenance["relaxed"]["pressure"] == pytest.approx(2e5, rel=2e-3)
    assert squeezed.volume < frictionless.volume
    with pytest.raises(ValueError, match="p0: must be in"):
        granmod.relax(frictionless, p0=-1.0)
    with pytest.raises(ValueError, match="tolerance"):
        granmod.relax(frictionless, tolerance=2.0)


def test_export_vtk_writes_the_four_files(packing, tmp_path):
    files = granmod.export_vtk(packing, tmp_path / "vtk", name="p", encoding="binary")
    assert files == ["p_particles.vtp", "p_contacts.vtp", "p_cell.vtp", "p.pvd"]
    assert all((tmp_path / "vtk" / f).exists() for f in files)
    assert 'format="binary"' in (tmp_path / "vtk" / "p_contacts.vtp").read_text()
    with pytest.raises(ValueError, match="encoding"):
        granmod.export_vtk(packing, tmp_path / "other", encoding="raw")


def test_ctrl_c_stops_the_ladder_between_rungs(packing):
    import os
    import signal

    reports = []

    def report(r):
        reports.append(r["rung"])
        if len(reports) == 2:
            os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C in a notebook

    with pytest.raises(KeyboardInterrupt):
        granmod.ladder(packing, progress=report)
    assert len(reports) == 2, "stopped at the next check, not after the remaining rungs"


def test_ctrl_c_stops_a_probe_in_its_relaxation():
    import os
    import signal
    import threading
    import time

    big = granmod.pack(n=1000, mu_prep=0.3, seed=1)
    start = time.perf_counter()
    granmod.probe(big, mode="shear", tolerance=1e-7)
    whole = time.perf_counter() - start
    if whole < 0.4:
        pytest.skip(f"the probe takes {whole:.2f} s here, too short to interrupt in its course")
    timer = threading.Timer(0.05, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        granmod.probe(big, mode="shear", tolerance=1e-7)
    assert time.perf_counter() - start < 0.6 * whole, "stopped in the relaxation, not after it"


def test_export_lammps_writes_what_the_cli_writes(packing, tmp_path):
    import os
    import subprocess

    path = tmp_path / "p.json"
    packing.write(path)
    files = granmod.export_lammps(granmod.read_packing(path), tmp_path / "py", dt=1e-8, steps=5)
    subprocess.run([os.environ.get("GRANMOD", "granmod"), "export-lammps", str(path), "--out", str(tmp_path / "cli"),
                    "--dt", "1e-8", "--steps", "5"], check=True, capture_output=True)
    assert files == ["packing.data", "packing.dump", "in.granmod"]
    for name in files:
        assert (tmp_path / "py" / name).read_text() == (tmp_path / "cli" / name).read_text(), name
    back = granmod.import_packing(tmp_path / "py" / "packing.dump", friction=packing.friction)
    assert back.provenance["format"] == "LAMMPS dump" and np.array_equal(np.sort(back.radius), np.sort(packing.radius))
