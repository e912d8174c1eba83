"""The Python module's scenes (issue 43): materials, unequal spheres in the closed form, and
scene files, against the CLI and sums written out here.

Run by ctest (python/pytest) with PYTHONPATH at the built module and GRANMOD at the CLI.
"""
import json
import os
import subprocess

import numpy as np
import pytest

import granmod

GRANMOD = os.environ.get("GRANMOD", "granmod")


def cli(*args):
    return json.loads(subprocess.run([GRANMOD, *args], check=True, capture_output=True, text=True).stdout)


def test_predict_of_unequal_spheres_equals_the_cli(tmp_path):
    lognormal = granmod.predict(6.0, 0.62, 2e5, sizes="lognormal", size_width=0.3, size_truncation=2.5)
    cli_out = cli("predict", "--z", "6", "--phi", "0.62", "--p0", "2e5", "--sizes", "lognormal", "--size-width", "0.3",
                  "--size-truncation", "2.5", "--format", "json")
    assert float(lognormal["size_factor"]) == cli_out["size_factor"] > 1
    assert float(lognormal["bulk_fluctuation_Pa"]) == cli_out["fluctuation"]["bulk"]
    radii = [1e-4, 1.5e-4, 1e-4]
    (tmp_path / "r.txt").write_text("\n".join(map(str, radii)) + "\n")
    listed = granmod.predict(6.0, sizes="file", radii=radii)
    assert float(listed["size_factor"]) == cli("predict", "--z", "6", "--sizes", "file", "--radii",
                                               str(tmp_path / "r.txt"), "--format", "json")["size_factor"]
    with pytest.raises(ValueError, match="size_ratio: only with sizes two"):
        granmod.predict(6.0, size_ratio=2.0)


def test_predict_takes_a_material_by_name():
    named = granmod.predict(np.array([4.5, 6.0]), material="steel")
    numbers = granmod.predict(np.array([4.5, 6.0]), shear_modulus=210e9 / 2.6, poisson=0.3)
    for key, value in named.items():
        if key != "warnings":
            assert np.array_equal(value, numbers[key]), key
    # A constant given beside the name overrides the preset's.
    assert np.array_equal(granmod.predict(6.0, material="steel", poisson=0.2)["K_N_N_per_m"],
                          granmod.predict(6.0, shear_modulus=210e9 / 2.6, poisson=0.2)["K_N_N_per_m"])
    with pytest.raises(ValueError, match="material: must be one of glass, steel, quartz"):
        granmod.predict(6.0, material="wood")


def test_a_scene_file_gives_pack_and_predict_their_keywords(tmp_path):
    (tmp_path / "radii.txt").write_text("# two sizes\n1e-4\n1e-4\n1.4e-4 one\n" + "1.4e-4\n" * 37)
    scene = tmp_path / "study.toml"
    scene.write_text('[material]\npreset = "steel"\n\n[sizes]\nkind = "file"\nradii = "radii.txt"\n\n'
                     '[preparation]\np0 = 2e5\nmu_prep = 0.3\nseed = 4\n\n[probe]\nlaw = "no-slip"\n\n'
                     '[sweep]\nseeds = [1, 2]\njobs = 2\n')
    radii = [1e-4, 1e-4] + [1.4e-4] * 38
    from_file = granmod.pack(scene=scene, seed=5)  # the keyword wins over the file
    by_keywords = granmod.pack(material="steel", sizes="file", radii=radii, p0=2e5, mu_prep=0.3, seed=5)
    assert np.array_equal(from_file.position, by_keywords.position) and len(from_file.radius) == 40
    assert from_file.provenance["result"]["seed"] == 5
    steel = granmod.predict(6.0, p0=2e5, material="steel", sizes="file", radii=radii)
    assert float(granmod.predict(6.0, scene=scene)["size_factor"]) == float(steel["size_factor"])
    scene.write_text('[preparation]\nn = 40\n# a comment\nmu_prep = 0.3\nsize_ration = 2\n')
    with pytest.raises(ValueError, match=r"study.toml:5: key 'preparation.size_ration' is no keyword"):
        granmod.pack(scene=scene)
    scene.write_text('[preparation]\nmu_prep = [0, 0.3]\n')
    with pytest.raises(ValueError, match=r"study.toml:2: .*lists are for granmod sweep"):
        granmod.pack(scene=scene)
    scene.write_text('[preparation\nmu_prep = 0.3\n')
    with pytest.raises(ValueError, match="study.toml"):
        granmod.pack(scene=scene)
