"""The Python module against SPEC 6, numpy's broadcasting, independent sums and the CLI.

Run by ctest (python/pytest) with PYTHONPATH at the built module and GRANMOD at the CLI.
"""
import json
import math
import os
import subprocess

import numpy as np
import pytest

import granmod

GRANMOD = os.environ.get("GRANMOD", "granmod")


def cli(*args):
    return json.loads(subprocess.run([GRANMOD, *args], check=True, capture_output=True, text=True).stdout)


# SPEC 6: glass, phi 0.64, exponential forces: Z, p0, K_N, K_T (N/m), bulk, shear (MPa).
SPEC6 = [(6, 1e6, 2.0943e5, 1.8616e5, 371.7, 444.4),
         (4, 5e4, 8.8322e4, 7.8508e4, 85.5, 68.7),
         (6, 1e7, 4.5121e5, 4.0108e5, 800.8, 957.4)]


def test_predict_reproduces_spec6_in_one_vectorised_call():
    z, p0 = np.array([r[0] for r in SPEC6], float), np.array([r[1] for r in SPEC6])
    out = granmod.predict(z, 0.64, p0)
    for k, (_, _, kn, kt, bulk, shear) in enumerate(SPEC6):
        assert out["K_N_N_per_m"][k] == pytest.approx(kn, rel=5e-5)
        assert out["K_T_N_per_m"][k] == pytest.approx(kt, rel=5e-5)
        assert out["bulk_fluctuation_Pa"][k] / 1e6 == pytest.approx(bulk, rel=1e-3)
        assert out["shear_fluctuation_Pa"][k] / 1e6 == pytest.approx(shear, rel=1e-3)
    # SPEC 3: p0 = Z phi Pbar / (pi d^2).
    assert np.allclose(z * 0.64 * out["P_mean_N"] / (math.pi * 2e-4**2), p0, rtol=1e-14)


def test_predict_broadcasts_like_numpy_and_keeps_the_csv_names():
    z = np.linspace(4.5, 7, 6)
    out = granmod.predict(z[:, None], 0.64, np.array([1e5, 1e6, 1e7])[None, :])
    assert out["bulk_fluctuation_Pa"].shape == (6, 3)
    assert np.array_equal(out["Z"], np.broadcast_to(z[:, None], (6, 3)))
    header = subprocess.run([GRANMOD, "predict", "--z", "5", "--format", "csv"], check=True, capture_output=True,
                            text=True).stdout.splitlines()[0].split(",")
    assert sorted(header) == sorted(out)
    # Same numbers as the CLI, to its printed precision (shortest round trip).
    row = dict(zip(header, subprocess.run([GRANMOD, "predict", "--z", "5", "--p0", "2e5", "--format", "csv"],
                                          check=True, capture_output=True, text=True).stdout.splitlines()[1].split(",")))
    one = granmod.predict(5.0, p0=2e5)
    for name in header:
        if name != "warnings":
            assert float(row[name]) == float(one[name]), name
    # Scalars in, 0-d arrays out; the bulk modulus grows as p0^(1/3) (Hertz).
    a, b = granmod.predict(6.0, p0=1e5), granmod.predict(6.0, p0=8e5)
    assert b["bulk_fluctuation_Pa"] / a["bulk_fluctuation_Pa"] == pytest.approx(2.0, rel=1e-12)


