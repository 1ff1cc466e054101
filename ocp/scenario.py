"""Docking scenarios as data: a TOML file → a validated, immutable :class:`Scenario` (SI units, radians).

Files use degrees, RPM and metres at the boundary; everything is converted once here. Every key has a
type, a unit and an allowed range, and an error names the file, the key and the range.

Frames: the dock is at NED position ``dock.position`` with its axis pointing along the heading
``dock.heading_deg`` (the direction the vehicle travels when it enters). Dock-frame coordinates of a
point are *along* (metres past the dock plane: negative before the dock), *lateral* (starboard of the
axis when looking along it) and *vertical* (down, relative to the dock depth).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

from auvsym.actuators import ActuatorLimitError, ActuatorSet
from auvsym.errors import AuvsymError

__all__ = ["Scenario", "ScenarioError", "load_scenario", "bundled_scenarios", "DEFAULT_SCENARIO"]

DEFAULT_SCENARIO = "default"
_DEG = math.pi / 180.0


class ScenarioError(AuvsymError, ValueError):
    """A scenario file is malformed or asks for something impossible.

    The message is one line naming the file (or ``<name> (bundled)``), the section and key, and the
    allowed range or choices.
    """


# section -> key -> (default, minimum, maximum, factor to SI, unit shown in errors)
# A factor of _DEG converts degrees to radians. _VEHICLE as default: the vehicle's limit (the key may only
# tighten it, see Scenario.actuators).
_VEHICLE = "the vehicle's"
_SPEC: dict[str, dict[str, tuple]] = {
    "vehicle": {"name": ("remus100_cavr", None, None, None, ""), "dof": (6, 3, 6, None, "")},
    "dock": {"x": (0.0, -1e5, 1e5, 1.0, "m"), "y": (0.0, -1e5, 1e5, 1.0, "m"), "depth": (10.0, 0.0, 1e4, 1.0, "m"),
             "heading_deg": (0.0, -360.0, 360.0, _DEG, "deg")},
    "funnel": {"mouth_radius": (0.25, 0.01, 10.0, 1.0, "m"), "half_angle_deg": (19.0, 0.0, 80.0, _DEG, "deg"),
               "length": (10.0, 0.0, 1e3, 1.0, "m")},
    "terminal": {"lateral_tol": (0.05, 0.001, 10.0, 1.0, "m"), "vertical_tol": (0.05, 0.001, 10.0, 1.0, "m"),
                 "heading_tol_deg": (1.0, 0.01, 90.0, _DEG, "deg"), "pitch_tol_deg": (1.0, 0.01, 90.0, _DEG, "deg"),
                 "speed_max": (0.3, 0.0, 5.0, 1.0, "m/s"), "speed_min": (0.0, 0.0, 5.0, 1.0, "m/s")},
    "initial": {"along": (-40.0, -1e4, 0.0, 1.0, "m"), "lateral": (0.0, -1e4, 1e4, 1.0, "m"),
                "vertical": (0.0, -1e4, 1e4, 1.0, "m"), "heading_deg": (0.0, -180.0, 180.0, _DEG, "deg"),
                "pitch_deg": (0.0, -60.0, 60.0, _DEG, "deg"), "speed": (1.5, 0.0, 3.0, 1.0, "m/s")},
    "current": {"north": (0.0, -3.0, 3.0, 1.0, "m/s"), "east": (0.0, -3.0, 3.0, 1.0, "m/s"),
                "down": (0.0, -1.0, 1.0, 1.0, "m/s")},
    "hull": {"cb_from_bow": (_VEHICLE, 0.0, 100.0, 1.0, "m"), "radius": (_VEHICLE, 0.001, 10.0, 1.0, "m"),
             "points": (_VEHICLE, 2, 101, None, ""), "clearance": (0.03, 0.0, 1.0, 1.0, "m")},
    "corridor": {"heading_mouth_deg": (15.0, 0.01, 180.0, _DEG, "deg"),
                 "pitch_mouth_deg": (10.0, 0.01, 90.0, _DEG, "deg"),
                 "lateral_speed_dock": (0.1, 0.0, 5.0, 1.0, "m/s"), "lateral_speed_mouth": (0.5, 0.0, 5.0, 1.0, "m/s")},
    "model": {"ctt_speed_loss": (False, None, None, None, ""), "pitch_righting": ("mpb", None, None, None, ""),
              "equations": ("plane", None, None, None, ""), "surface": (True, None, None, None, "")},
    "limits": {"pitch_max_deg": (30.0, 1.0, 89.0, _DEG, "deg"), "depth_min": (0.5, 0.0, 1e4, 1.0, "m"),
               "seabed_depth": (1e4, 0.0, 1e4, 1.0, "m"), "n_prop_max": (_VEHICLE, 0.0, 1e4, 1.0, "RPM"),
               "n_prop_min": (_VEHICLE, -1e4, 1e4, 1.0, "RPM"), "fin_max_deg": (_VEHICLE, 0.0, 45.0, _DEG, "deg"),
               "ctt_max": (_VEHICLE, 0.0, 2e4, 1.0, "RPM"), "n_prop_rate": (_VEHICLE, 1.0, 1e5, 1.0, "RPM/s"),
               "fin_rate_deg": (_VEHICLE, 0.1, 1e3, _DEG, "deg/s"), "ctt_rate": (_VEHICLE, 1.0, 1e6, 1.0, "RPM/s"),
               "plan_fraction": (0.85, 0.1, 1.0, 1.0, "")},
    "objective": {"kind": ("weighted", None, None, None, ""), "time": (1.0, 0.0, 1e6, 1.0, "1/s"),
                  "energy": (0.01, 0.0, 1e6, 1.0, "1/J"), "smoothness": (1.0, 0.0, 1e6, 1.0, ""),
                  "centring": (1.0, 0.0, 1e6, 1.0, "")},
    "time": {"final": ("free", None, None, None, ""), "min": (5.0, 0.1, 1e5, 1.0, "s"),
             "max": (300.0, 0.1, 1e5, 1.0, "s")},
    "discretisation": {"intervals": (50, 2, 2000, None, ""), "transcription": ("shooting", None, None, None, ""),
                       "substeps": (2, 1, 50, None, ""), "degree": (3, 1, 9, None, "")},
}
#: Sections that moved to the vehicle table: a scenario does not restate what the vehicle is.
_MOVED = {"energy_model": "the tunnel diameter is the vehicle table's ctt.D_ctt"}
_CHOICES = {("objective", "kind"): ("time", "energy", "smoothness", "weighted"),
            ("model", "pitch_righting"): ("mpb", "uncorrected", "w_plus_b"),
            ("model", "equations"): ("plane", "printed"),
            ("discretisation", "transcription"): ("shooting", "collocation")}
_TOP = ("name", "description")


@dataclass(frozen=True)
class Scenario:
    """A docking problem in SI units and radians (see the module docstring for the dock frame).

    Sections are plain dicts of floats keyed as in the file but without ``_deg`` (angles in rad):
    ``dock``, ``funnel``, ``hull``, ``corridor``, ``terminal``, ``initial``, ``current``, ``model``,
    ``limits``, ``objective``, ``time``, ``discretisation``. ``final_time`` is None for a free final
    time. Build one with :func:`load_scenario` (or :func:`parse_scenario`), not by hand: the
    constructor does not validate.

    Attributes
    ----------
    name : str
        The file's ``name`` (default: the file stem).
    description : str
        Free text from the file (may be empty).
    origin : str
        Where it came from: the file path, or ``"<name> (bundled)"`` (used in error messages).
    vehicle : str
        Name or path of the planning vehicle, for :func:`auvsym.load_vehicle`.
    dof : int
        6 (full model) or 3 (vertical plane ``u w q x z theta``).
    dock : dict
        ``x``, ``y`` [m] (NED north, east), ``depth`` [m] (positive down), ``heading`` [rad] of the dock axis.
    funnel : dict
        ``mouth_radius`` [m], ``half_angle`` [rad] of the cone, ``length`` [m] along the axis. Past the
        dock plane the dock is a tube of the mouth's radius (the bow enters it before the CB reaches
        the plane).
    hull : dict
        The vehicle as the docking constraints see it (:mod:`auvsym.ocp.geometry`): ``cb_from_bow``
        [m] (the CB's distance behind the bow tip; None: mid-length, ``L / 2``), ``radius`` [m] (None:
        ``D / 2``), ``points`` along the axis (None: at most two diameters apart), planning
        ``clearance`` [m] kept between the hull and the wall.
    corridor : dict
        The alignment corridor inside the funnel: bounds on the heading error and the pitch at the
        funnel's wide end (``heading_mouth``, ``pitch_mouth`` [rad]; at the dock plane they are the
        terminal tolerances) and on the lateral ground speed at the dock plane and at the wide end
        (``lateral_speed_dock``, ``lateral_speed_mouth`` [m/s]), linear in between.
    model : dict
        :func:`auvsym.build_model` options of the planning model: ``ctt_speed_loss``, ``surface`` (bool),
        ``pitch_righting``, ``equations`` (str).
    terminal : dict
        Tolerances at the dock plane: ``lateral_tol``, ``vertical_tol`` [m], ``heading_tol``,
        ``pitch_tol`` [rad]; entry ground speed along the axis between ``speed_min`` and ``speed_max`` [m/s].
    initial : dict
        Start in the dock frame: ``along`` [m] (<= 0, before the dock plane), ``lateral``, ``vertical``
        [m]; ``heading`` [rad] relative to the dock axis, ``pitch`` [rad]; surge ``speed`` [m/s].
    current : dict
        Ocean current ``north``, ``east``, ``down`` [m/s] (NED).
    limits : dict
        ``pitch_max`` [rad], ``depth_min``, ``seabed_depth`` [m]; actuator limits that tighten the
        vehicle's (None: the vehicle's, see :meth:`actuators`): ``n_prop_min``, ``n_prop_max`` [RPM],
        ``fin_max`` [rad], ``ctt_max`` [RPM]; rates ``n_prop_rate`` [RPM/s], ``fin_rate`` [rad/s],
        ``ctt_rate`` [RPM/s]; ``plan_fraction``: the plan uses at most this fraction of every actuator
        range and rate limit (the tracking controller may use all of it).
    objective : dict
        ``kind`` ("time", "energy", "smoothness" or "weighted") and the weights ``time`` [1/s],
        ``energy`` [1/J], ``smoothness`` and ``centring`` (dimensionless).
    time : dict
        ``final`` ("free" or a fixed final time [s]), bounds ``min`` and ``max`` [s] of a free final time.
    discretisation : dict
        ``intervals`` (N), ``transcription`` ("shooting" or "collocation"), RK4 ``substeps`` per
        interval, collocation ``degree``.
    """

    name: str
    description: str
    origin: str
    vehicle: str
    dof: int
    dock: dict = field(repr=False)
    funnel: dict = field(repr=False)
    hull: dict = field(repr=False)
    corridor: dict = field(repr=False)
    model: dict = field(repr=False)
    terminal: dict = field(repr=False)
    initial: dict = field(repr=False)
    current: dict = field(repr=False)
    limits: dict = field(repr=False)
    objective: dict = field(repr=False)
    time: dict = field(repr=False)
    discretisation: dict = field(repr=False)

    @property
    def final_time(self) -> float | None:
        """The fixed final time [s], or None when it is free (``time.final = "free"``)."""
        return None if self.time["final"] == "free" else float(self.time["final"])

    @property
    def current_ned(self) -> tuple[float, float, float]:
        """Ocean current (north, east, down) [m/s]."""
        return (self.current["north"], self.current["east"], self.current["down"])

    def actuators(self, vehicle_actuators: ActuatorSet) -> ActuatorSet:
        """The vehicle's actuators with this scenario's limits: the scenario may only tighten them.

        ``n_prop_min``/``n_prop_max`` narrow the propeller range, ``fin_max`` both fins, ``ctt_max`` every
        tunnel thruster (to ``[-ctt_max, ctt_max]`` within the vehicle's range); the rates likewise. A key
        left out keeps the vehicle's limit.

        Parameters
        ----------
        vehicle_actuators : ActuatorSet
            The planning model's actuators (``Plant.of(model).actuators``).

        Returns
        -------
        ActuatorSet

        Raises
        ------
        ScenarioError
            A limit asks for more than the vehicle allows (both numbers named).
        """
        lim = self.limits
        ranges, rates = {}, {}
        for name, actuator in vehicle_actuators.items():
            if actuator.kind == "propeller":
                ranges[name] = (lim["n_prop_min"], lim["n_prop_max"])
                rates[name] = lim["n_prop_rate"]
            elif actuator.kind == "fin":
                ranges[name] = (None, None) if lim["fin_max"] is None else (-lim["fin_max"], lim["fin_max"])
                rates[name] = lim["fin_rate"]
            else:
                ctt = lim["ctt_max"]
                ranges[name] = (None, None) if ctt is None else (max(-ctt, actuator.low), min(ctt, actuator.high))
                rates[name] = lim["ctt_rate"]
        try:
            return vehicle_actuators.tightened(ranges, rates, origin=f"scenario {self.origin} [limits]")
        except ActuatorLimitError as exc:
            raise ScenarioError(str(exc)) from None

    def with_changes(self, **sections: dict[str, float | str]) -> Scenario:
        """A copy with some keys of some sections changed, e.g. ``with_changes(initial={"speed": 1.0})``.

        Parameters
        ----------
        **sections : dict
            Section name (``dock``, ``initial``, ...) -> ``{key: value}`` merged into that section. Keys
            and units are the SI ones of the attributes (``heading`` [rad], not ``heading_deg``).

        Returns
        -------
        Scenario
            The changed copy (``self`` is unchanged).

        Raises
        ------
        ScenarioError
            The result fails the cross-key checks of a file (e.g. ``speed_min > speed_max``). Only those:
            the values are not range-checked one by one and unknown keys are not rejected.
        """
        updated = {name: {**getattr(self, name), **values} for name, values in sections.items()}
        scenario = replace(self, **updated)
        _check_consistency(scenario, self.origin)
        return scenario


def bundled_scenarios() -> list[str]:
    """Names of the scenarios shipped in ``ocp/scenarios``.

    Returns
    -------
    list of str
        Sorted names (file stems), each accepted by :func:`load_scenario`.
    """
    folder = resources.files("auvsym.ocp") / "scenarios"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_scenario(name_or_path: str | Path = DEFAULT_SCENARIO) -> Scenario:
    """Load a bundled scenario by name or a scenario TOML file by path and validate it.

    Parameters
    ----------
    name_or_path : str or Path
        A path ending in ``.toml`` or naming an existing file, else the name of a bundled scenario
        (:func:`bundled_scenarios`; default ``"default"``). Files use degrees, RPM, metres and seconds.

    Returns
    -------
    Scenario
        Validated, in SI units and radians.

    Raises
    ------
    ScenarioError
        Unknown name, unreadable file, invalid TOML, unknown key, wrong type or value out of range.
    """
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        label = str(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise ScenarioError(f"{label}: cannot read scenario file ({exc.strerror})") from None
    else:
        names = bundled_scenarios()
        if str(name_or_path) not in names:
            raise ScenarioError(f"unknown scenario {name_or_path!r}: not a file and not one of {', '.join(names)}")
        label = f"{name_or_path} (bundled)"
        text = (resources.files("auvsym.ocp") / "scenarios" / f"{name_or_path}.toml").read_text(encoding="utf-8")
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{label}: not valid TOML: {exc}") from None
    return parse_scenario(document, label)


def parse_scenario(document: dict, label: str = "<scenario>") -> Scenario:
    """Validate a parsed TOML document (see :func:`load_scenario`).

    Parameters
    ----------
    document : dict
        The TOML tables as from :func:`tomllib.loads` (file units: degrees, RPM, m, s).
    label : str
        Names the source in error messages.

    Returns
    -------
    Scenario
        Validated, in SI units and radians.
    """
    moved = [k for k in document if k in _MOVED]
    if moved:
        raise ScenarioError(f"{label}: [{moved[0]}] is not a scenario section any more: {_MOVED[moved[0]]} "
                            "(a scenario does not restate the vehicle)")
    unknown = [k for k in document if k not in _SPEC and k not in _TOP]
    if unknown:
        raise ScenarioError(f"{label}: unknown section {unknown[0]!r}; allowed: {', '.join([*_TOP, *_SPEC])}")
    sections = {}
    for section, spec in _SPEC.items():
        given = document.get(section, {})
        if not isinstance(given, dict):
            raise ScenarioError(f"{label}: [{section}] must be a table")
        extra = [k for k in given if k not in spec]
        if extra:
            raise ScenarioError(f"{label}: {section}.{extra[0]} is not a known key; allowed: {', '.join(spec)}")
        sections[section] = {_si_name(k): _value(label, section, k, given.get(k, s[0]), s) for k, s in spec.items()}
    for key in _TOP:
        if key in document and not isinstance(document[key], str):
            raise ScenarioError(f"{label}: {key} must be a string")
    vehicle = sections.pop("vehicle")
    scenario = Scenario(name=document.get("name", Path(label.split(" ")[0]).stem),
                        description=document.get("description", ""), origin=label, vehicle=vehicle["name"],
                        dof=vehicle["dof"], **sections)
    _check_consistency(scenario, label)
    return scenario


def _si_name(key: str) -> str:
    return key[:-4] if key.endswith("_deg") else key


def _value(label, section, key, value, spec):
    default, low, high, factor, unit = spec
    where = f"{label}: {section}.{key}"
    if default == _VEHICLE and value == _VEHICLE:
        return None
    if (section, key) in _CHOICES:
        if value not in _CHOICES[section, key]:
            raise ScenarioError(f"{where} = {value!r} is not one of {', '.join(_CHOICES[section, key])}")
        return value
    if section == "time" and key == "final":
        if value == "free":
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.1 <= value <= 1e5:
            raise ScenarioError(f"{where} must be \"free\" or a number of seconds in [0.1, 100000]")
        return float(value)
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ScenarioError(f"{where} must be true or false")
        return value
    if isinstance(default, str) and default != _VEHICLE:
        if not isinstance(value, str):
            raise ScenarioError(f"{where} must be a string")
        return value
    if (isinstance(default, int) and not isinstance(default, bool)) or (section, key) == ("hull", "points"):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{where} must be an integer in [{low}, {high}]")
        if section == "vehicle" and key == "dof" and value not in (3, 6):
            raise ScenarioError(f"{where} = {value} must be 3 or 6")
        if not low <= value <= high:
            raise ScenarioError(f"{where} = {value} is outside [{low}, {high}]")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(f"{where} must be a finite number [{unit}]")
    if not low <= value <= high:
        raise ScenarioError(f"{where} = {value} {unit} is outside [{low}, {high}] {unit}")
    return float(value) * factor


def _check_consistency(s: Scenario, label: str) -> None:
    """Cross-key checks: things each key allows alone but not together."""
    if s.terminal["speed_min"] > s.terminal["speed_max"]:
        raise ScenarioError(f"{label}: terminal.speed_min ({s.terminal['speed_min']} m/s) exceeds "
                            f"terminal.speed_max ({s.terminal['speed_max']} m/s)")
    if s.time["min"] >= s.time["max"]:
        raise ScenarioError(f"{label}: time.min ({s.time['min']} s) must be below time.max ({s.time['max']} s)")
    prop = (s.limits["n_prop_min"], s.limits["n_prop_max"])
    if None not in prop and prop[0] >= prop[1]:
        raise ScenarioError(f"{label}: limits.n_prop_min must be below limits.n_prop_max")
    if s.limits["depth_min"] >= s.limits["seabed_depth"]:
        raise ScenarioError(f"{label}: limits.depth_min must be above (less than) limits.seabed_depth")
    if not s.limits["depth_min"] <= s.dock["depth"] <= s.limits["seabed_depth"]:
        raise ScenarioError(f"{label}: dock.depth = {s.dock['depth']} m is outside the water column "
                            f"[limits.depth_min, limits.seabed_depth] = [{s.limits['depth_min']}, "
                            f"{s.limits['seabed_depth']}] m")
    start_depth = s.dock["depth"] + s.initial["vertical"]
    if not s.limits["depth_min"] <= start_depth <= s.limits["seabed_depth"]:
        raise ScenarioError(f"{label}: the start depth dock.depth + initial.vertical = {start_depth} m is outside "
                            f"[limits.depth_min, limits.seabed_depth]")
    if abs(s.initial["pitch"]) > s.limits["pitch_max"]:
        raise ScenarioError(f"{label}: initial.pitch_deg exceeds limits.pitch_max_deg")
    if s.dof == 3:
        for section, key in (("initial", "lateral"), ("initial", "heading"), ("current", "east")):
            if getattr(s, section)[key] != 0.0:
                raise ScenarioError(f"{label}: {section}.{key} must be 0 with vehicle.dof = 3 (vertical-plane model)")
        if s.dock["heading"] != 0.0:
            raise ScenarioError(f"{label}: dock.heading_deg must be 0 with vehicle.dof = 3 (the plane is x-z)")
    if s.dof == 6 and s.model["equations"] == "printed":
        raise ScenarioError(f"{label}: model.equations = \"printed\" is the 3DOF chapter-2 variant; "
                            "it needs vehicle.dof = 3")
    if s.final_time is not None and not s.time["min"] <= s.final_time <= s.time["max"]:
        raise ScenarioError(f"{label}: time.final = {s.final_time} s is outside [time.min, time.max]")
