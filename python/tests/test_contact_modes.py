"""data/paper/contact_modes.py (the paper's hypothesis at the contacts) on a small packing: its
amplitudes against a rigid motion, and its row's ranges.
"""
import importlib.util
import os
import subprocess
from pathlib import Path

import numpy as np

import granmod

GRANMOD = os.environ.get("GRANMOD", "granmod")
SCRIPT = Path(__file__).resolve().parents[2] / "data" / "paper" / "contact_modes.py"


def load_script():
    spec = importlib.util.spec_from_file_location("contact_modes", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_rigid_translation_moves_no_contact_and_a_row_is_in_range(tmp_path):
    path = tmp_path / "p.json"
    subprocess.run([GRANMOD, "pack", "--n", "150", "--p0", "1e5", "--mu-prep", "0.3", "--seed", "3", "--out",
                    str(path)], check=True, capture_output=True)
    script = load_script()
    packing = granmod.read_packing(path)
    reading = granmod.modes(packing, law="no-slip", count=5, tangential_turning=True)["readings"][0]
    # The same particles all translated alike, no rotation: no contact point moves relative to its partner.
    rigid = {"modes": dict(reading["modes"])}
    rigid["modes"]["shapes_u"] = np.ones_like(reading["modes"]["shapes_u"])
    rigid["modes"]["shapes_theta"] = np.zeros_like(reading["modes"]["shapes_theta"])
    assert max(script.contact_amplitudes(packing, rigid).values()) < 1e-20
    moved = script.contact_amplitudes(packing, reading)
    assert len(moved) > 0 and all(a >= 0 for a in moved.values()) and max(moved.values()) > 0
    row = script.analyse(str(path), 10, 1)
    assert 0 < row["contacts"] <= len(moved) and -1 <= row["spearman_rho"] <= 1
    assert row["zeta_top_tenth"] > 0 and row["zeta_rest"] > 0 and row["modes"] == 10
