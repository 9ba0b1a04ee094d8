"""posture-opt: the DRMSI walking-posture index of planar humanoids (Shen et al.), with numpy arrays.

Conventions: SI units (m, rad, kg, N, N·m, s); world frame x forward, z up, rotations about +y (a positive angle
turns +z towards +x). q is in URDF joint order (`Model.joint_names`, the order of `posture-opt export urdf`): for
a floating base q[0:3] = base x (m), base z (m), base pitch (rad), then the actuated joints (rad); nq = nv.

Errors: ValueError for invalid input (the command line's one-line message: file, field, what is allowed),
FileNotFoundError / OSError for files, InfeasibleError for an infeasible posture problem, RuntimeError for a
numerical failure. Long calls (solve, simulate, report, study) release the GIL; Ctrl-C raises KeyboardInterrupt.
"""

import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Vector = Union[npt.NDArray[np.float64], Sequence[float]]
PathLike = Union[str, "os.PathLike[str]"]
Posture = Union[str, Dict[str, Any], "os.PathLike[str]"]

class InfeasibleError(Exception):
    """No posture satisfies the problem's constraints; the message names the most violated one."""

class Model:
    """A planar robot model and its rigid-body dynamics."""

    @staticmethod
    def load(path: PathLike) -> "Model":
        """`"default"` (the bundled 18-dof humanoid) or a model JSON file."""
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int:
        """Number of generalised coordinates (= nv)."""
    @property
    def nv(self) -> int: ...
    @property
    def joint_names(self) -> List[str]:
        """Joint names in q order."""
    @property
    def body_names(self) -> List[str]: ...
    @property
    def frame_names(self) -> List[str]:
        """Named points (URDF fixed frames): heels, balls, toe tips, link tips, head tip."""
    @property
    def actuated(self) -> List[bool]: ...
    @property
    def floating_base(self) -> bool: ...
    @property
    def total_mass(self) -> float:
        """kg."""
    @property
    def gravity(self) -> float:
        """m/s², along −z."""
    @property
    def lower(self) -> npt.NDArray[np.float64]:
        """Position lower limits, q order (m, rad)."""
    @property
    def upper(self) -> npt.NDArray[np.float64]: ...
    @property
    def effort(self) -> npt.NDArray[np.float64]:
        """Torque limits, N·m (inf for the base)."""
    def neutral(self) -> npt.NDArray[np.float64]:
        """Every joint at zero, the base raised so that the lowest foot point touches z = 0."""
    def mass_matrix(self, q: Vector) -> npt.NDArray[np.float64]:
        """Joint-space inertia M(q), nv × nv (CRBA)."""
    def bias(self, q: Vector, v: Vector) -> npt.NDArray[np.float64]:
        """h(q, v) + g(q) (RNEA with q̈ = 0), N or N·m; no damping."""
    def aba(self, q: Vector, v: Vector, tau: Vector) -> npt.NDArray[np.float64]:
        """q̈ = M⁻¹(τ − h − g) (ABA), m/s² or rad/s²; no damping, no contact."""
    def com(self, q: Vector) -> npt.NDArray[np.float64]:
        """Centre of mass [x, z], m."""
    def frame_position(self, q: Vector, name: str) -> npt.NDArray[np.float64]:
        """World [x, z] (m) of a named point or of a body frame's origin."""
    def jacobian(self, q: Vector, name: str) -> npt.NDArray[np.float64]:
        """World Jacobian, 3 × nv: rows ẋ, ż (m/s), pitch rate (rad/s) per unit q̇."""

class Analysis:
    """DRMEs, ranks and DRMSI of one posture; one entry per index link, the prior-task link last."""

    drmsi: float
    links: List[str]
    tip_frames: List[str]
    task_link: str
    task_frame: str
    task_components: List[str]
    task_rank: int
    sigma_unit: str
    contacts: List[Tuple[str, str]]
    structural_ranks: List[int]
    in_index: List[bool]
    @property
    def q(self) -> npt.NDArray[np.float64]: ...
    @property
    def sigma(self) -> npt.NDArray[np.float64]:
        """Singular values of Λ_j, (n_links, 2), in `sigma_unit`."""
    @property
    def dme_sigma(self) -> npt.NDArray[np.float64]: ...
    @property
    def tips(self) -> npt.NDArray[np.float64]:
        """Tip positions [x, z], m."""
    @property
    def ranks(self) -> List[int]: ...
    @property
    def numeric_ranks(self) -> List[int]: ...
    @property
    def w(self) -> npt.NDArray[np.float64]:
        """DRMM w_j = Π s σ."""
    @property
    def volumes(self) -> npt.NDArray[np.float64]:
        """V_j = c w_j."""
    @property
    def weights(self) -> npt.NDArray[np.float64]: ...
    @property
    def weighted_volumes(self) -> npt.NDArray[np.float64]:
        """a_j V_j; their sum over `in_index` is `drmsi`."""
    @property
    def ellipses(self) -> List[Dict[str, Any]]:
        """{"link", "centre" [x, z] m, "semi_axes" (σ1, σ2), "angle" rad from +x towards +z}."""
    def volume_by_link(self) -> Dict[str, float]: ...

