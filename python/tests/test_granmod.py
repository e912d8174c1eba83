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
        assert out["shear_iso_fluctuation_Pa"][k] / 1e6 == pytest.approx(shear, rel=1e-3)
    # SPEC 3: p0 = Z phi Pbar / (pi d^2).
    assert np.allclose(z * 0.64 * out["P_mean_N"] / (math.pi * 2e-4**2), p0, rtol=1e-14)


def test_the_previous_releases_names_still_answer_with_a_future_warning():
    out = granmod.predict(6.0, 0.64, 1e6)
    with pytest.warns(FutureWarning, match="'shear_fluctuation_Pa' is now 'shear_iso_fluctuation_Pa'"):
        old = out["shear_fluctuation_Pa"]
    assert old == out["shear_iso_fluctuation_Pa"] and old / 1e6 == pytest.approx(SPEC6[0][5], rel=1e-3)
    assert "shear_fluctuation_Pa" not in out  # the new names only, in iteration and in CSV
    with pytest.raises(KeyError):
        out["no_such_name"]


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


def test_predict_with_a_refit_file_gives_its_curve_and_refuses_outside_it(tmp_path):
    # A refit file written here (scaling form): bulk = Z/3 (k0 + k1 (Z - 4)), shear = Z (2 + 3 r)/10 (g0 + g1 (Z - 4)).
    r = 2 * 0.8 / 1.8
    refit = {"format": "granmod-theory-refit", "version": 1, "form": "scaling", "stiffness_ratio": r,
             "bulk": {"coefficients": [0.9, 0.05]}, "shear": {"coefficients": [0.15, 0.3]},
             "range": {"Z_star": [4.5, 6.5], "p0": [5e4, 1e7], "mu_prep": [0.0, 1.0]}}
    path = tmp_path / "refit.json"
    path.write_text(json.dumps(refit))
    z = np.array([4.5, 5.5, 6.5])
    out = granmod.predict(z, 0.64, 1e6, brackets=str(path))
    assert np.allclose(out["bulk_refit_normalised"], z / 3 * (0.9 + 0.05 * (z - 4)), rtol=1e-14)
    assert np.allclose(out["shear_iso_refit_normalised"], z * (2 + 3 * r) / 10 * (0.15 + 0.3 * (z - 4)), rtol=1e-14)
    scale = out["bulk_average_strain_Pa"] / out["bulk_average_strain_normalised"]
    assert np.allclose(out["bulk_refit_Pa"], out["bulk_refit_normalised"] * scale, rtol=1e-14)
    # The same numbers as predict --brackets.
    row = subprocess.run([GRANMOD, "predict", "--z", "5.5", "--p0", "1e6", "--brackets", str(path), "--format", "csv"],
                         check=True, capture_output=True, text=True).stdout.splitlines()
    cells = dict(zip(row[0].split(","), row[1].split(",")))
    assert float(cells["shear_iso_refit_Pa"]) == float(out["shear_iso_refit_Pa"][1])
    with pytest.raises(ValueError, match="outside the refit's data"):
        granmod.predict(4.2, brackets=str(path))
    assert "refit: Z* = 4.2" in granmod.predict(4.2, brackets=str(path), extrapolate=True)["warnings"][0][0]
    with pytest.raises(FileNotFoundError, match="missing.json"):
        granmod.predict(5.0, brackets=str(tmp_path / "missing.json"))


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
    assert len(p) == n and p.source == packing
    assert p.position.shape == (n, 3) and p.position.dtype == np.float64
    assert np.array_equal(p.position[:, 0], np.array(raw["particles"]["x"]))
    assert np.array_equal(p.id, np.array(raw["particles"]["id"]))
    assert p.radius.shape == (n,)
    assert p.friction == raw["contact_parameters"]["friction"]
    assert p.volume == pytest.approx(abs(np.linalg.det(p.lattice)), rel=1e-12)
    assert np.array_equal(p.springs["tangential_force"][:, 2], np.array(raw["contacts"]["tangential_z"]))
    c = p.contacts()
    assert len(c["first"]) == len(raw["contacts"]["first"])
    # Each contact's overlap is r_i + r_j - |branch|.
    r = p.radius
    assert np.allclose(r[c["first"]] + r[c["second"]] - np.linalg.norm(c["branch"], axis=1), c["overlap"],
                       rtol=0, atol=1e-12 * r.mean())
    # The contact stress sum f l / V (f on `second`, pushing it along the branch vector when
    # compressed: compression positive) gives the file's pressure, about p0.
    stress = np.einsum("ci,cj->ij", c["force"], c["branch"]) / p.volume
    assert np.trace(stress) / 3 == pytest.approx(1e5, rel=2e-3)


