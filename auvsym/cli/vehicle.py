"""``auvsym vehicle show|list``: the coefficient table with units, source and confidence."""

from __future__ import annotations

import textwrap
from collections import Counter

from ..schema import CONFIDENCE_LEVELS
from ..vehicle import Vehicle, bundled_vehicles, load_vehicle


def register(sub) -> None:
    parser = sub.add_parser("vehicle", help="list bundled vehicles or show a vehicle table")
    actions = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    show = actions.add_parser("show", help="print every value with units, source and confidence")
    show.add_argument("name", help="bundled vehicle name or path of a vehicle TOML file")
    show.add_argument("--flagged", action="store_true", help="only low-confidence and placeholder values")
    show.set_defaults(run=_show)
    listing = actions.add_parser("list", help="list the bundled vehicles")
    listing.set_defaults(run=_list)


def _list(args) -> int:
    for name in bundled_vehicles():
        vehicle = load_vehicle(name)
        counts = Counter(entry.confidence for entry in vehicle.entries.values())
        confidence = ", ".join(f"{counts[level]} {level}" for level in CONFIDENCE_LEVELS)
        print(f"{name:28s} {vehicle.title}\n{'':28s} {len(vehicle.entries)} values: {confidence}")
    return 0


def format_table(vehicle: Vehicle, flagged_only: bool = False) -> str:
    """The vehicle table as text, grouped, one line per value plus its source; flags marked with '!'."""
    lines = [f"{vehicle.title}", f"name: {vehicle.name}   file: {vehicle.origin}", ""]
    for group, entries in vehicle.by_group().items():
        shown = [e for e in entries if e.flagged or not flagged_only]
        if not shown:
            continue
        lines.append(f"[{group}]")
        for e in shown:
            value = (f"[{e.value[0]:.6g}, {e.value[1]:.6g}]" if isinstance(e.value, tuple) else f"{e.value:.6g}")
            flag = "!" if e.flagged else " "
            lines.append(f" {flag} {e.key:18s} {value:>16s}  {e.units:14s} {e.confidence.upper():11s} {e.spec.meaning}")
            provenance = e.source + (f"; formula: {e.formula}" if e.formula else "")
            lines.extend(textwrap.wrap(provenance, 100, initial_indent=" " * 22, subsequent_indent=" " * 24))
        lines.append("")
    flagged = vehicle.flagged()
    placeholders = [e.key for e in flagged if e.confidence == "placeholder"]
    low = [e.key for e in flagged if e.confidence == "low"]
    lines.append(f"! {len(placeholders)} placeholder values: {', '.join(placeholders) or 'none'}")
    lines.append(f"! {len(low)} low-confidence values: {', '.join(low) or 'none'}")
    return "\n".join(lines)


def _show(args) -> int:
    print(format_table(load_vehicle(args.name), args.flagged))
    return 0
