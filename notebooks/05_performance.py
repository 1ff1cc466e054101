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
# # 5 · Performance: generated C against plain numpy
#
# `auvsym.codegen.generate(model)` writes the right-hand side, its Jacobians and an RK4 rollout as C
# (CasADi code generation), compiles it once into a hash-keyed cache and binds it for cheap calls. The
# baseline is the same SymPy equations in plain numpy (`sympy.lambdify` with common sub-expressions,
# the constant mass matrix inverted once, an RK4 loop in Python, Jacobians by central differences:
# `auvsym.codegen.benchmark.NumpyModel`). Every ratio below is measured in this notebook, on this
# machine, in this run; the numbers are best-of-several so that other jobs on the machine inflate them
# less. Both sides are first checked to compute the same thing.

# %%
import os
import time

import matplotlib

if not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")
import casadi as ca
import matplotlib.pyplot as plt
import numpy as np

import auvsym
from auvsym.codegen import generate
from auvsym.codegen.benchmark import NumpyModel

HORIZON = float(os.environ.get("AUVSYM_NOTEBOOK_HORIZON", "1000"))  # [s] of the rollout; CI uses a shorter one
DT = 0.01  # [s] RK4 step
REPEATS = 5


def best_time(function, repeats=REPEATS):
    """Smallest wall time of ``repeats`` calls [s]."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


model = auvsym.build_model(auvsym.load_vehicle("remus100_cavr"), dof=6)
start = time.perf_counter()
compiled = generate(model)
print(f"generate + load: {time.perf_counter() - start:.2f} s ({compiled})")
start = time.perf_counter()
baseline = NumpyModel(model)
print(f"numpy baseline (lambdify): {time.perf_counter() - start:.2f} s")

# %% [markdown]
# ## Same answers
# Random states around cruise (1.5 m/s, 1500 RPM, small attitudes and rates, all actuators moving).

# %%
rng = np.random.default_rng(1)
n_points = 200
n_x, n_u = len(model.state_names), len(model.input_names)
X = rng.uniform(-0.3, 0.3, size=(n_points, n_x))
X[:, model.state_index("u")] += 1.5
U = np.zeros((n_points, n_u))
U[:, model.input_index("n_prop")] = rng.uniform(1000, 2000, n_points)
for name, scale in (("delta_s", 0.2), ("delta_r", 0.2), ("n_vctt_fwd", 3000), ("n_vctt_aft", 3000),
                    ("n_hctt_fwd", 3000), ("n_hctt_aft", 3000), ("current_x", 0.2), ("current_y", 0.2)):
    U[:, model.input_index(name)] = rng.uniform(-scale, scale, n_points)
rhs_c = np.array([compiled.ode(x, u) for x, u in zip(X, U, strict=True)])
rhs_np = np.array([baseline.rhs(x, u) for x, u in zip(X, U, strict=True)])
rhs_error = np.abs(rhs_c - rhs_np).max() / np.abs(rhs_np).max()
A_c, B_c = compiled.jacobians(X[0], U[0])
A_fd, B_fd = baseline.jacobians(X[0], U[0])
jac_error = max(np.abs(A_c - A_fd).max() / np.abs(A_c).max(), np.abs(B_c - B_fd).max() / np.abs(B_c).max())
print(f"RHS: largest relative difference {rhs_error:.1e}; Jacobians (exact AD vs central differences): {jac_error:.1e}")
assert rhs_error < 1e-12 and jac_error < 1e-5

# %% [markdown]
# ## Right-hand side
# Three ways to evaluate f(x, u, p): one point per Python call through the bound buffers of the compiled
# library, 1000 points in one call (the generated function mapped over the points by CasADi, compiled,
# called through bound numpy buffers: the cost of the C itself), and the numpy baseline, one point per call.

# %%
from auvsym.codegen import compile_function

batch = 1000
Xb = np.ascontiguousarray(np.tile(X, (batch // n_points, 1)))  # row k is point k: CasADi's column k
Ub = np.ascontiguousarray(np.tile(U, (batch // n_points, 1)))
p = model.param_values()
mapped_ode = compile_function(compiled.source.functions["ode"].map("ode_batch", "serial", batch, [2], []))
rhs_batch = np.zeros((batch, n_x))
mapped_buffer, mapped_call = mapped_ode.buffer()
for i, array in enumerate((Xb, Ub, p)):
    mapped_buffer.set_arg(i, memoryview(array))
mapped_buffer.set_res(0, memoryview(rhs_batch))
mapped_call()
assert np.allclose(rhs_batch[:n_points], rhs_c, rtol=1e-14, atol=1e-14)
times = {
    "RHS, C, one call per point": best_time(lambda: [compiled.ode(x, u) for x, u in zip(Xb, Ub, strict=True)]) / batch,
    f"RHS, C, {batch} points per call": best_time(mapped_call, 20 * REPEATS) / batch,
    "RHS, numpy": best_time(lambda: [baseline.rhs(x, u) for x, u in zip(X, U, strict=True)], 2) / n_points,
}
for label, seconds in times.items():
    print(f"{label:34s} {seconds * 1e6:9.3f} us per evaluation")

# %% [markdown]
# ## A 1000 s rollout at dt = 0.01 s
# The compiled rollout runs all 100,000 RK4 steps in one C call. The numpy loop is timed over at most
# 2000 steps and scaled (its cost is linear in the steps); both trajectories are compared over those.

# %%
steps = int(round(HORIZON / DT))
baseline_steps = min(steps, 2000)
x0 = X[0].copy()
U_roll = np.tile(U[0], (steps, 1))
X_c = compiled.rollout(x0, U_roll, dt=DT)
X_np = baseline.rollout(x0, U_roll[:baseline_steps], DT)
roll_error = np.abs(X_c[: baseline_steps + 1] - X_np).max()
print(f"{steps} steps ({HORIZON:g} s); largest state difference over the first {baseline_steps} steps: "
      f"{roll_error:.1e}")
assert roll_error < 1e-9
times[f"{HORIZON:g} s rollout, C"] = best_time(lambda: compiled.rollout(x0, U_roll, dt=DT))
times[f"{HORIZON:g} s rollout, numpy"] = (best_time(lambda: baseline.rollout(x0, U_roll[:baseline_steps], DT), 1)
                                         * steps / baseline_steps)
for label in list(times)[-2:]:
    print(f"{label:34s} {times[label] * 1e3:10.2f} ms")

# %% [markdown]
# ## Jacobians (A, B)
# Exact, from CasADi's algorithmic differentiation in the generated C, against central differences
# of the numpy right-hand side (2 (n_x + n_u) = 44 evaluations per Jacobian pair).

# %%
times["Jacobians, C"] = best_time(lambda: [compiled.jacobians(x, u) for x, u in zip(Xb, Ub, strict=True)]) / batch
times["Jacobians, numpy differences"] = best_time(
    lambda: [baseline.jacobians(x, u) for x, u in zip(X[:20], U[:20], strict=True)], 2) / 20
for label in list(times)[-2:]:
    print(f"{label:34s} {times[label] * 1e6:10.2f} us per pair")

# %% [markdown]
# ## Ratios
# numpy time / compiled time, all from this run.

# %%
ratios = {
    "RHS (one call per point)": times["RHS, numpy"] / times["RHS, C, one call per point"],
    f"RHS ({batch} points per call)": times["RHS, numpy"] / times[f"RHS, C, {batch} points per call"],
    f"rollout ({HORIZON:g} s)": times[f"{HORIZON:g} s rollout, numpy"] / times[f"{HORIZON:g} s rollout, C"],
    "Jacobians": times["Jacobians, numpy differences"] / times["Jacobians, C"],
}
for label, ratio in ratios.items():
    print(f"{label:28s} {ratio:10.0f}x faster in C")
load = ", ".join(f"{v:.1f}" for v in os.getloadavg()) if hasattr(os, "getloadavg") else "unknown"
print(f"CasADi {ca.__version__}, load average {load} on {os.cpu_count()} CPUs")
fig, ax = plt.subplots(figsize=(7, 3.2), layout="constrained")
ax.barh(list(ratios), list(ratios.values()))
ax.set_xscale("log")
ax.set(xlabel="speed-up of the generated C over numpy (log scale)", title="measured in this run")
ax.grid(alpha=0.3, axis="x")
