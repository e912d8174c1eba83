"""granmod: elasticity of granular sphere packings (theory, force fits, packings, analyses). SI units.

The functions are granmod._core's (C++ through pybind11; python/README.md). This layer returns
their documents as `Result` dicts whose matrices (stiffness_voigt, stress, ...) are numpy arrays,
with `to_frame()` for pandas, and repeats the warnings a result carries as Python warnings of the
category `GranmodWarning` (the result's "warnings" keep them too).
"""
from __future__ import annotations

import ast
import functools
import inspect
import numbers
import warnings as _warnings

import numpy as np

from . import _core
from ._core import Packing, __version__  # noqa: F401

__all__ = [
    "GranmodWarning", "Result", "Packing", "predict", "fit_forces", "pack", "read_packing", "write_packing",
    "import_packing", "export_xyz", "export_vtk", "export_lammps", "relax", "linear_response", "probe", "ladder",
    "modes", "__version__",
]


class GranmodWarning(UserWarning):
    """What a result's "warnings" say (an extrapolation, an unconverged probe, a theory rung's limit)."""


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _is_matrix(value):
    """A list of equally long lists of numbers: a matrix the JSON document could only spell so."""
    return (isinstance(value, list) and len(value) > 0 and all(isinstance(row, list) for row in value)
            and len({len(row) for row in value}) == 1 and len(value[0]) > 0
            and all(_is_number(x) for row in value for x in row))


def _with_arrays(value):
    if isinstance(value, dict):
        return {key: _with_arrays(item) for key, item in value.items()}
    if _is_matrix(value):
        return np.array(value, dtype=float)
    if isinstance(value, list):
        return [_with_arrays(item) for item in value]
    return value


def _scalars(document, prefix=""):
    """The document's scalar fields, nested names joined by '.', for a one-row table."""
    row = {}
    for key, value in document.items():
        if isinstance(value, dict):
            row.update(_scalars(value, prefix + key + "."))
        elif value is None or isinstance(value, (str, bool)) or _is_number(value):
            row[prefix + key] = value
    return row


# Names of the previous release, still read (with a FutureWarning) for one release: the shear
# moduli now say which they are (shear_12 = C66, shear_iso = the isotropic average).
_RENAMED = {"shear": "shear_iso",
            "shear_average_strain_Pa": "shear_iso_average_strain_Pa",
            "shear_fluctuation_Pa": "shear_iso_fluctuation_Pa",
            "shear_average_strain_normalised": "shear_iso_average_strain_normalised",
            "shear_fluctuation_normalised": "shear_iso_fluctuation_normalised",
            "shear_fluctuation_over_average_strain": "shear_iso_fluctuation_over_average_strain",
            "shear_refit_Pa": "shear_iso_refit_Pa",
            "shear_refit_normalised": "shear_iso_refit_normalised"}


class Result(dict):
    """A granmod document (the JSON the command line prints) as a dict, matrices as numpy arrays."""

    def __missing__(self, key):
        new = _RENAMED.get(key)
        if new is None or new not in self:
            raise KeyError(key)
        _warnings.warn(f"granmod: '{key}' is now '{new}'; the old name goes in the next release",
                       FutureWarning, stacklevel=2)
        return self[new]

    def to_frame(self):
        """A pandas DataFrame: for predict one row per point, for a ladder one row per rung, for
        modes one row per reading (frictionless, no-slip), else one row of the scalar fields;
        nested names joined by '.' (whole.z)."""
        import pandas

        for rows in ("ladder", "readings"):  # a ladder's rungs, the modes' readings
            if isinstance(self.get(rows), list):
                return pandas.DataFrame([_scalars(row) for row in self[rows]])
        if self.get("warnings") is not None and any(isinstance(v, np.ndarray) for v in self.values()) \
                and all(isinstance(v, np.ndarray) or _is_number(v) for k, v in self.items() if k != "warnings"):
            return _points_frame(self)  # predict: every column one array of the broadcast shape
        return pandas.DataFrame([_scalars(self)])


def _points_frame(document):
    import pandas

    arrays = {key: np.asarray(value) for key, value in document.items() if key != "warnings"}
    shape = np.broadcast_shapes(*(value.shape for value in arrays.values()))
    columns: dict = {key: np.broadcast_to(value, shape).ravel() for key, value in arrays.items()}
    columns["warnings"] = [list(point) for point in document["warnings"]]
    return pandas.DataFrame(columns)


def _warn(document):
    said = document.get("warnings", [])
    flat = [w for point in said for w in (point if isinstance(point, list) else [point])]
    for message in dict.fromkeys(flat):  # once each, in order
        _warnings.warn(str(message), GranmodWarning, stacklevel=3)


