"""Outputs never destroy inputs and fail before the work: every command that writes declares its inputs
and outputs (``auvsym.cli._common.declare_files``), and ``auvsym.cli.main`` checks them all before the
command runs: an output that is an input (after links and relative paths), an existing vehicle file
without ``--force``, an unknown format or a folder that cannot be written is one line naming the user's
path."""

import argparse
import os
from pathlib import Path

import pytest

import auvsym.ident.trajectory
import auvsym.sim
from auvsym import cli

STAND = "rpm,force\n" + "".join(f"{n},{f}\n" for n, f in [(-3000, -2.5), (-2500, -1.7), (-2000, -1.1),
                                                         (1000, 0.35), (2000, 1.4), (3000, 3.2)])
LOG = "time,rpm,depth_cmd,depth\n0,1500,5,5\n1,1500,5,5\n2,1500,5,5\n"
VEHICLE = '[vehicle]\nname = "mine"\ntitle = "mine"\nbase = "remus100_cavr"\n'


def _error(capsys, argv: list[str]) -> str:
    """Run the command line, expect exit code 2 and return its one error line."""
    code = cli.main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.fixture
def files(tmp_path, monkeypatch):
    """A folder with a thrust-stand CSV, a mission log, a mission replaying it and a vehicle file."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "stand.csv").write_text(STAND)
    (tmp_path / "mylog.csv").write_text(LOG)
    (tmp_path / "mission.toml").write_text('[initial]\nspeed = 1.5\ndepth = 5\n[commands]\nlog = "mylog.csv"\n')
    (tmp_path / "mine.toml").write_text(VEHICLE)
    return tmp_path


@pytest.fixture
def no_work(monkeypatch):
    """Replace the expensive part of identify, simulate and dock-study by a recorder that fails the test."""
    calls = []

    def work(*args, **kwargs):
        calls.append(args)
        raise AssertionError("the command started its work before checking its outputs")

    # where the commands import them from when they run
    monkeypatch.setattr(auvsym.ident.trajectory, "identify", work)
    monkeypatch.setattr(auvsym.sim, "simulate", work)
    from auvsym.ocp import study  # ruff takes auvsym.ocp (the folder ocp/) for a third-party package

    monkeypatch.setattr(study, "run_study", work)
    return calls


@pytest.mark.parametrize(("argv", "victim", "label"), [
    (["identify", "mylog.csv", "--params", "Zww", "--out", "mylog.csv"], "mylog.csv", "input LOG"),
    (["fit-thrust", "stand.csv", "--law", "ctt_vertical", "--out", "stand.csv"], "stand.csv", "input DATA"),
    (["fit-thrust", "stand.csv", "--law", "ctt_vertical", "--vehicle", "mine.toml", "--out", "mine.toml", "--force"],
     "mine.toml", "input --vehicle"),
    (["identify", "mylog.csv", "--params", "Zww", "--vehicle", "mine.toml", "--out", "mine.toml", "--force"],
     "mine.toml", "input --vehicle"),
    (["equations", "mine.toml", "--out", "mine.toml"], "mine.toml", "input NAME"),
    (["docs", "mine.toml", "--out", "mine.toml"], "mine.toml", "input NAME"),
    (["simulate", "mission.toml", "--out", "mylog.csv"], "mylog.csv", "mission's log"),
    (["simulate", "mission.toml", "--out", "mission.toml"], "mission.toml", "input MISSION"),
    (["vehicle", "new", "other", "--base", "mine.toml", "--out", "mine.toml", "--force"], "mine.toml", "input --base"),
])
def test_an_output_that_is_an_input_is_refused_before_the_work(files, capsys, no_work, argv, victim, label):
    before = (files / victim).read_bytes()
    err = _error(capsys, argv)
    assert f"--out {victim} is the same file as the {label} ({victim})" in err
    assert (files / victim).read_bytes() == before and not no_work


@pytest.mark.parametrize("spelling", ["relative", "symlink", "hardlink", "absolute"])
def test_the_same_file_is_found_through_links_and_relative_paths(files, capsys, no_work, spelling):
    (files / "sub").mkdir()
    out = {"relative": "sub/../mylog.csv", "absolute": str(files / "mylog.csv"), "symlink": "sub/link.csv",
           "hardlink": "sub/hard.csv"}[spelling]
    if spelling == "symlink":
        os.symlink(files / "mylog.csv", files / out)
    elif spelling == "hardlink":
        os.link(files / "mylog.csv", files / out)
    err = _error(capsys, ["identify", "mylog.csv", "--params", "Zww", "--out", out, "--force"])
    assert f"--out {out} is the same file as the input LOG (mylog.csv)" in err
    assert (files / "mylog.csv").read_text() == LOG and not no_work


def test_an_existing_vehicle_file_is_replaced_only_with_force(files, capsys):
    argv = ["fit-thrust", "stand.csv", "--law", "ctt_vertical", "--out", "fitted.toml"]
    (files / "fitted.toml").write_text(VEHICLE)
    assert "--out fitted.toml exists; choose another file or add --force" in _error(capsys, argv)
    assert (files / "fitted.toml").read_text() == VEHICLE
    assert cli.main([*argv, "--force"]) == 0
    assert "k_down" in (files / "fitted.toml").read_text()


def test_identify_refuses_an_existing_vehicle_file_before_identifying(files, capsys, no_work):
    (files / "fitted.toml").write_text(VEHICLE)
    err = _error(capsys, ["identify", "mylog.csv", "--params", "Zww", "--out", "fitted.toml"])
    assert "--out fitted.toml exists" in err and not no_work


@pytest.mark.parametrize(("argv", "message"), [
    (["simulate", "mission.toml", "--out", "run.xlsx"], "--out run.xlsx: unknown format; use .csv, .log.csv or .nc"),
    (["simulate", "mission.toml", "--plot", "stand.csv"], "--plot stand.csv is a file, not a folder"),
    (["simulate", "mission.toml", "--out", "stand.csv/run.csv"], "--out stand.csv/run.csv: stand.csv is a file"),
    (["dock-study", "vertical_plane", "--runs", "1", "--out", "stand.csv/x.csv"],
     "--out stand.csv/x.csv: stand.csv is a file, not a folder"),
    (["dock-study", "vertical_plane", "--runs", "1", "--out", "runs.txt"], "--out runs.txt: unknown format; use .csv"),
    (["dock-study", "vertical_plane", "--runs", "1", "--map", "map.pdf"], "--map map.pdf: unknown format; use .png"),
    (["identify", "mylog.csv", "--params", "Zww", "--out", "fitted.json"], "--out fitted.json: unknown format"),
    (["fit-thrust", "stand.csv", "--law", "ctt_vertical", "--plot", "fit.toml"],
     "--plot fit.toml: unknown format; use .png, .pdf or .svg"),
    (["fit-thrust", "stand.csv", "--law", "ctt_vertical", "--out", "fit.png"],
     "--out fit.png: unknown format; use .toml"),
    (["equations", "remus100_cavr", "--out", "eqs.csv"], "--out eqs.csv: unknown format; use .txt or .tex"),
    (["linearize", "remus100_cavr", "--out", "lin.csv"], "--out lin.csv: unknown format; use .npz, .mat or .json"),
    (["generate", "remus100_cavr", "--out", "stand.csv"], "--out stand.csv is a file, not a folder"),
    (["reynolds", "remus100_cavr", "--plot", "sub"], "--plot sub is a folder; give a file name"),
])
def test_bad_outputs_fail_before_the_work_naming_the_users_path(files, capsys, no_work, argv, message):
    (files / "sub").mkdir()
    err = _error(capsys, argv)
    assert message in err and ".tmp" not in err and not no_work


def test_two_outputs_may_not_be_one_file(files, capsys):
    err = _error(capsys, ["linearize", "remus100_cavr", "--out", "lin.npz", "--plot", "sub/../lin.npz"])
    assert "--plot sub/../lin.npz and --out lin.npz are the same file" in err


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_folder_is_refused_before_the_runs(files, capsys, no_work):
    locked = files / "locked"
    locked.mkdir(mode=0o555)
    err = _error(capsys, ["dock-study", "vertical_plane", "--runs", "1", "--out", "locked/x.csv"])
    assert err.endswith("--out locked/x.csv: cannot write in locked (Permission denied)") and not no_work


def _subcommands(parser, prefix=()):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _subcommands(sub, (*prefix, name))
    if prefix:
        yield " ".join(prefix), parser


#: Arguments that name files a command writes; it reads its positional arguments and these options.
_WRITES = {"out", "plot", "map"}
_READ_OPTIONS = {"base", "vehicle", "autopilot", "from_geometry"}
_NOT_FILES = {"vehicle new": {"name"}}  # the name of the vehicle to make


def test_every_command_that_writes_declares_its_files():
    declared = {}
    for command, parser in _subcommands(cli.build_parser()):
        dests = {action.dest for action in parser._actions}
        files = parser.get_default("_files")
        if not dests & _WRITES:
            assert files is None, command
            continue
        assert files is not None, f"{command} writes files but does not declare them"
        assert {output.dest for output, _ in files.outputs} == dests & _WRITES, command
        positional = {action.dest for action in parser._actions if not action.option_strings}
        reads = (positional | dests & _READ_OPTIONS) - _NOT_FILES.get(command, set())
        assert {dest for dest, _ in files.inputs} == reads, command
        declared[command] = sorted(label for _, label in files.outputs)
    assert declared == {
        "vehicle new": ["--out"], "equations": ["--out"], "generate": ["--out"], "simulate": ["--out", "--plot"],
        "linearize": ["--out", "--plot"], "dock": ["--out", "--plot"], "dock-study": ["--map", "--out"],
        "docs": ["--out"], "reynolds": ["--plot"], "fit-thrust": ["--out", "--plot"], "identify": ["--out", "--plot"],
        "tune": ["--out", "--plot"], "export-fmu": ["--out"]}


def test_declaring_an_argument_the_command_lacks_is_a_bug():
    from auvsym.cli._common import Output, declare_files

    parser = argparse.ArgumentParser(prog="probe")
    parser.add_argument("--out")
    with pytest.raises(ValueError, match="'plot' is not one of its arguments"):
        declare_files(parser, outputs=(Output("out"), Output("plot")))
    declare_files(parser, outputs=(Output("out", table=True),))
    assert parser.parse_args(["--force"]).force  # a vehicle-file output gets --force


def test_the_default_output_is_checked_too(files, capsys, no_work):
    (files / "dock_study.csv").mkdir()  # where dock-study writes without --out
    assert "--out dock_study.csv is a folder" in _error(capsys, ["dock-study", "vertical_plane", "--runs", "1"])
    (files / "mine.toml").write_text(VEHICLE)
    assert "--out mine.toml exists" in _error(capsys, ["vehicle", "new", "mine"])
    assert Path("mine.toml").read_text() == VEHICLE
