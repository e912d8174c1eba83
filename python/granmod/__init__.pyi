# The types of granmod's public functions (python/README.md documents them; SI units). Kept
# against the module's own signatures by python/tests/test_stubs.py, and checked by mypy.
import os
from typing import Any, Callable, Literal, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt
import pandas

__version__: str

FloatArray = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike
PathLike = Union[str, os.PathLike[str]]
ProgressCallback = Callable[[dict[str, Any]], object]

class GranmodWarning(UserWarning): ...

class Result(dict[str, Any]):
    def to_frame(self) -> pandas.DataFrame: ...

class Packing:
    def __init__(
        self,
        position: ArrayLike,
        radius: ArrayLike,
        lattice: ArrayLike,
        *,
        velocity: Optional[ArrayLike] = None,
        angular_velocity: Optional[ArrayLike] = None,
        id: Optional[ArrayLike] = None,
        shear_modulus: float = 29e9,
        poisson: float = 0.2,
        density: float = 2500.0,
        friction: float = 0.0,
        springs: Optional[dict[str, ArrayLike]] = None,
        provenance: Optional[dict[str, Any]] = None,
    ) -> None: ...
    def __len__(self) -> int: ...
    position: FloatArray
    velocity: FloatArray
    angular_velocity: FloatArray
    radius: FloatArray
    id: npt.NDArray[np.uint64]
    lattice: FloatArray
    friction: float
    @property
    def volume(self) -> float: ...
    @property
    def material(self) -> dict[str, float]: ...
    @property
    def springs(self) -> dict[str, npt.NDArray[Any]]: ...
    @property
    def provenance(self) -> dict[str, Any]: ...
    @property
    def source(self) -> Optional[str]: ...
    def contacts(self) -> dict[str, npt.NDArray[Any]]: ...
    def copy(self) -> Packing: ...
    def write(self, path: PathLike) -> None: ...

PackingOrPath = Union[Packing, PathLike]

def predict(
    z: ArrayLike,
    phi: ArrayLike = 0.64,
    p0: ArrayLike = 1e5,
    *,
    material: str = "glass",
    shear_modulus: Optional[float] = None,
    poisson: Optional[float] = None,
    diameter: float = 2e-4,
    rattler_fraction: Optional[ArrayLike] = None,
    forces: Union[str, float] = "exponential",
    bulk_bracket: Literal["corrected", "printed"] = "corrected",
    extrapolate: bool = False,
    brackets: Optional[PathLike] = None,
    sizes: Literal["identical", "two", "uniform", "lognormal", "file"] = "identical",
    size_ratio: Optional[float] = None,
    large_fraction: Optional[float] = None,
    size_width: Optional[float] = None,
    size_truncation: Optional[float] = None,
    radii: Optional[Sequence[float]] = None,
    scene: Optional[PathLike] = None,
) -> Result: ...
def fit_forces(
    forces: ArrayLike,
    *,
    models: Sequence[str] = ["exponential", "gamma", "weibull", "lognormal", "mueth"],
    tail_min: float = 1.0,
    bootstrap: int = 100,
    seed: int = 1,
) -> Result: ...
def pack(
    out: Optional[str] = None,
    *,
    n: Optional[int] = None,
    p0: float = 1e5,
    mu_prep: float,
    seed: int = 1,
    threads: int = 1,
    phi0: float = 0.3,
    pressure_tolerance: float = 1e-3,
    deviatoric_tolerance: float = 1e-3,
    unbalanced_tolerance: float = 1e-4,
    max_steps: float = 2e7,
    progress: Optional[ProgressCallback] = None,
    material: str = "glass",
    shear_modulus: Optional[float] = None,
    poisson: Optional[float] = None,
    density: Optional[float] = None,
    sizes: Literal["identical", "two", "uniform", "lognormal"] = "identical",
    diameter: Optional[float] = None,
    size_ratio: Optional[float] = None,
    large_fraction: Optional[float] = None,
    size_width: Optional[float] = None,
    size_truncation: Optional[float] = None,
    radii: Optional[Sequence[float]] = None,
    start: Optional[Packing] = None,
    scene: Optional[PathLike] = None,
) -> Packing: ...
def read_packing(path: PathLike) -> Packing: ...
def write_packing(packing: Packing, path: PathLike) -> None: ...
def import_packing(
    path: PathLike,
    *,
    friction: float,
    format: str = "auto",
    contacts: Optional[PathLike] = None,
    contact_columns: Sequence[str] = [],
    units: Optional[str] = None,
    timestep: Optional[int] = None,
    cell: Optional[Sequence[float]] = None,
    origin: Sequence[float] = [0.0, 0.0, 0.0],
    shear_modulus: float = 29e9,
    poisson: float = 0.2,
    density: Optional[float] = None,
    diameter: Optional[float] = None,
) -> Packing: ...
def export_xyz(packing: Packing, path: PathLike) -> None: ...
def export_vtk(
    packing: Packing, folder: PathLike, *, name: str = "packing", encoding: Literal["ascii", "binary"] = "ascii"
) -> list[str]: ...
def export_lammps(
    packing: Packing,
    folder: PathLike,
    *,
    dt: Optional[float] = None,
    steps: float = 1000.0,
    style: Literal["granular", "gran/hertz/history"] = "granular",
) -> list[str]: ...
def relax(
    packing: Packing, *, p0: Optional[float] = None, tolerance: float = 1e-4, max_steps: float = 2e6, threads: int = 1
) -> Packing: ...
def linear_response(
    packing: PackingOrPath,
    *,
    solver: str = "auto",
    threads: int = 1,
    tangential_turning: bool = False,
) -> Result: ...
def probe(
    packing: PackingOrPath,
    *,
    mode: Literal["volume", "shear", "tensor"] = "volume",
    strain: Optional[float] = None,
    tolerance: float = 1e-5,
    threads: int = 1,
    central: bool = False,
    max_steps: float = 2e6,
    per_contact: bool = False,
) -> Result: ...
def ladder(
    packing: PackingOrPath,
    *,
    solver: str = "auto",
    tolerance: float = 1e-5,
    threads: int = 1,
    max_steps: float = 2e6,
    progress: Optional[ProgressCallback] = None,
    modes: bool = False,
) -> Result: ...
def modes(
    packing: PackingOrPath,
    *,
    law: Literal["both", "frictionless", "no-slip"] = "both",
    count: int = 20,
    solver: str = "auto",
    threads: int = 1,
    rank_tolerance: float = 0.0,
    mobilised_tolerance: float = 1e-6,
    density_of_states: bool = False,
    tangential_turning: bool = False,
    rank: bool = True,
) -> Result: ...
