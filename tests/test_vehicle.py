"""Vehicle tables: the seed's surviving numbers, provenance, derived entries, units and validation."""

import math
import textwrap
import tomllib
from pathlib import Path

import numpy as np
import pytest

import auvsym
from auvsym.schema import CONFIDENCE_LEVELS, schema
from auvsym.units import convert
from auvsym.vehicle import mass_matrix

REFERENCE = Path(__file__).resolve().parent / "data" / "remus100_coefficients.toml"


def test_seed_survivors(cavr):
    assert cavr["Zuuds"] == pytest.approx(-21.37, abs=0.005)
    assert cavr["Xuu"] == pytest.approx(-0.5 * 1030 * 0.85 * 0.0285)
    assert cavr["Cd"] == 0.85
    assert cavr["M_PB"] == 50
    assert cavr["m"] == 52.5 and cavr["L"] == 2.26
    assert cavr["zg"] == pytest.approx(0.0196)
    assert (cavr["vctt_Kp"], cavr["vctt_Ki"], cavr["vctt_Kd"]) == (800, 2.5, 15.1)
    assert cavr["n_prop_range"] == (0.0, 2000.0)
    assert cavr["rudder_max"] == pytest.approx(math.radians(13.6))


def test_derived_entry_follows_its_inputs(cavr):
    heavier_drag = auvsym.load_vehicle("remus100_cavr", Cd=1.0)
    assert heavier_drag["Xuu"] == pytest.approx(-0.5 * 1030 * 1.0 * 0.0285)
    assert "Cd" in heavier_drag.entries["Xuu"].formula
    assert heavier_drag.entries["Cd"].source.startswith("user override")
    # An explicit override of the derived value wins over the formula.
    assert cavr.with_overrides(Xuu=-20.0)["Xuu"] == -20.0
    # Changing the fin arm moves both fin terms of the pitch equation.
    with pytest.warns(auvsym.VehicleWarning, match="does not move Yur"):  # seed-faithful literals stay put
        longer = cavr.with_overrides(x_finpost=-1.2)
    assert longer["Muuds"] == pytest.approx(1030 * 3.12 * 0.00665 * -1.2)
    assert longer["Mww"] == pytest.approx(-1.2 * 3.75)


def test_values_match_the_reference_table(cavr):
    reference = tomllib.loads(REFERENCE.read_text())["params"]
    for key, entry in cavr.entries.items():
        if key not in reference or entry.spec.kind == "range" or key in ("rudder_max", "stern_max"):
            continue
        # Derived entries recompute what the reference rounded; the others are copied exactly.
        tolerance = 1e-2 if entry.formula else 1e-12
        assert entry.value == pytest.approx(reference[key]["value"], rel=tolerance, abs=1e-12), key
        assert entry.confidence == reference[key]["confidence"], key


def test_every_entry_has_provenance_and_schema_units():
    for name in auvsym.bundled_vehicles():
        vehicle = auvsym.load_vehicle(name)
        for key, entry in vehicle.entries.items():
            assert entry.units == schema()[key].units, (name, key)
            assert entry.source and entry.confidence in CONFIDENCE_LEVELS, (name, key)
            # The schema's units are real units with the dimension of the key.
            convert(1.0, entry.units, entry.units.replace("-", "dimensionless") if entry.units == "-" else entry.units)


def test_units_are_converted_at_load(tmp_path):
    path = _variant(tmp_path, """
        [limits.rudder_max]
        value = 0.2
        units = "rad"
        source = "test"
        confidence = "high"
        [mass.m]
        value = 52500.0
        units = "g"
        source = "test"
        confidence = "high"
    """)
    vehicle = auvsym.load_vehicle(path)
    assert vehicle["rudder_max"] == 0.2
    assert vehicle["m"] == pytest.approx(52.5)


def test_conversions_without_pint_are_pints_bit_for_bit():
    # the factors auvsym.units applies without importing pint are pint's conversions, to the last bit
    from auvsym.units import _EXACT_FACTORS, _registry

    values = np.r_[np.random.default_rng(0).uniform(-720, 720, 500), np.arange(-360, 361), 0.5, 1e-300, 7]
    for (source, target) in _EXACT_FACTORS:
        for value in values:
            expected = float(_registry().Quantity(float(value), source).to(target).magnitude)
            assert convert(float(value), source, target) == expected, (source, target, value)
    assert convert(30, "deg", "rad") == float(_registry().Quantity(30, "deg").to("rad").magnitude)


def test_consistent_variant_differs_where_the_reference_says(cavr):
    alt = auvsym.load_vehicle("remus100_cavr_consistent")
    assert alt["Yuudr"] == pytest.approx(-cavr["Zuuds"])
    assert alt["Nrdot"] == alt["Mqdot"] == cavr["Mqdot"]
    assert alt["Nvv"] == pytest.approx(-cavr["Mww"]) and alt["Nvv"] > 0
    changed = {k for k in cavr.entries if cavr[k] != alt[k]}
    assert changed == {"Yuudr", "Yrr", "Zqq", "Zuq", "Muq", "Nuudr", "Nrdot", "Nvv"}


def test_prestero_vehicle(prestero):
    assert prestero["m"] == 30.51 and prestero["L"] == pytest.approx(1.33, abs=0.005)
    # Geometry-derived (tests/test_geometry.py compares with his tables): Yvv carries his x10 field adjustment,
    # Mww has the physical sign (aft fins resist w nose-down), thrust balances the measured drag at 1.51 m/s.
    assert prestero["Mww"] < 0 and prestero["Yvv"] == pytest.approx(-1310, rel=0.02)
    assert prestero["c_prop"] * 1500**2 == pytest.approx(-prestero["Xuu"] * 1.51**2)
    assert prestero["Xuu"] == pytest.approx(-0.5 * 1030 * 0.27 * prestero["Af"])
    assert prestero["k_down"] == 0.0


