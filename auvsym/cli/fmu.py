"""``auvsym export-fmu NAME --out FILE.fmu``: write an FMI 2.0 FMU of a vehicle's model."""

from __future__ import annotations

from pathlib import Path

from ..fmi.options import DEFAULT_STEP, KIND_CHOICES
from ._common import Output, declare_files
from .model_args import add_model_arguments


def register(sub) -> None:
    parser = sub.add_parser(
        "export-fmu", help="write an FMI 2.0 FMU (Model Exchange and/or Co-Simulation) of a vehicle model",
        description="Write an FMI 2.0 FMU of the generated C of a vehicle model, for Simulink (FMU Import "
                    "block), OpenModelica, FMPy and other FMI tools. Every table coefficient is a parameter "
                    "(unit, meaning, source and confidence in its description); the actuator inputs carry "
                    "the vehicle's ranges; Co-Simulation steps the fixed-step RK4 (parameter rk4_step). "
                    "The FMU has sources/ (any platform builds it) and a binary for this machine.")
    parser.add_argument("name", help="bundled vehicle name or vehicle TOML path")
    add_model_arguments(parser)
    parser.add_argument("--inputs", choices=("actuators", "forces", "both"), default="actuators",
                        help="actuator commands, direct body forces and moments, or both (default: actuators)")
    parser.add_argument("--kind", choices=tuple(KIND_CHOICES), default="both",
                        help="Model Exchange (me), Co-Simulation (cs) or both in one FMU (default: both)")
    parser.add_argument("--step", type=float, default=DEFAULT_STEP,
                        help=f"start value of the rk4_step parameter of Co-Simulation [s] (default {DEFAULT_STEP})")
    parser.add_argument("--out", type=Path, required=True, help="the .fmu file to write")
    parser.set_defaults(run=_run)
    declare_files(parser, inputs=("name",), outputs=(Output("out", (".fmu",)),))


def _run(args) -> int:
    from ..fmi.binary import platform_folder
    from ..fmi.package import export_fmu
    from ..model import build_model
    from ..vehicle import load_vehicle

    vehicle = load_vehicle(args.name)
    model = build_model(vehicle, dof=args.dof, roll=args.roll, pitch_righting=args.pitch_righting,
                        inputs=args.inputs)
    fmu = export_fmu(model, args.out, kind=args.kind, step=args.step)
    variables = fmu.variables
    kinds = " and ".join({"me": "Model Exchange", "cs": "Co-Simulation"}[k] for k in fmu.kinds)
    binary = (f"binaries/{platform_folder()[0]}" if fmu.binary is not None
              else "no binary (no C compiler): build it from sources/")
    print(f"wrote {args.out}: FMI 2.0 {kinds}, model identifier {fmu.model_identifier}, GUID {fmu.guid}\n"
          f"  {variables.n_x} states, {variables.n_u} inputs, {variables.n_p} parameters; sources/ and {binary}")
    return 0
