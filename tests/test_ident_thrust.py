"""Thrust-stand fits: round trip of a known asymmetric law, t-intervals, malformed data, variant files."""

import numpy as np
import pytest
from scipy import stats

import auvsym
from auvsym.ident.thrust import ThrustStandError, fit_thrust, fit_thrust_file, read_thrust_csv
from auvsym.ident.variant import confidence_from_ci

K_DOWN, K_UP = 3.4e-7, 2.7e-7  # asymmetric CTT law [N/RPM^2]


def stand_data(seed=0, sigma=0.05, points=25):
    rng = np.random.default_rng(seed)
    rpm = np.concatenate([np.linspace(500, 5000, points), -np.linspace(500, 5000, points)])
    rng.shuffle(rpm)  # a stand may sweep in any order
    force = np.where(rpm > 0, K_DOWN * rpm**2, -K_UP * rpm**2) + sigma * rng.standard_normal(rpm.size)
    return rpm, force


def write_csv(path, rows, header="rpm,force"):
    path.write_text(header + "\n" + "\n".join(",".join(str(v) for v in row) for row in rows) + "\n")
    return path


def test_asymmetric_ctt_law_round_trip():
    fit = fit_thrust(*stand_data(), law="ctt_vertical")
    values = {b.key: b for b in fit.branches}
    assert values["k_down"].value == pytest.approx(K_DOWN, rel=0.01)
    assert values["k_up"].value == pytest.approx(K_UP, rel=0.01)
    assert values["k_down"].ci95[0] < K_DOWN < values["k_down"].ci95[1]
    assert values["k_up"].ci95[0] < K_UP < values["k_up"].ci95[1]
    assert values["k_down"].value > values["k_up"].value  # the asymmetry survives
    assert np.sqrt(np.mean(fit.residuals**2)) == pytest.approx(0.05, rel=0.3)


def test_interval_matches_hand_computed_least_squares():
    rpm = np.array([1000.0, 2000.0, 3000.0, 4000.0])
    force = np.array([0.35, 1.25, 2.95, 5.15])
    fit = fit_thrust(rpm, force, law="propeller")
    phi = rpm * np.abs(rpm)
    c = phi @ force / (phi @ phi)
    se = np.sqrt(np.sum((force - c * phi) ** 2) / 3 / (phi @ phi))
    branch = fit.branches[0]
    assert branch.value == pytest.approx(c)
    assert branch.std_error == pytest.approx(se)
    assert branch.half_width == pytest.approx(stats.t.ppf(0.975, 3) * se)


def test_coverage_of_the_confidence_interval():
    inside = 0
    for seed in range(200):
        fit = fit_thrust(*stand_data(seed=seed, sigma=0.3, points=6), law="ctt_vertical")
        low, high = fit.branches[0].ci95
        inside += low < K_DOWN < high
    assert 0.90 <= inside / 200 <= 0.99  # nominal 95 %


def test_horizontal_law_is_symmetric_in_n():
    rpm = np.array([-4000.0, -2000.0, -1000.0, 1000.0, 2000.0, 4000.0])
    fit = fit_thrust(rpm, 3e-7 * rpm * np.abs(rpm), law="ctt_horizontal")
    assert fit.branches[0].value == pytest.approx(3e-7)
    assert fit.predict([-3000.0])[0] == pytest.approx(-3e-7 * 9e6)


@pytest.mark.parametrize("rpm, message", [
    (np.linspace(500, 5000, 10), "no rows with negative rpm"),
    (-np.linspace(500, 5000, 10), "no rows with positive rpm"),
    (np.array([1000.0, 2000.0, -1000.0, -2000.0, -3000.0]), "k_down needs at least 3 rows with rpm > 0, got 2"),
])
def test_one_direction_missing_or_too_few_points(rpm, message):
    force = np.where(rpm > 0, K_DOWN, -K_UP) * rpm**2
    with pytest.raises(ThrustStandError, match=message):
        fit_thrust(rpm, force, law="ctt_vertical")


def test_wrong_force_sign_is_reported():
    rpm, force = stand_data()
    with pytest.raises(ThrustStandError, match="force sign does not match"):
        fit_thrust(rpm, -force, law="ctt_vertical")


def test_csv_errors_name_row_and_column(tmp_path):
    good = [(1000, 0.3), (2000, 1.3), (3000, 2.9)]
    path = write_csv(tmp_path / "nan.csv", good + [(4000, "nan")])
    with pytest.raises(ThrustStandError, match=r"row 5, column 'force': not finite"):
        read_thrust_csv(path)
    path = write_csv(tmp_path / "text.csv", [(1000, 0.3), ("fast", 1.0)])
    with pytest.raises(ThrustStandError, match=r"row 3, column 'rpm': not a number"):
        read_thrust_csv(path)
    path = write_csv(tmp_path / "cols.csv", good, header="rpm,thrust")
    with pytest.raises(ThrustStandError, match="missing column 'force'"):
        read_thrust_csv(path)
    with pytest.raises(ThrustStandError, match="unknown law"):
        fit_thrust_file(write_csv(tmp_path / "ok.csv", good), law="jet")
    # A logged sweep: its time stamps must increase (RPM order is free).
    sweep = tmp_path / "sweep.csv"
    sweep.write_text("time,rpm,force\n0,3000,2.9\n1,1000,0.3\n\n1,2000,1.3\n")
    with pytest.raises(ThrustStandError, match=r"row 5, column 'time': 1 s is not after 1 s"):
        read_thrust_csv(sweep)
    sweep.write_text("time,rpm,force\n0,3000,2.9\n1,1000,0.3\n2,2000,1.3\n")
    rpm, force = read_thrust_csv(sweep)
    np.testing.assert_array_equal(rpm, [3000, 1000, 2000])
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"rpm,force\n\xff\xfe\x00\n")
    with pytest.raises(ThrustStandError, match="not a CSV text file"):
        read_thrust_csv(binary)


def test_confidence_levels_from_relative_ci():
    assert confidence_from_ci(1.0, 0.01) == "high"
    assert confidence_from_ci(-1.0, 0.1) == "medium"
    assert confidence_from_ci(1.0, 0.4) == "low"
    assert confidence_from_ci(1.0, 2.0) == "placeholder"


def test_written_variant_loads_with_fitted_values(tmp_path):
    rpm, force = stand_data()
    data = write_csv(tmp_path / "futek.csv", zip(rpm, force, strict=True))
    fit = fit_thrust_file(data, law="ctt_vertical")
    from auvsym.ident.variant import write_variant
    vehicle = write_variant(tmp_path / "fitted.toml", "remus100_cavr", fit.entries())
    assert vehicle["k_down"] == pytest.approx(fit.values["k_down"])
    assert vehicle["k_up"] == pytest.approx(fit.values["k_up"])
    assert "futek.csv" in vehicle.entries["k_down"].source
    assert vehicle.entries["k_down"].confidence == fit.branches[0].confidence == "high"
    base = auvsym.load_vehicle("remus100_cavr")
    assert vehicle["Zww"] == base["Zww"]  # everything else from the base
    assert "base = \"remus100_cavr\"" in (tmp_path / "fitted.toml").read_text()
    fit.plot(tmp_path / "fit.png")
    assert (tmp_path / "fit.png").read_bytes()[:4] == b"\x89PNG"
