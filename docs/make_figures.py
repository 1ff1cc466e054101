"""Redraw the README's pictures into docs/figures/ from the library itself.

    python docs/make_figures.py

Each picture is the output of the command a user would run (so the README shows what they get),
except the equations, which are rendered here from ``Model.latex()`` with matplotlib's mathtext.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import sympy as sp  # noqa: E402

import auvsym  # noqa: E402
from auvsym.cli import main  # noqa: E402
from auvsym.equations.symbols import latex_names  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "figures"
TERMS_PER_LINE = 4


def equations_figure(path: Path) -> None:
    """The 3DOF equations of the CAVR REMUS: M row . nu_dot = the model's terms, in the order they are built."""
    model = auvsym.build_model(auvsym.load_vehicle("remus100_cavr"), dof=3, current=False)
    equations = model.equations()
    names = latex_names(set(model.states) | set(model.inputs) | set(model.params)
                        | set().union(*(eq.free_symbols for eq in equations.values())))
    lines = []
    for name in ("surge", "heave", "pitch"):
        terms = [t.expression for t in model.terms if t.equation == name and t.expression != 0]
        lines.append(f"$\\mathbf{{{name}}}:\\ {sp.latex(equations[name].lhs, symbol_names=names)} =$")
        for start in range(0, len(terms), TERMS_PER_LINE):
            chunk = " + ".join(sp.latex(t, symbol_names=names) for t in terms[start:start + TERMS_PER_LINE])
            lines.append(f"$\\quad {'+ ' if start else ''}{chunk}$".replace("+ -", "- "))
    kinematics = ",\\quad ".join(sp.latex(equations[k], symbol_names=names) for k in ("x", "z", "theta"))
    lines.append(f"$\\mathbf{{kinematics}}:\\ {kinematics}$")
    fig = plt.figure(figsize=(13, 0.42 * len(lines) + 0.4))
    for i, line in enumerate(lines):
        # mathtext has no \left| ... \right|; plain bars read the same.
        fig.text(0.01, 1 - (i + 0.8) / (len(lines) + 0.5), line.replace(r"\left|{", r"|{").replace(r"}\right|", "}|"),
                 fontsize=11)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main_figures() -> None:
    FIGURES.mkdir(parents=True, exist_ok=True)
    equations_figure(FIGURES / "equations.png")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        main(["simulate", str(ROOT / "examples" / "missions" / "depth_change_ctt.toml"), "--plot", str(tmp / "sim"),
              "--out", str(tmp / "run.csv")])
        shutil.copy(tmp / "sim" / "motion.png", FIGURES / "mission.png")
        main(["linearize", "remus100_cavr", "--speeds", "0.1:2:0.1", "--plot", str(tmp / "lin"),
              "--out", str(tmp / "lin.npz")])
        shutil.copy(tmp / "lin" / "authority.png", FIGURES / "authority.png")
        main(["dock", "--plot", str(tmp / "dock")])
        shutil.copy(tmp / "dock" / "path3d.png", FIGURES / "docking.png")


if __name__ == "__main__":
    main_figures()