def test_fit_forces_on_a_seeded_exponential_sample():
    forces = np.random.default_rng(7).exponential(scale=3.0, size=4000)
    fit = granmod.fit_forces(forces, bootstrap=20, seed=3)
    assert fit["n"] == 4000
    assert fit["mean"] == pytest.approx(forces.mean(), rel=1e-12)
    f = forces / forces.mean()
    assert fit["stiffness_factor"]["sample"] == pytest.approx(np.mean(f ** (1 / 3)), rel=1e-12)
    assert fit["stiffness_factor"]["exponential"] == pytest.approx(math.gamma(4 / 3), rel=1e-12)
    names = [m["name"] for m in fit["models"]]
    assert names == ["exponential", "gamma", "weibull", "lognormal", "mueth"]
    # A gamma fit of exponential data: shape near 1.
    gamma = fit["models"][1]["params"]
    assert abs(next(iter(gamma.values())) - 1) < 0.1
    # The same document as the CLI's, for the same forces.
    again = granmod.fit_forces(forces, bootstrap=20, seed=3)
    assert again == fit
    # Its stiffness factor feeds predict directly.
    out = granmod.predict(6.0, forces=fit["stiffness_factor"]["sample"])
    ref = granmod.predict(6.0, forces="factor:%r" % fit["stiffness_factor"]["sample"])
    assert out["K_N_N_per_m"] == ref["K_N_N_per_m"]


def test_fit_forces_matches_the_cli(tmp_path):
    forces = np.random.default_rng(11).gamma(2.0, size=1500)
    path = tmp_path / "forces.csv"
    np.savetxt(path, forces, header="force", comments="", fmt="%.17g")
    ours = granmod.fit_forces(forces, bootstrap=10, seed=5)
    theirs = cli("fit-forces", str(path), "--bootstrap", "10", "--seed", "5", "--format", "json")
    for key in ("n", "mean", "models", "best", "tail", "stiffness_factor"):
        assert ours[key] == theirs[key], key


@pytest.fixture(scope="module")
def packing(tmp_path_factory):
    path = tmp_path_factory.mktemp("packing") / "p.json"
    subprocess.run([GRANMOD, "pack", "--n", "200", "--p0", "1e5", "--mu-prep", "0.3", "--seed", "2", "--out",
                    str(path)], check=True, capture_output=True)
    return str(path)


def test_read_packing_gives_numpy_arrays_consistent_with_the_file(packing):
    p = granmod.read_packing(packing)
    raw = json.load(open(packing))
    n = len(raw["particles"]["x"])
    assert p["particles"]["position"].shape == (n, 3)
    assert np.array_equal(p["particles"]["position"][:, 0], np.array(raw["particles"]["x"]))
    assert p["particles"]["radius"].shape == (n,)
    assert p["volume"] == pytest.approx(abs(np.linalg.det(p["lattice"])), rel=1e-12)
    c = p["contacts"]
    assert len(c["first"]) == len(raw["contacts"]["first"])
    # Each contact's overlap is r_i + r_j - |branch|.
    r = p["particles"]["radius"]
    assert np.allclose(r[c["first"]] + r[c["second"]] - np.linalg.norm(c["branch"], axis=1), c["overlap"],
                       rtol=0, atol=1e-12 * r.mean())
    # The contact stress sum f l / V (f on `second`, pushing it along the branch vector when
    # compressed: compression positive) gives the file's pressure, about p0.
    stress = np.einsum("ci,cj->ij", c["force"], c["branch"]) / p["volume"]
    assert np.trace(stress) / 3 == pytest.approx(1e5, rel=2e-3)


def test_linear_response_probe_and_ladder_equal_the_cli(packing):
    lin = granmod.linear_response(packing)
    ref = cli("probe", packing, "--linear", "--format", "json")
    for key in ("bulk", "shear", "stiffness_voigt", "degrees_of_freedom", "floppy_modes", "iterations", "residual"):
        assert lin[key] == ref[key], key
    assert lin["residual"] <= 1e-10
    vol = granmod.probe(packing, mode="volume")
    ref = cli("probe", packing, "--mode", "volume", "--format", "json")
    for key in ("modulus", "strain", "zeta", "chi", "steps"):
        assert vol[key] == ref[key], key
    # The probe and the linear response agree to a few per cent (secant of a 1 % stress change).
    assert vol["modulus"] == pytest.approx(lin["bulk"], rel=0.05)
    rungs = granmod.ladder(packing)["ladder"]
    assert [r["model"] for r in rungs][-2:] == ["linear_response", "nonlinear"]
    assert rungs[-2]["bulk"] == pytest.approx(lin["bulk"], rel=1e-9)