def test_particle_arrays_are_views_of_the_packing(packing):
    p = granmod.read_packing(packing)
    a, b = p.position, p.position
    assert np.shares_memory(a, b) and a.flags.writeable
    a[0, 0] += 1e-9
    assert b[0, 0] == a[0, 0]
    p.position += 1e-9  # in place: the view taken before sees it
    assert a[1, 1] == p.position[1, 1]
    radius = p.radius
    p.radius = np.full(len(p), 1e-4)  # copied into the storage the earlier view shows
    assert np.all(radius == 1e-4)
    copy = p.copy()
    copy.position[0, 0] = 0.0
    assert p.position[0, 0] != 0.0
    with pytest.raises(ValueError, match=r"position: must be an array of shape \(200, 3\)"):
        p.position = np.zeros((3, 3))


def fcc(cells, radius, spacing):
    """FCC crystal (SPEC 7): cells^3 cubic cells of 4 spheres, nearest neighbours `spacing` apart."""
    a = spacing * math.sqrt(2)
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    grid = np.array([[i, j, k] for i in range(cells) for j in range(cells) for k in range(cells)], float)
    position = ((grid[:, None, :] + basis[None, :, :] + 0.25) * a).reshape(-1, 3)
    return granmod.Packing(position, np.full(len(position), radius), np.eye(3) * cells * a)


def fcc_exact_bulk(radius, spacing, n):
    """SPEC 7: dp/de = sum_c K_N l^2 / (9 V) + (2/3) p, glass (mu 29 GPa, nu 0.2), six contacts per sphere."""
    overlap = 2 * radius - spacing
    estar = 29e9 / 0.8  # E / (2 (1 - nu^2)) = mu / (1 - nu)
    kn = estar * math.sqrt(2 * radius * overlap)
    force = 2 / 3 * estar * math.sqrt(2 * radius) * overlap ** 1.5
    volume = n * spacing ** 3 / math.sqrt(2)
    pressure = 6 * n * force * spacing / (3 * volume)
    return 6 * n * kn * spacing ** 2 / (9 * volume) + 2 / 3 * pressure


def test_a_packing_built_from_arrays_has_the_fcc_lattice_s_exact_modulus(tmp_path):
    radius, spacing = 1e-4, 2e-4 * (1 - 1e-3)
    p = fcc(3, radius, spacing)
    assert len(p) == 108 and p.source is None
    c = p.contacts()
    assert len(c["first"]) == 108 * 6
    assert np.allclose(c["overlap"], 2 * radius - spacing, rtol=1e-9)
    lin = granmod.linear_response(p)
    assert lin["parameters"]["file"] is None
    assert lin["bulk"] == pytest.approx(fcc_exact_bulk(radius, spacing, 108), rel=1e-9)
    # Compressed further by editing the arrays in place: the modulus follows the new spacing.
    squeeze = 1 - 1e-3
    p.position *= squeeze
    p.lattice = p.lattice * squeeze
    lin = granmod.linear_response(p)
    assert lin["bulk"] == pytest.approx(fcc_exact_bulk(radius, spacing * squeeze, 108), rel=1e-9)
    # Written, it is a file the command line reads and finds the same.
    p.write(tmp_path / "fcc.json")
    assert cli("probe", str(tmp_path / "fcc.json"), "--linear", "--format", "json")["bulk"] == lin["bulk"]