def _signature(builtin, skip_self=False):
    """inspect.Signature from the signature line pybind11 writes first in a docstring (names,
    kinds and defaults; the types are the stubs')."""
    head = builtin.__doc__.splitlines()[0].split(" -> ")[0]
    arguments = ast.parse("def " + head + ": ...").body[0].args
    parameters = []

    def add(names, defaults, kind):
        defaults = [inspect.Parameter.empty] * (len(names) - len(defaults)) + list(defaults)
        for argument, default in zip(names, defaults):
            if skip_self and argument.arg == "self":
                continue
            value = default if default is inspect.Parameter.empty or default is None else ast.literal_eval(default)
            parameters.append(inspect.Parameter(argument.arg, kind, default=value))

    add(arguments.args, arguments.defaults, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    add(arguments.kwonlyargs, [inspect.Parameter.empty if d is None else d for d in arguments.kw_defaults],
        inspect.Parameter.KEYWORD_ONLY)
    return inspect.Signature(parameters)


def _python_function(function, result=None, scene=False):
    """`function` as a Python function with its signature (inspect.signature, help(), editors),
    its documents as Results (with `result`), and their warnings raised; with `scene`, also a
    keyword `scene` (a TOML scene file) whose keys give the keywords the call does not."""
    signature = _signature(function)

    @functools.wraps(function)
    def call(*args, **kwargs):
        if scene and kwargs.get("scene") is not None:
            known = set().union(*(inspect.signature(globals()[name]).parameters for name in _SCENE_READERS))
            given = _scene_keywords(kwargs.pop("scene"), function.__name__, set(signature.parameters), known)
            kwargs = {**given, **kwargs}
        if scene:
            kwargs.pop("scene", None)
        value = function(*args, **kwargs)
        if result is None:
            return value
        document = result(_with_arrays(value))
        _warn(document)
        return document

    del call.__wrapped__  # inspect would look through to the builtin, which has no signature
    if scene:
        signature = signature.replace(parameters=[
            *signature.parameters.values(), inspect.Parameter("scene", inspect.Parameter.KEYWORD_ONLY, default=None)])
    call.__signature__ = signature
    return call


# The tables of a scene file (docs/scenes.md) the module reads; [sweep] and the commands' own
# tables are the command line's. In them [material] preset is `material`, [sizes] kind is
# `sizes`, `from` is pack's `start`; every other key is a keyword of the module's functions.
_SCENE_TABLES = ("material", "sizes", "preparation", "probe")
_SCENE_NAMES = {("material", "preset"): "material", ("sizes", "kind"): "sizes"}
_SCENE_READERS = ("pack", "predict", "probe", "linear_response", "ladder", "modes", "relax")


def _scene_keywords(path, function, takes, known):
    """The keywords a scene file gives `function`: those of its keys that `takes` holds, paths
    (radii, from) relative to the file's folder. A key no function of the module takes, or a
    value that is a list, raises ValueError naming FILE:LINE and the key."""
    import pathlib
    import tomllib

    file = pathlib.Path(path)
    try:
        text = file.read_text()
        tables = tomllib.loads(text)
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"scene: {path}: cannot read it ({error})") from None
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"scene: {path}: {error}") from None

    def where(table, key):
        in_table = None
        for number, line in enumerate(text.splitlines(), 1):
            stripped = line.strip()
            if stripped.startswith("["):
                in_table = stripped.strip("[] ").split("]")[0].strip()
            elif in_table == table and stripped.split("=")[0].strip().strip('"') == key:
                return f"{path}:{number}"
        return str(path)

    keywords = {}
    for table in _SCENE_TABLES:
        for key, value in tables.get(table, {}).items():
            name = _SCENE_NAMES.get((table, key), "start" if key == "from" else key)
            if name not in known:
                raise ValueError(f"scene: {where(table, key)}: key '{table}.{key}' is no keyword of granmod's "
                                 f"Python functions (docs/scenes.md)")
            if isinstance(value, (list, dict)):
                raise ValueError(f"scene: {where(table, key)}: key '{table}.{key}': {function} takes one value, "
                                 f"not {value!r} (lists are for granmod sweep)")
            if name not in takes:
                continue
            if name == "radii":
                value = [float(line.split()[0]) for line in (file.parent / value).read_text().splitlines()
                         if line.split("#")[0].strip()]
            elif name == "start":
                value = read_packing(str(file.parent / value))
            keywords[name] = value
    return keywords


predict = _python_function(_core.predict, Result, scene=True)
fit_forces = _python_function(_core.fit_forces, Result)
linear_response = _python_function(_core.linear_response, Result)
probe = _python_function(_core.probe, Result)
ladder = _python_function(_core.ladder, Result)
modes = _python_function(_core.modes, Result)
pack = _python_function(_core.pack, scene=True)
import_packing = _python_function(_core.import_packing)
export_xyz = _python_function(_core.export_xyz)
export_vtk = _python_function(_core.export_vtk)
export_lammps = _python_function(_core.export_lammps)
relax = _python_function(_core.relax)
read_packing = _python_function(_core.read_packing)
write_packing = _python_function(_core.write_packing)
Packing.__signature__ = _signature(Packing.__init__, skip_self=True)

