"""Trim, linear models across speed, depth authority and the control engineer's design tools.

``trim`` finds bounded equilibria, ``linearize`` turns them into python-control ``StateSpace``
models (with the units of every signal) from the exact CasADi Jacobians, :mod:`.analysis` names the
modes and compares the stern plane with the VCTTs over speed, :mod:`.export` writes the models across
speed (.npz, .mat, .json). The autopilot designs are discrete at the autopilot rate with its
computation delay and sensor noise (:mod:`.loop`): ``tune_pid`` (depth), :func:`.heading.tune_heading`,
:func:`.lqr.tune_lqi` (LQR with integral action) and :func:`.schedule.tune_gain_schedule`; every
design's ``autopilot()`` is what the simulator flies, and :func:`.robust.verify_design` flies it
across step sizes, the CTT speed loss and coefficient sets perturbed by their confidence grades.

The names below are imported from their modules on first use (:mod:`auvsym.lazy`).
"""

from typing import TYPE_CHECKING

from ..lazy import attach

__all__ = ["ACTUATOR_SETS", "AXES", "CONTROLLERS", "OUTPUTS", "SIGNAL_UNITS", "VERTICAL_STATES", "CommandMap",
           "DepthAuthority", "GainSchedule", "LqiDesign", "Margins", "NonlinearStep", "OperatingPoint", "PidDesign",
           "PidSpec", "RobustReport", "SampledLoop", "ScheduleSpec", "TrimInfeasibleError", "authority_sweep",
           "axis_plant", "command_map", "controllability", "crossover_speed", "depth_authority", "depth_plant",
           "depth_plants", "evaluate_gains", "heading_spec", "jacobian_function", "linear_states", "linearize",
           "linearize_sweep", "loop_margins", "mode_summary", "modes", "nonlinear_step", "seed_gains",
           "signal_units", "step_metrics", "trim", "trim_sweep", "tune_gain_schedule", "tune_heading", "tune_lqi",
           "tune_pid", "tune_schedule", "vctt_force_columns", "verify_design", "with_units"]

__getattr__, __dir__ = attach(globals(), {
    "VERTICAL_STATES": ".analysis", "DepthAuthority": ".analysis", "authority_sweep": ".analysis",
    "controllability": ".analysis", "crossover_speed": ".analysis", "depth_authority": ".analysis",
    "depth_plants": ".analysis", "mode_summary": ".analysis", "modes": ".analysis", "vctt_force_columns": ".analysis",
    "heading_spec": ".heading", "tune_heading": ".heading",
    "CommandMap": ".loop", "Margins": ".loop", "SampledLoop": ".loop", "axis_plant": ".loop", "command_map": ".loop",
    "loop_margins": ".loop",
    "LqiDesign": ".lqr", "tune_lqi": ".lqr",
    "OperatingPoint": ".operating_point", "TrimInfeasibleError": ".operating_point", "trim": ".operating_point",
    "trim_sweep": ".operating_point",
    "ACTUATOR_SETS": ".options", "AXES": ".options",
    "RobustReport": ".robust", "verify_design": ".robust",
    "GainSchedule": ".schedule", "ScheduleSpec": ".schedule", "tune_gain_schedule": ".schedule",
    "OUTPUTS": ".state_space", "SIGNAL_UNITS": ".state_space", "jacobian_function": ".state_space",
    "linear_states": ".state_space", "linearize": ".state_space", "linearize_sweep": ".state_space",
    "signal_units": ".state_space", "with_units": ".state_space",
    "CONTROLLERS": ".tuning", "NonlinearStep": ".tuning", "PidDesign": ".tuning", "PidSpec": ".tuning",
    "depth_plant": ".tuning", "evaluate_gains": ".tuning", "nonlinear_step": ".tuning", "seed_gains": ".tuning",
    "step_metrics": ".tuning", "tune_pid": ".tuning", "tune_schedule": ".schedule"})

if TYPE_CHECKING:
    from .analysis import (
        VERTICAL_STATES,
        DepthAuthority,
        authority_sweep,
        controllability,
        crossover_speed,
        depth_authority,
        depth_plants,
        mode_summary,
        modes,
        vctt_force_columns,
    )
    from .heading import heading_spec, tune_heading
    from .loop import CommandMap, Margins, SampledLoop, axis_plant, command_map, loop_margins
    from .lqr import LqiDesign, tune_lqi
    from .operating_point import OperatingPoint, TrimInfeasibleError, trim, trim_sweep
    from .options import ACTUATOR_SETS, AXES
    from .robust import RobustReport, verify_design
    from .schedule import GainSchedule, ScheduleSpec, tune_gain_schedule, tune_schedule
    from .state_space import (
        OUTPUTS,
        SIGNAL_UNITS,
        jacobian_function,
        linear_states,
        linearize,
        linearize_sweep,
        signal_units,
        with_units,
    )
    from .tuning import (
        CONTROLLERS,
        NonlinearStep,
        PidDesign,
        PidSpec,
        depth_plant,
        evaluate_gains,
        nonlinear_step,
        seed_gains,
        step_metrics,
        tune_pid,
    )