def test_write_read_round_trip_keeps_order_springs_and_results(packing, tmp_path):
    p = granmod.read_packing(packing)
    granmod.write_packing(p, tmp_path / "again.json")
    a, b = json.load(open(packing)), json.load(open(tmp_path / "again.json"))
    assert a["particles"] == b["particles"] and a["cell"] == b["cell"]
    # The same contacts; each spring as stored, up to its projection on the tangent plane when
    # the law loads it (last bits).
    springs = lambda d: sorted(zip(d["contacts"]["first"], d["contacts"]["second"], d["contacts"]["tangential_x"],
                                   d["contacts"]["tangential_y"], d["contacts"]["tangential_z"]))
    sa, sb = np.array(springs(a)), np.array(springs(b))
    assert np.array_equal(sa[:, :2], sb[:, :2])
    assert np.allclose(sa[:, 2:], sb[:, 2:], rtol=1e-13, atol=1e-13 * np.abs(sa[:, 2:]).max())
    assert cli("probe", str(tmp_path / "again.json"), "--linear", "--format", "json")["bulk"] == \
        pytest.approx(cli("probe", packing, "--linear", "--format", "json")["bulk"], rel=1e-12)
    # A packing rebuilt from the arrays and springs alone measures the same contacts.
    rebuilt = granmod.Packing(p.position, p.radius, p.lattice, id=p.id, friction=p.friction, springs=p.springs)
    for name in ("first", "second", "normal_force", "tangential_force"):
        assert np.array_equal(rebuilt.contacts()[name], p.contacts()[name]), name


@pytest.mark.parametrize("edit, message", [
    (lambda p: p.position.__setitem__((3, 0), np.nan), "position of particle 3 is not finite"),
    (lambda p: p.radius.__setitem__(5, -1.0), "radius of particle 5 must be in [1e-09, 1000] m"),
    (lambda p: p.id.__setitem__(1, p.id[0]), "particle ids are not distinct"),
])
def test_an_edited_packing_is_checked_before_use(packing, edit, message):
    p = granmod.read_packing(packing)
    edit(p)
    for call in (lambda: granmod.linear_response(p), lambda: p.contacts(), lambda: p.write("/tmp/never.json")):
        with pytest.raises(ValueError) as error:
            call()
        assert message in str(error.value) and packing in str(error.value)


def test_bad_arrays_and_parameters_of_a_packing():
    good = dict(position=np.zeros((2, 3)) + [[0, 0, 0], [1e-3, 0, 0]], radius=np.full(2, 1e-4), lattice=np.eye(3) * 1e-2)
    for changes, message in [(dict(position=np.zeros((3, 3))), "position: must be an array of shape (2, 3)"),
                             (dict(lattice=np.zeros((3, 3))), "lattice"),
                             (dict(lattice=np.eye(2)), "lattice: must be a 3x3 array"),
                             (dict(friction=-0.5), "friction must be in [0, 100], got -0.5"),
                             (dict(poisson=0.6), "poisson"),
                             (dict(springs=dict(first=[0], second=[2], tangential_force=np.zeros((1, 3)))),
                              "springs['second']: entry 0 is 2, not a whole number in [0, 1]"),
                             (dict(springs=dict(first=[1], second=[1], tangential_force=np.zeros((1, 3)))),
                              "names particle 1 twice"),
                             (dict(springs=dict(first=[0], second=[1.7], tangential_force=np.zeros((1, 3)))),
                              "entry 0 is 1.7, not a whole number"),
                             (dict(id=[-1, 2]), "id: entry 0 is -1, not a whole number"),
                             (dict(position=np.zeros((2, 3))), "cannot start from"),
                             (dict(radius=np.full(2, 1e-300)), "radius of particle 0 must be in")]:
        with pytest.raises(ValueError) as error:
            granmod.Packing(**{**good, **changes})
        assert message in str(error.value), (changes, str(error.value))
    p = granmod.Packing(**good)
    with pytest.raises(ValueError, match=r"friction must be in \[0, 100\]"):
        p.friction = 1e300
    assert p.friction == 0.0


