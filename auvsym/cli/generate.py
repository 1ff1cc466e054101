"""``auvsym generate NAME``: write the stamped C of a vehicle's model and compile it into the cache."""

from __future__ import annotations

from pathlib import Path

from ..codegen.background import background_builds
from ._common import Output, declare_files
from .model_args import add_model_arguments, model_from_args


def register(sub) -> None:
    parser = sub.add_parser("generate", help="write the generated C of a vehicle model and compile it",
                            description="Write {vehicle}_{dof}dof.c/.h (standalone C: libc and libm only) and "
                                        "compile them into the cache. With --bundled, regenerate the "
                                        "repository's generated/ folder for every bundled vehicle.")
    parser.add_argument("name", nargs="?", help="bundled vehicle name or vehicle TOML path")
    add_model_arguments(parser)
    parser.add_argument("--baked", action="store_true",
                        help="fold the vehicle's coefficient values into the code (parameters are inputs otherwise)")
    parser.add_argument("--out", type=Path,
                        help="output folder (default: generated/NAME, or generated/ with --bundled)")
    parser.add_argument("--bundled", action="store_true",
                        help="regenerate the sources and manifest of all bundled vehicles (no NAME)")
    parser.set_defaults(run=_run)
    declare_files(parser, inputs=("name",), outputs=(Output("out", folder=True, default=lambda args: "generated"),))


def _run(args) -> int:
    from ..codegen.bundled import write_generated, write_model_sources
    from ..codegen.generated_model import generate
    from ..vehicle import load_vehicle

    if args.bundled:
        if args.name:
            raise ValueError("give either a vehicle NAME or --bundled, not both")
        manifest = write_generated(args.out or Path("generated"), progress=True)
        print(f"wrote {manifest} and the sources it lists")
        return 0
    if not args.name:
        raise ValueError("a vehicle NAME (or --bundled) is required")
    vehicle = load_vehicle(args.name)
    model = model_from_args(vehicle, args)
    folder = args.out or Path("generated") / vehicle.name
    entry = write_model_sources(model, folder, baked=args.baked)
    for item in entry["files"].values():
        print(f"wrote {folder / item['file']}")
    with background_builds(False):  # compiling is what this command is for
        compiled = generate(model, baked=args.baked)
    where = compiled.library if compiled.library is not None else "none (no C compiler: CasADi virtual machine)"
    print(f"input hash {entry['input_hash']}\ncompiled library: {where}")
    return 0