def test_mass_matrix_positive_definite(cavr, prestero):
    for vehicle in (cavr, prestero):
        mass = mass_matrix(vehicle.entries)
        np.testing.assert_allclose(mass, mass.T)
        assert np.linalg.eigvalsh(mass).min() > 0


def test_flags_placeholders(cavr):
    flagged = {e.key for e in cavr.flagged()}
    assert {"k_down", "k_up", "x_ctt_fwd", "dive_Kp", "B", "Iyy"} <= flagged
    assert "Zuuds" not in flagged


# --------------------------------------------------------------------------- validation errors


def _variant(tmp_path, body, base="remus100_cavr", header=None):
    header = header if header is not None else f'[vehicle]\nname = "my_auv"\nbase = "{base}"\n'
    path = tmp_path / "my_auv.toml"
    path.write_text(header + textwrap.dedent(body))
    return path


def _entry(group, key, value, units, extra=""):
    return f'[{group}.{key}]\nvalue = {value}\nunits = "{units}"\nsource = "test"\nconfidence = "high"\n{extra}'


@pytest.mark.parametrize("body, message", [
    (_entry("surge", "Xuuu", -1.0, "kg/m"), "unknown key (did you mean 'Xuu'?)"),
    (_entry("sway", "Xuu", -1.0, "kg/m"), "belongs in [surge], not [sway]"),
    (_entry("surge", "Xuu", '"big"', "kg/m"), "must be a number, got str"),
    (_entry("surge", "Xuu", "nan", "kg/m"), "must be finite"),
    (_entry("surge", "Xuu", "inf", "kg/m"), "must be finite"),
    (_entry("surge", "Xuu", -1.0, "kg"), "do not match the expected 'kg/m'"),
    (_entry("surge", "Xuu", -1.0, "furlongs^^"), "cannot read units"),
    (_entry("mass", "m", -52.5, "kg"), "must be > 0"),
    (_entry("mass", "Iyy", 0.0, "kg m^2"), "must be > 0"),
    (_entry("propeller", "n_prop_range", "[2000.0, 0.0]", "RPM"), "range min 2000 is greater than max 0"),
    (_entry("propeller", "n_prop_range", "[1.0]", "RPM"), "must be a range [min, max]"),
    (_entry("surge", "Xudot", 60.0, "kg"), "not positive definite"),
    (_entry("mass", "zg", 1.5, "m"), "not positive definite"),
    (_entry("surge", "Xuu", -1.0, "kg/m", 'colour = "red"\n'), "unknown field"),
    ('[surge.Xuu]\nvalue = -1.0\nunits = "kg/m"\nconfidence = "high"\n', "surge.Xuu.source: missing required key"),
    ('[surge.Xuu]\nvalue = -1.0\nunits = "kg/m"\nsource = "s"\nconfidence = "sure"\n', "must be one of high"),
    ('[surge.Xuu]\nderived = true\nvalue = 1.0\nunits = "kg/m"\nsource = "s"\nconfidence = "high"\n',
     "either value or derived"),
    ('[propeller.Kprop]\nderived = true\nunits = "N m"\nsource = "s"\nconfidence = "high"\n', "has no formula"),
    ("[surf]\n", "unknown group (did you mean 'surge'?)"),
    ("[surge]\nXuu = 3\n", "must be a table with value"),
])
def test_validation_errors_name_file_key_and_problem(tmp_path, body, message):
    path = _variant(tmp_path, body)
    with pytest.raises(auvsym.VehicleError) as info:
        auvsym.load_vehicle(path)
    assert message in str(info.value)
    assert "my_auv.toml" in str(info.value)


def test_missing_required_key(tmp_path):
    path = _variant(tmp_path, _entry("mass", "m", 30.0, "kg"), header='[vehicle]\nname = "my_auv"\n')
    with pytest.raises(auvsym.VehicleError, match="missing required keys: .*mass.W"):
        auvsym.load_vehicle(path)


def test_bad_toml_and_bad_names(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[vehicle\nname = 1")
    with pytest.raises(auvsym.VehicleError, match="broken.toml: not valid TOML"):
        auvsym.load_vehicle(path)
    path.write_text('[vehicle]\nname = "x); system(\\"rm -rf /\\"); ("\n')
    with pytest.raises(auvsym.VehicleError, match="vehicle.name: must be a letter"):
        auvsym.load_vehicle(path)
    with pytest.raises(auvsym.VehicleError, match="no bundled vehicle or file"):
        auvsym.load_vehicle("remus100_cavrr")


def test_base_cycle_is_reported(tmp_path):
    (tmp_path / "a.toml").write_text('[vehicle]\nname = "a"\nbase = "b.toml"\n')
    (tmp_path / "b.toml").write_text('[vehicle]\nname = "b"\nbase = "a.toml"\n')
    with pytest.raises(auvsym.VehicleError, match="nested 'base'"):
        auvsym.load_vehicle(tmp_path / "a.toml")


def test_override_errors(cavr):
    with pytest.raises(auvsym.VehicleError, match="overrides: Cdd: unknown key .*'Cd'"):
        cavr.with_overrides(Cdd=1.0)
    with pytest.raises(auvsym.VehicleError, match="must be > 0"):
        auvsym.load_vehicle("remus100_cavr", m=-1)
    with pytest.raises(auvsym.VehicleError, match="must be finite"):
        auvsym.load_vehicle("remus100_cavr", B=float("nan"))