def test_linear_response_probe_and_ladder_equal_the_cli(packing):
    lin = granmod.linear_response(packing)
    ref = cli("probe", packing, "--linear", "--format", "json")
    for key in ("bulk", "shear_iso", "degrees_of_freedom", "floppy_modes", "iterations", "residual"):
        assert lin[key] == ref[key], key
    # The matrix as a numpy array, its numbers the CLI's.
    assert isinstance(lin["stiffness_voigt"], np.ndarray) and lin["stiffness_voigt"].shape == (6, 6)
    assert lin["stiffness_voigt"].tolist() == ref["stiffness_voigt"]
    assert lin["residual"] <= 1e-10
    vol = granmod.probe(packing, mode="volume")
    ref = cli("probe", packing, "--mode", "volume", "--format", "json")
    for key in ("modulus", "strain", "zeta", "chi", "steps"):
        assert vol[key] == ref[key], key
    # The probe and the linear response agree to a few per cent (secant of a 1 % stress change).
    assert vol["modulus"] == pytest.approx(lin["bulk"], rel=0.05)
    reports = []
    rungs = granmod.ladder(packing, progress=reports.append)["ladder"]
    assert [r["model"] for r in rungs][-2:] == ["linear_response", "nonlinear"]
    assert rungs[-2]["bulk"] == pytest.approx(lin["bulk"], rel=1e-9)
    # One report before each rung, in order.
    assert [r["rung"] for r in reports] == [r["model"] for r in rungs]
    assert [r["index"] for r in reports] == list(range(len(rungs))) and reports[0]["count"] == len(rungs)
    # A Packing and its file give the same numbers.
    assert granmod.linear_response(granmod.read_packing(packing))["bulk"] == lin["bulk"]
    # The tangential forces' turning: the CLI's numbers, and a small change on this mu_prep 0.3 packing.
    turned = granmod.linear_response(packing, tangential_turning=True)
    ref = cli("probe", packing, "--linear", "--tangential-turning", "--format", "json")
    assert turned["bulk"] == ref["bulk"] and turned["tangential_turning"] is True
    assert turned["residual"] <= 1e-10 and 0 < abs(turned["shear_iso"] / lin["shear_iso"] - 1) < 1e-3


def test_modes_equal_the_cli_and_give_numpy_shapes(packing):
    got = granmod.modes(packing, count=6)["readings"]
    ref = cli("modes", packing, "--count", "6", "--format", "json")["readings"]
    assert [r["law"] for r in got] == ["frictionless", "no-slip"]
    for g, r in zip(got, ref):
        for part in ("whole", "backbone"):
            assert g[part] == r[part]
        assert g["mechanisms_by_class"] == r["mechanisms_by_class"]
    m, want = got[1]["modes"], ref[1]["modes"]
    assert list(m["omega2"]) == [x["omega2_rad2_per_s2"] for x in want["modes"]]
    assert m["negative"] == want["negative"]
    n = len(granmod.read_packing(packing))
    assert m["shapes_u"].shape == (6, n, 3) and m["shapes_theta"].shape == (6, n, 3)
    sizes = np.linalg.norm(m["shapes_u"], axis=2)
    assert np.allclose(sizes.max(axis=1), 1.0)
    # A mode on one sphere: its largest translation is there, the particle the report names.
    for k, mode in enumerate(want["modes"]):
        if mode["largest_share"] > 0.9:
            assert m["particle_id"][sizes[k].argmax()] == mode["largest_particle_id"]
    # rank=False is --no-rank: the rank's counts None, the rest as the CLI's.
    skipped = granmod.modes(packing, count=0, rank=False)["readings"]
    unranked = cli("modes", packing, "--count", "0", "--no-rank", "--format", "json")["readings"]
    for g, r in zip(skipped, unranked):
        assert g["backbone"] == r["backbone"] and g["backbone"]["rank"] is None
    with pytest.raises(ValueError, match="law: must be"):
        granmod.modes(packing, law="sliding")
    with pytest.raises(ValueError, match="solver: must be"):
        granmod.modes(packing, solver="arpack")


def test_a_progress_callback_that_raises_stops_the_ladder(packing):
    def stop(report):
        if report["rung"] == "linear_response":
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        granmod.ladder(packing, progress=stop)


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
    (lambda: granmod.fit_forces(np.random.default_rng(1).random(50), bootstrap=10**7), "bootstrap"),
    (lambda: granmod.fit_forces(np.random.default_rng(1).random(50), models=["gamma", "gamma"]), "given twice"),
    (lambda: granmod.predict(5.0, p0=1e-30), "p0: must be in [1e-06"),
    (lambda: granmod.pack("", mu_prep=0.3), "out: no file name"),
])
def test_bad_input_raises_value_error_naming_the_argument(call, message):
    with pytest.raises(ValueError, match=None) as error:
        call()
    assert message in str(error.value)