class Solution:
    """Result of `Problem.solve`. `nominal` / `optimal`: {"q", "joints", "drmsi", "waist_height" (m), "head"
    ([x, z] m), "head_error" (m), "com" ([x, z] m), "zmp" (m), "zmp_margin" (m or None), "max_violation",
    "worst_constraint"}."""

    status: str
    solver: str
    iterations: int
    evaluations: int
    wall_time_s: float
    kkt_residual: float
    free_variables: List[str]
    starts: List[Tuple[str, float, str]]
    @property
    def drmsi(self) -> float: ...
    @property
    def nominal(self) -> Dict[str, Any]: ...
    @property
    def optimal(self) -> Dict[str, Any]: ...
    @property
    def optimal_q(self) -> npt.NDArray[np.float64]: ...
    @property
    def nominal_q(self) -> npt.NDArray[np.float64]: ...
    @property
    def history(self) -> Dict[str, npt.NDArray[np.float64]]:
        """Columns "iteration", "objective" (−DRMSI/DRMSI_nominal), "violation", "step", "trust"."""

class Simulation:
    """One walk. `timeseries` is pandas-ready: `pd.DataFrame(sim.timeseries)`."""

    posture: str
    gain: Tuple[float, float, float]
    @property
    def timeseries(self) -> Dict[str, Any]:
        """"t" (s), "q_*" (m, rad), "qd_*", "tau_*" (N·m), contact "<point>_x/_z/_fx/_fz" (m, N), "zmp_x",
        "com_x", "head_x", … (m), "drmsi" as float64 arrays; "state_right", "state_left", "contacts", "phase"
        (str lists), "step" (int list)."""
    @property
    def events(self) -> List[Dict[str, Any]]: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    def write(self, out: PathLike) -> List[Path]:
        """The CLI's files: timeseries_<posture>_<label>.csv, events_<posture>_<label>.csv, columns.json, summary.json."""

class Controller:
    """The walk's controller (`Problem.controller`): the plan, PD servos, feed-forward and visual lifting of
    `Problem.simulate`, for a loop the caller runs."""

    posture: str
    gain: Tuple[float, float, float]

    def torques(self, t: float, q: Vector, v: Vector,
                toe_support: Optional[Tuple[bool, bool]] = None) -> npt.NDArray[np.float64]:
        """Applied torques (nv, N·m or N, q order; 0 on the base) at time t s for the state (q, v)."""

    def reference(self, t: float) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """The plan's (q_ref, q̇_ref) at time t s."""

    @property
    def last(self) -> Optional[Dict[str, Any]]:
        """{"sample", "support", "head_ref"} of the last `torques` call."""

    @property
    def plan(self) -> Dict[str, Any]:
        """{"t", "q", "v", "head", "support", "duration", "sample_time"} of the gait plan."""

class Problem:
    """A loaded, validated problem file."""

    @staticmethod
    def load(path: PathLike, overrides: Optional[Dict[str, Any]] = None) -> "Problem":
        """`overrides`: {dotted JSON path: value}, like the CLI's `--set PATH=VALUE`."""
    @staticmethod
    def from_dict(d: Dict[str, Any], base_dir: Optional[PathLike] = None) -> "Problem": ...
    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def overrides(self) -> List[str]: ...
    @property
    def model(self) -> Model: ...
    @property
    def nominal_q(self) -> npt.NDArray[np.float64]:
        """The nominal: the file's posture projected onto the constraints (feet on the terrain, head at its
        target). InfeasibleError when it cannot be."""
    @property
    def file_q(self) -> npt.NDArray[np.float64]:
        """The file's posture as written (not projected)."""
    def to_dict(self) -> Dict[str, Any]: ...
    def analyze(self, posture: Union[None, Posture, Vector] = None) -> Analysis:
        """None/"nominal" (projected), "file" (as written), "optimal", a posture dict or file, or q (with the
        nominal contacts)."""
    def solve(self, method: Optional[str] = None) -> Solution:
        """method: "sqp", "nelder_mead" or None (the file's)."""
    def simulate(self, posture: Posture = "optimal", gain: Tuple[float, float, float] = (20.0, 290.0, 1050.0),
                 engine: str = "posture-opt") -> Simulation:
        """posture: "optimal", "nominal", "file", a posture dict or file; K_p = diag(gain), N/m; engine:
        "posture-opt" or "mujoco" (a package built with the `mujoco` feature)."""

    def controller(self, posture: Posture = "optimal",
                   gain: Tuple[float, float, float] = (20.0, 290.0, 1050.0)) -> Controller:
        """The walk's controller for `posture` and K_p = diag(gain) N/m (plans the gait)."""

def report(path: PathLike, out: Optional[PathLike] = None, overrides: Optional[Dict[str, Any]] = None,
           method: Optional[str] = None) -> Dict[str, Any]:
    """`posture-opt solve`: writes summary.json, walk CSVs and the report into `out` (default out/<name>/solve)."""

def study(path: PathLike, out: Optional[PathLike] = None, overrides: Optional[Dict[str, Any]] = None,
          threads: int = 0, csv_only: bool = False) -> Dict[str, Any]:
    """`posture-opt study`: writes study.csv, run_NNN.json and the report into `out` (default out/<name>/study)."""
