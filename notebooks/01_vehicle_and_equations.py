# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 1 · The vehicle table and the equations of motion
#
# A vehicle is a TOML table of coefficients, each with its units, source and confidence. `auvsym`
# validates it, derives the coefficients the seed computes from others (`Xuu = -1/2 rho Cd Af`, seed
# eq. 2.18) and builds the symbolic equations of motion from it.

# %%
import auvsym
from auvsym.cli.vehicle import format_table

try:  # rendered LaTeX in Jupyter, plain text elsewhere (CI runs this file as a script)
    from IPython.display import Math, display
except ImportError:  # pragma: no cover - outside Jupyter
    Math, display = str, print

print(auvsym.bundled_vehicles())
vehicle = auvsym.load_vehicle("remus100_cavr")
print(format_table(vehicle, flagged_only=True))

# %% [markdown]
# Every value carries its provenance; derived entries record their formula.

# %%
for key in ("Xuu", "Zuuds", "Muuds", "c_prop", "k_down"):
    entry = vehicle.entries[key]
    print(f"{key:7s} {entry.value:12.5g} {entry.units:11s} {entry.confidence:11s} {entry.formula or entry.source}")

# %% [markdown]
# Overrides make a variant without editing files; derived values follow their inputs.

# %%
variant = vehicle.with_overrides(Cd=0.27)  # Prestero's tow-tank value
print(vehicle["Xuu"], "->", variant["Xuu"], "|", variant.entries["Cd"].source)

# %% [markdown]
# ## The 6DOF equations (roll locked, as in the seed's chapter 5)

# %%
model6 = auvsym.build_model(vehicle, dof=6)
print(model6.state_names)
print(model6.input_names)
for name, tex in model6.latex().items():
    if name in ("surge", "heave", "pitch"):
        display(Math(tex))

# %% [markdown]
# ## From 6DOF to 3DOF
#
# Restricting the 6DOF model to the vertical plane (v = r = 0, psi = 0, no rudder or HCTTs) gives the
# 3DOF model of the seed's chapter 2, state by state.

# %%
import numpy as np

model3 = auvsym.build_model(vehicle, dof=3)
plane = [model6.state_index(n) for n in model3.state_names]
x3 = np.array([1.5, 0.05, 0.02, 0.0, 5.0, 0.1])
u3 = np.zeros(len(model3.input_names))
u3[model3.input_index("n_prop")] = 1500
x6 = np.zeros(12)
x6[plane] = x3
u6 = np.zeros(len(model6.input_names))
for name, value in zip(model3.input_names, u3, strict=True):
    u6[model6.input_index(name)] = value
difference = np.abs(model6.rhs(x6, u6)[plane] - model3.rhs(x3, u3)).max()
print(f"largest difference between the 6DOF model in the plane and the 3DOF model: {difference:.2e}")
assert difference < 1e-12
for name, text in model3.text().items():
    print(f"{name}: {text[:160]}{'...' if len(text) > 160 else ''}")

# %% [markdown]
# ## Where each term comes from
# `auvsym docs` writes, for every term of the Model, the seed equation, the function that builds it and
# the table keys it reads. The first rows of the 3DOF surge equation:

# %%
from auvsym.docs import model_documentation

lines = model_documentation(model3).splitlines()
start = lines.index("### surge")
print("\n".join(lines[start:start + 8]))