@pytest.mark.parametrize("call", [
    lambda: granmod.read_packing("/nonexistent/p.json"),
    lambda: granmod.linear_response("/nonexistent/p.json"),
    lambda: granmod.import_packing("/nonexistent/p.data", friction=0.0),
])
def test_a_missing_file_raises_file_not_found_naming_it(call):
    with pytest.raises(FileNotFoundError) as error:
        call()
    assert "/nonexistent/p." in str(error.value)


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
    made = granmod.pack(str(ours), n=100, p0=1e5, mu_prep=0.3, seed=4, progress=reports.append)
    summary = made.provenance["result"]
    reference = cli("pack", "--n", "100", "--p0", "1e5", "--mu-prep", "0.3", "--seed", "4", "--out", str(theirs),
                    "--format", "json")
    a, b = json.load(open(ours)), json.load(open(theirs))
    assert a["particles"] == b["particles"] and a["contacts"] == b["contacts"] and a["cell"] == b["cell"]
    for key in ("phi", "Z", "Z_star", "pressure", "steps", "force_evaluations", "converged", "contact_law"):
        assert summary[key] == reference[key], key
    assert summary["converged"]
    assert reports and all({"stage", "steps", "pressure", "coordination"} <= set(r) for r in reports)
    # The Packing it returns is the file it wrote, which every other call reads.
    written = granmod.read_packing(ours)
    assert np.array_equal(made.position, written.position) and np.array_equal(made.id, written.id)
    assert made.source == str(ours) and made.provenance == written.provenance


def test_pack_without_a_file_returns_the_packing_it_would_write(tmp_path):
    in_memory = granmod.pack(n=60, mu_prep=0, seed=3)
    written = granmod.pack(str(tmp_path / "p.json"), n=60, mu_prep=0, seed=3)
    assert in_memory.source is None
    assert np.array_equal(in_memory.position, written.position) and np.array_equal(in_memory.radius, written.radius)
    assert in_memory.provenance["result"]["steps"] == written.provenance["result"]["steps"]


@pytest.mark.parametrize("keywords, message", [
    (dict(mu_prep=-1.0), "mu_prep"),
    (dict(mu_prep=0.3, p0=1e9), "p0: must be in (0, "),
    (dict(mu_prep=0.3, n=5), "n: must be in [14"),
    (dict(mu_prep=0.3, phi0=0.6), "phi0"),
    (dict(mu_prep=0.3, threads=0), "threads"),
    (dict(mu_prep=0.3, unbalanced_tolerance=1.0), "unbalanced_tolerance: must be in (0, 1)"),
    (dict(mu_prep=0.3, max_steps=0.5), "max_steps"),
    (dict(mu_prep=0, material="wood"), "material: must be one of glass, steel, quartz"),
    (dict(mu_prep=0, size_ratio=2.0), "size_ratio: only with sizes two"),
    (dict(mu_prep=0, sizes="two", size_ratio=20.0), "size_ratio: must be in [1, 10]"),
    (dict(mu_prep=0, n=100, radii=[1e-4] * 50), "n: must equal the count of radii (50)"),
    (dict(mu_prep=0, poisson=0.5), "poisson: must be in (-1, 0.5)"),
])
def test_pack_refuses_bad_keywords(tmp_path, keywords, message):
    with pytest.raises(ValueError) as error:
        granmod.pack(str(tmp_path / "p.json"), **keywords)
    assert message in str(error.value)
    assert not (tmp_path / "p.json").exists()


