"""A short user script calling every public function of granmod, typed as a user would type it.

mypy --strict checks it against the package's stubs (ctest python/mypy) and pytest runs it
(python/tests/test_stubs.py), so the stubs can neither drift from the module nor hide an error.
"""
from __future__ import annotations

import pickle
import sys
import tempfile
from pathlib import Path

import numpy as np
import numpy.typing as npt

import granmod


def main(folder: Path) -> dict[str, float]:
    theory: granmod.Result = granmod.predict(np.linspace(4.0, 6.0, 3), 0.64, 1e5, material="steel")
    bulk_theory: npt.NDArray[np.float64] = np.asarray(theory["bulk_fluctuation_Pa"], dtype=float)
    two_sizes = granmod.predict(6.0, sizes="two", size_ratio=2.0, large_fraction=0.5)
    assert float(two_sizes["size_factor"]) > 1
    fit = granmod.fit_forces(np.random.default_rng(1).exponential(size=400), bootstrap=10, seed=2)
    made: granmod.Packing = granmod.pack(str(folder / "p.json"), n=60, mu_prep=0.3, seed=1)
    packing = granmod.read_packing(folder / "p.json")
    granmod.write_packing(packing, folder / "copy.json")
    packing.write(folder / "again.json")
    granmod.export_xyz(packing, folder / "p.xyz")
    imported = granmod.import_packing(folder / "p.xyz", friction=0.3)
    files: list[str] = granmod.export_vtk(packing, folder / "vtk", encoding="binary")
    files += granmod.export_lammps(packing, folder / "lammps", steps=10)
    relaxed: granmod.Packing = granmod.relax(imported, tolerance=1e-4)
    linear = granmod.linear_response(packing, threads=1)
    probed = granmod.probe(packing, mode="shear", tolerance=1e-5)
    rungs = granmod.ladder(packing, progress=lambda report: None).to_frame()
    readings = granmod.modes(packing, count=2, law="frictionless")
    copy: granmod.Packing = pickle.loads(pickle.dumps(made))
    stiffness: npt.NDArray[np.float64] = linear["stiffness_voigt"]
    return {
        "theory_bulk": float(bulk_theory[0]),
        "stiffness_factor": float(fit["stiffness_factor"]["sample"]),
        "bulk": float(linear["bulk"]),
        "c11": float(stiffness[0, 0]),
        "shear_probe": float(probed["modulus"]),
        "rungs": float(len(rungs)),
        "readings": float(len(readings["readings"])),
        "spheres": float(len(copy) + len(imported)),
        "vtk_files": float(len(files)),
        "relaxed_steps": float(relaxed.provenance["relaxation"]["steps"]),
        "volume": packing.volume,
    }


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as folder:
        print(main(Path(sys.argv[1] if len(sys.argv) > 1 else folder)))