@pytest.mark.parametrize("call, message", [
    (lambda: granmod.predict(3.0), "z: 3 is outside [4, 22/3]"),
    (lambda: granmod.predict(5.0, p0=-1.0), "p0"),
    (lambda: granmod.predict(5.0, phi=1.5), "z"),
    (lambda: granmod.predict(5.0, poisson=0.7), "poisson"),
    (lambda: granmod.predict(5.0, forces="weibull"), "forces: must be"),
    (lambda: granmod.predict(5.0, forces=1.5), "forces"),
    (lambda: granmod.predict(5.0, bulk_bracket="x"), "bulk_bracket"),
    (lambda: granmod.fit_forces(np.ones(10)), "forces"),
    (lambda: granmod.fit_forces(np.random.default_rng(1).random(50), models=["pareto"]), "models"),
    (lambda: granmod.read_packing("/nonexistent/p.json"), "/nonexistent/p.json"),
    (lambda: granmod.linear_response("/nonexistent/p.json"), "/nonexistent/p.json"),
])
def test_bad_input_raises_value_error_naming_the_argument(call, message):
    with pytest.raises(ValueError, match=None) as error:
        call()
    assert message in str(error.value)


def test_bad_keywords_of_the_packing_calls(packing):
    for call, message in [(lambda: granmod.linear_response(packing, solver="qr"), "solver"),
                          (lambda: granmod.probe(packing, mode="twist"), "mode"),
                          (lambda: granmod.probe(packing, strain=0.5), "strain"),
                          (lambda: granmod.probe(packing, threads=0), "threads"),
                          (lambda: granmod.ladder(packing, tolerance=2.0), "tolerance")]:
        with pytest.raises(ValueError) as error:
            call()
        assert message in str(error.value)


def test_pack_writes_the_cli_s_file_and_reports_progress(tmp_path):
    ours, theirs = tmp_path / "ours.json", tmp_path / "theirs.json"
    reports = []
    summary = granmod.pack(str(ours), n=100, p0=1e5, mu_prep=0.3, seed=4, progress=reports.append)
    reference = cli("pack", "--n", "100", "--p0", "1e5", "--mu-prep", "0.3", "--seed", "4", "--out", str(theirs),
                    "--format", "json")
    a, b = json.load(open(ours)), json.load(open(theirs))
    assert a["particles"] == b["particles"] and a["contacts"] == b["contacts"] and a["cell"] == b["cell"]
    for key in ("phi", "Z", "Z_star", "pressure", "steps", "force_evaluations", "converged", "contact_law"):
        assert summary[key] == reference[key], key
    assert summary["converged"]
    assert reports and all({"stage", "steps", "pressure", "coordination"} <= set(r) for r in reports)
    # The packing it wrote is one every other call reads.
    assert granmod.read_packing(str(ours))["particles"]["radius"].shape == (100,)


@pytest.mark.parametrize("keywords, message", [
    (dict(mu_prep=-1.0), "mu_prep"),
    (dict(mu_prep=0.3, p0=1e9), "p0: must be in (0, "),
    (dict(mu_prep=0.3, n=5), "n: must be in [14"),
    (dict(mu_prep=0.3, phi0=0.6), "phi0"),
    (dict(mu_prep=0.3, threads=0), "threads"),
])
def test_pack_refuses_bad_keywords(tmp_path, keywords, message):
    with pytest.raises(ValueError) as error:
        granmod.pack(str(tmp_path / "p.json"), **keywords)
    assert message in str(error.value)
    assert not (tmp_path / "p.json").exists()


def test_pack_refuses_an_unwritable_output_before_any_work():
    with pytest.raises(ValueError) as error:
        granmod.pack("/nonexistent/folder/p.json", mu_prep=0.3)
    assert "/nonexistent/folder/p.json" in str(error.value)
