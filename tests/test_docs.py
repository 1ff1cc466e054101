"""Model documentation generated from the Model: complete, traceable, and failing loudly when stale."""

import re

import pytest

import auvsym
from auvsym import docs
from auvsym.cli import main
from auvsym.model import ModelTerm


@pytest.mark.parametrize("options", [dict(dof=6), dict(dof=3), dict(dof=6, roll="free"), dict(dof=3, inputs="both")])
def test_every_parameter_and_reference_is_documented(cavr, options):
    model = auvsym.build_model(cavr, **options)
    text = docs.model_documentation(model)
    parameter_rows = set(re.findall(r"^\| `(\w+)` \| \$", text, flags=re.M))
    assert parameter_rows == set(model.param_names)
    for term in model.terms:
        assert term.reference.replace("|", r"\|") in text
        assert docs.builder_of(term, model.dof) in text
    rows = {line.split("|")[1].strip(): line for line in text.splitlines() if re.match(r"^\| `\w+` \| \$", line)}
    for key in model.param_names:
        entry = cavr.entries[key]
        assert f"| {entry.value:.6g} | {entry.units} | {entry.confidence}" in rows[f"`{key}`"], key
    # One table row per term (plus the header rows of each equation table).
    kinds = r"^\| (hydro|added|rigid|propeller|CTT|external)"
    term_rows = [line for line in text.splitlines() if re.match(kinds, line)]
    assert len(term_rows) == len(model.terms)


def test_derived_entries_show_their_formula(model6):
    text = docs.model_documentation(model6)
    assert "Xuu = -1/2 rho Cd Af (seed eq. 2.18)" in text


def test_code_locations_exist_and_stale_tables_fail(model3):
    for term in model3.terms:
        location = docs.builder_of(term, 3)
        path, line = re.search(r"\((\S+\.py):(\d+)\)", location).groups()
        assert int(line) > 0 and path.startswith("auvsym/")
    with pytest.raises(KeyError, match="no entry in auvsym.docs.BUILDERS"):
        docs.builder_of(ModelTerm("surge", "magic", model3.terms[0].expression, "nowhere"), 3)


def test_cli_docs(tmp_path, capsys):
    out = tmp_path / "model.md"
    assert main(["docs", "remus100_cavr", "--dof", "3", "--out", str(out)]) == 0
    text = out.read_text()
    assert text.startswith("# REMUS 100") and "## Mass matrix" in text and "Taylor eq. 2.12" in text
    assert main(["docs", "no_such_vehicle"]) == 2
    assert "no bundled vehicle" in capsys.readouterr().err