def test_pack_takes_the_cli_s_scene_keywords(tmp_path):
    ours, theirs = tmp_path / "ours.json", tmp_path / "theirs.json"
    granmod.pack(str(ours), n=120, mu_prep=0, seed=2, material="quartz", sizes="two", size_ratio=2.0,
                 large_fraction=0.25)
    cli("pack", "--n", "120", "--mu-prep", "0", "--seed", "2", "--material", "quartz", "--sizes", "two",
        "--size-ratio", "2", "--large-fraction", "0.25", "--out", str(theirs), "--format", "json")
    a, b = json.load(open(ours)), json.load(open(theirs))
    assert a["particles"] == b["particles"] and a["material"] == b["material"]
    # 30 large spheres of twice the small diameter, whose number mean is 0.2 mm: d_s = 0.2 mm / 1.25.
    radii = sorted(a["particles"]["radius"])
    assert radii[:90] == [pytest.approx(0.8e-4, rel=1e-14)] * 90 and radii[90:] == [pytest.approx(1.6e-4, rel=1e-14)] * 30
    listed = granmod.pack(str(tmp_path / "listed.json"), mu_prep=0, radii=[1e-4] * 40 + [1.4e-4] * 40)
    parameters = listed.provenance["result"]["parameters"]
    assert parameters["n"] == 80 and parameters["sizes"]["kind"] == "listed"


def test_pack_refuses_an_unwritable_output_before_any_work():
    with pytest.raises(ValueError) as error:
        granmod.pack("/nonexistent/folder/p.json", mu_prep=0.3)
    assert "/nonexistent/folder/p.json" in str(error.value)


def test_an_imported_state_the_engine_cannot_start_from_is_refused_naming_the_file(tmp_path):
    table = tmp_path / "two.txt"
    table.write_text("x y z r\n0.1 0.1 0.1 0.05\n0.1 0.1 0.1 0.05\n")  # two spheres at one point
    with pytest.raises(ValueError, match="two.txt: a state the simulation cannot start from"):
        granmod.import_packing(str(table), friction=0.0, cell=[1, 1, 1])
    doubled = tmp_path / "doubled.txt"
    doubled.write_text("x y z r\n0.1 0.1 0.1 0.05\n0.2 0.1 0.1 0.1\n")  # radii twice their spacing
    with pytest.raises(ValueError, match="cannot start from"):
        granmod.import_packing(str(doubled), friction=0.0, cell=[1, 1, 1])


def test_pack_from_a_start_is_the_cli_s_pack_from(tmp_path):
    start = granmod.pack(str(tmp_path / "start.json"), n=80, mu_prep=0.3, seed=6)
    loaded = granmod.pack(start=start, p0=1e6, mu_prep=0.3)
    cli("pack", "--from", str(tmp_path / "start.json"), "--p0", "1e6", "--mu-prep", "0.3",
        "--out", str(tmp_path / "loaded.json"), "--format", "json")
    theirs = json.load(open(tmp_path / "loaded.json"))
    assert loaded.position[:, 0].tolist() == theirs["particles"]["x"]
    assert loaded.springs["tangential_force"][:, 1].tolist() == theirs["contacts"]["tangential_y"]
    assert loaded.provenance["result"]["pressure"] == pytest.approx(1e6, rel=2e-3)
    with pytest.raises(ValueError, match="start: the packing's own sizes are used"):
        granmod.pack(start=start, mu_prep=0.3, sizes="two")
    with pytest.raises(ValueError, match="n: the start has 80 spheres"):
        granmod.pack(start=start, mu_prep=0.3, n=90)


def test_probe_per_contact_ratios_are_the_cli_s(packing, tmp_path):
    shear = granmod.probe(packing, mode="shear", per_contact=True)
    subprocess.run([GRANMOD, "probe", packing, "--mode", "shear", "--contact-ratios", str(tmp_path / "r.csv")],
                   check=True, capture_output=True)
    rows = np.genfromtxt(tmp_path / "r.csv", delimiter=",", names=True)
    ratios = shear["per_contact"]
    assert np.array_equal(ratios["first_id"], rows["first_id"]) and np.array_equal(ratios["zeta"], rows["zeta_ratio"],
                                                                                      equal_nan=True)
    assert np.nanmean(ratios["zeta"]) == pytest.approx(shear["zeta"]["mean_ratio"], rel=1e-12)
    assert "per_contact" not in granmod.probe(packing, mode="shear")
