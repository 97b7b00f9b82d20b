"""hdm: the Human Dynamic Model of Liu, Cooper and Ballard (2021) in the Open Dynamics Engine.

Every stage of the hdm command line on numpy arrays (docs/python.md)::

    import hdm
    trial = hdm.read("walk.c3d")                      # markers: frames x markers x 3, m, z up
    result = hdm.analyze(trial, mass_kg=70)           # calibration, fit, inverse dynamics, energetics
    result.dynamics.tau                               # steps x DOF (N m)
    result.summary["mean_vertical_grf_over_weight"]   # summary.json as a dict

Per frame, for a live loop::

    fitter = hdm.PoseFitter(model, trial.labels, trial.rate_hz)
    pose = fitter.start(trial.markers[0]).pose
    pose = fitter.step(trial.markers[1]).pose

Arrays returned are read-only views of the results (no copies where the layout allows). The GIL is
released while hdm computes, so threads run trials in parallel. Units are SI (m, kg, s, N, N m, rad).
"""

from typing import Any

from ._hdm import (
    Analog,
    Analysis,
    ConvergenceError,
    Diagnostic,
    Dynamics,
    Energetics,
    Error,
    Event,
    FitFrame,
    ForcePlate,
    IdFrame,
    InputError,
    InverseDynamicsSolver,
    LiveAnalyzer,
    Model,
    ModelError,
    Params,
    Pose,
    PoseFitter,
    PoseTrack,
    Trial,
    __version__,
    analyze,
    calibrate,
    energetics,
    fit,
    inverse_dynamics,
    read,
    write,
)

__all__ = [
    "Analog",
    "Analysis",
    "ConvergenceError",
    "Diagnostic",
    "Dynamics",
    "Energetics",
    "Error",
    "Event",
    "FitFrame",
    "ForcePlate",
    "IdFrame",
    "InputError",
    "InverseDynamicsSolver",
    "LiveAnalyzer",
    "Model",
    "ModelError",
    "Params",
    "Pose",
    "PoseFitter",
    "PoseTrack",
    "Trial",
    "__version__",
    "analyze",
    "calibrate",
    "energetics",
    "fit",
    "inverse_dynamics",
    "read",
    "write",
]


def _pandas() -> Any:
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("to_dataframe needs pandas (Debian: apt-get install python3-pandas)") from e
    return pandas


def _track_dataframe(self: PoseTrack) -> Any:
    """The poses as a pandas DataFrame: one row per frame indexed by time (s), one column per DOF (rad),
    then the root's x, y, z (m) and qw, qx, qy, qz."""
    pd = _pandas()
    import numpy as np

    data = np.hstack([self.q, self.root])
    columns = list(self.dof_names) + ["root_x", "root_y", "root_z", "root_qw", "root_qx", "root_qy", "root_qz"]
    return pd.DataFrame(data, index=pd.Index(self.time_s, name="time_s"), columns=columns)


def _dynamics_dataframe(self: Dynamics) -> Any:
    """The torques and ground forces as a pandas DataFrame: one row per step indexed by time (s);
    columns <dof>_moment (N m), then per foot <foot>_force_x/y/z (N) and <foot>_cop_x/y/z (m)."""
    pd = _pandas()
    import numpy as np

    blocks = [self.tau]
    columns = [d + "_moment" for d in self.dof_names]
    for f, foot in enumerate(self.foot_names):
        blocks += [self.grf[f], self.cop[f]]
        columns += [f"{foot}_force_{c}" for c in "xyz"] + [f"{foot}_cop_{c}" for c in "xyz"]
    return pd.DataFrame(np.hstack(blocks), index=pd.Index(self.time_s, name="time_s"), columns=columns)


def _energetics_dataframe(self: Energetics) -> Any:
    """Joint power as a pandas DataFrame: one row per sample indexed by time (s); columns <dof>_power,
    <joint>_power and total_power (W)."""
    pd = _pandas()
    import numpy as np

    data = np.hstack([self.dof_power, self.joint_power, self.total_power[:, None]])
    columns = [d + "_power" for d in self.dof_names] + [j + "_power" for j in self.joint_names] + ["total_power"]
    return pd.DataFrame(data, index=pd.Index(self.time_s, name="time_s"), columns=columns)


def _analysis_dataframe(self: Analysis) -> Any:
    """Angles (rad), moments (N m), ground forces and joint power of every inverse-dynamics step in one
    pandas DataFrame indexed by time (s)."""
    pd = _pandas()
    dynamics = self.dynamics
    steps = len(dynamics.time_s)
    angles = dynamics.track.to_dataframe().iloc[:steps]
    angles.index = pd.Index(dynamics.time_s, name="time_s")
    angles = angles[list(dynamics.dof_names)].add_suffix("_angle")
    return pd.concat([angles, dynamics.to_dataframe(), self.energetics.to_dataframe()], axis=1)


PoseTrack.to_dataframe = _track_dataframe  # type: ignore[attr-defined]
Dynamics.to_dataframe = _dynamics_dataframe  # type: ignore[attr-defined]
Energetics.to_dataframe = _energetics_dataframe  # type: ignore[attr-defined]
Analysis.to_dataframe = _analysis_dataframe  # type: ignore[attr-defined]
