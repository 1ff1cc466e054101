# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 4 · Docking a REMUS, not a point: the hull in the funnel, with cross-tunnel thrusters
#
# The bundled `default` scenario: the CAVR REMUS 100 (6DOF, tunnel thrust falling with speed) starts
# 40 m behind the dock, 8 m to port, 3 m above it, 20 deg off the dock axis at 1.5 m/s, and must enter a
# 19 deg / 0.25 m funnel at no more than 0.3 m/s. The `ocp` package poses it as a free-final-time optimal
# control problem (multiple shooting on the generated model, actuator rates as controls) in which the
# whole hull (points from bow to stern with the hull's radius) stays inside the funnel and its dock, the
# heading, pitch and lateral speed stay in a corridor that narrows to the dock, and the plan uses at
# most 85 % of every actuator limit. It is solved by the robust path `auvsym dock` takes
# (`ocp.plan.plan`), then verified the way it would be flown: re-simulated with an accurate integrator,
# and tracked in closed loop by a time-varying LQR with all of each limit. A small Monte-Carlo study
# perturbs the start, the current and the vehicle's coefficients.

# %%
import math
import os

import matplotlib

if not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")
import matplotlib.pyplot  # noqa: F401  (in Jupyter: activates the inline display of the figures returned below)
import numpy as np

from auvsym.ocp import load_scenario
from auvsym.ocp.feasibility import physical_limits
from auvsym.ocp.mpc import run_mpc
from auvsym.ocp.plan import plan
from auvsym.ocp.plots import alignment_figure, funnel_figure
from auvsym.ocp.study import StudyOptions, run_study
from auvsym.ocp.verify import (
    defects,
    describe_saturation,
    make_truth,
    plan_path,
    plan_report,
    saturation,
    track_tvlqr,
)

# CI sets AUVSYM_NOTEBOOK_HORIZON to shorten the notebooks: a closer start (the default scenario is solved
# end to end by the quick-start test) and one study run from a smaller start box.
SHORT = "AUVSYM_NOTEBOOK_HORIZON" in os.environ
RUNS = 1 if SHORT else 8
OPTIONS = (StudyOptions(range=(20.0, 30.0), bearing_deg=20.0, heading_deg=20.0, depth_offset=2.0,
                        current_speed=0.05) if SHORT else StudyOptions())

scenario = load_scenario("default")
if SHORT:
    scenario = scenario.with_changes(initial={"along": -25.0, "lateral": -3.0, "vertical": -1.0})
print(scenario.description)

# %% [markdown]
# ## Solve

# %%
result = plan(scenario)
print(result.message())
problem, solution = result.problem, result.solution
print(f"{problem.transcription}, N = {problem.N} (sized by the approach): final time {solution.T:.2f} s, "
      f"propulsion energy {solution.energy:.0f} J, max constraint violation {solution.max_violation:.1e}")
assert result.verdict == "solved"
print(f"re-simulation (CVODES, rtol 1e-10): largest defect per interval {defects(problem, solution).max():.2e}")
planned = plan_report(problem, solution)
print("plan:", planned.summary())
assert planned.clearance >= 0

# %% [markdown]
# ## Closed-loop verification
# The plan is flown on the model by a TVLQR around it (feedback four times per interval; actuators that
# stop at their full limits, range and rate, inside every step). Replaying the planned actuator rates
# open loop (zero gains) shows why the verification must be closed loop: small integration differences
# grow on the unstable sway-yaw mode, and the hull goes through the wall.

# %%
closed = track_tvlqr(problem, solution)
print("TVLQR closed loop at the dock plane:", closed.summary())
print("                                    ", closed.path.summary())
open_loop = track_tvlqr(problem, solution, gains=np.zeros((problem.N, problem.dyn.na, problem.dyn.nX)))
print("open-loop replay at the dock plane: ", open_loop.summary())
assert closed.captured

# %% [markdown]
# ## The hull in the funnel
# Top and side views of the funnel (its wall as a 1 m band) and the dock's tube past the dock plane, with
# the hull's outline at six instants: the bow enters the tube before the centre of buoyancy reaches the
# dock plane, so the vehicle must be aligned with the axis well before it.

# %%
t_plan, X_plan = plan_path(problem, solution)
paths = [(t_plan, X_plan, "b-", "plan"), (closed.t, closed.X, "r--", "closed loop (TVLQR)")]
funnel_figure(problem, paths)

# %% [markdown]
# Alignment against the distance to the dock plane: the offsets with the wall's inner offset by the hull's
# radius (where the hull's axis may be), and the heading error, pitch and lateral speed with the corridor.

# %%
alignment_figure(problem, paths)

# %% [markdown]
# ## The actuators
# The fins lose authority as the vehicle slows for the entry and the tunnel thrusters take over near the
# dock. On the seed-faithful vehicle a negative stern plane pushes the positively buoyant hull down
# (notebook 3: with M_PB = 50 N m the fin's direct force wins over the pitch it causes), so the stern
# plane rides its planning limit (85 % of 13.6 deg) for much of the approach, leaving the rest to the
# tracking controller.

# %%
dyn = problem.dyn
print("plan at its planning limits:", describe_saturation(saturation(problem, t_plan, X_plan, plan=True), solution.T))
print("closed loop at the full limits:", describe_saturation(closed.saturated, closed.time))
u_speed = solution.X[:, problem.index("u")]
slow = u_speed < 0.6
print(f"{'actuator':11s} {'mean above 0.6 m/s':>18s} {'mean below':>11s}")
for j, name in enumerate(dyn.actuator_names):
    value = dyn.actuator_scale[j] * solution.X[:, dyn.nx + j]
    value = np.degrees(value) if name.startswith("delta") else value
    unit = "deg" if name.startswith("delta") else "RPM"
    print(f"{name:11s} {value[~slow].mean():14.1f} {unit:3s} {value[slow].mean():7.1f} {unit:3s}")

# %% [markdown]
# ## What a cross current allows
# The hull's sway drag is large (|Y_vv| = 2850 kg/m): at the dock plane, where the vehicle is slow, on
# the axis and aligned with it, the two horizontal tunnel thrusters (2 x 8 N static, less at speed) can
# hold it against a cross current of only a few centimetres per second. The physical checks
# (`ocp.feasibility`) say so before anything is solved:

# %%
for cross in (0.05, 0.1, 0.2):
    reasons = physical_limits(problem, np.array([0.0, cross, 0.0]))
    print(f"{cross:.2f} m/s across the axis: {'possible' if not reasons else reasons[0]}")

# %% [markdown]
# ## MPC through a current the plan did not know
# A 0.05 m/s beam current (east, across the dock axis) that the plan did not include and that the
# controller is not told: the real-time MPC (`ocp/realtime.py`) estimates it from the measured motion (an
# extended Kalman filter on the plant model, `ocp/estimation.py`) and re-plans once a second with one QP
# (HPIPM) on the compiled stage Jacobians, falling back to a soft-constrained IPOPT re-solve when the QP fails.

# %%
plant = make_truth(problem, current=[0.0, 0.05, 0.0])
drifting = track_tvlqr(problem, solution, plant)
mpc, replan_times, _, resolved = run_mpc(problem, solution, plant, period=1.0, real_time=True)
print(f"TVLQR only:       {drifting.summary()}; {drifting.path.summary()}")
print(f"real-time MPC:    {mpc.summary()}; {mpc.path.summary()}")
print(f"current estimated at the last re-plan: {np.round(mpc.current_estimates[-1], 3)} m/s (true: [0, 0.05, 0])")
print(f"{len(replan_times)} re-plans, median {np.median(replan_times) * 1e3:.1f} ms, "
      f"{sum(resolved)} fell back to an IPOPT re-solve")

# %% [markdown]
# ## Monte-Carlo capture study
# Each run draws a start (by default 20-60 m out, up to 60 deg off the axis, up to 45 deg heading error,
# 5 m depth offset, 0.5-2 m/s), a 0.2 m/s current from a random direction (known to the planner) and a
# plant whose coefficients are perturbed according to their confidence in the vehicle table. A run whose
# cross current no plan can hold is refused before solving (and counts as a miss); the others are planned
# on the nominal model and flown by TVLQR on the perturbed one (by the re-planning MPC when they stray
# more than 1 m from the plan or the hull touches the wall). Captured: the hull never crossed the wall,
# and inside the mouth, aligned and slow enough at the dock plane.

# %%
study = run_study(scenario, runs=RUNS, seed=0, options=OPTIONS)
print(study.summary())
print(f"{'run':>3s} {'range [m]':>9s} {'bearing':>8s} {'verdict':>16s} {'captured':>8s} {'clearance [cm]':>14s} "
      f"{'heading in funnel':>17s}")
for case in study.cases:
    print(f"{case['index']:3d} {case['range']:9.1f} {math.degrees(case['bearing']):8.1f} {case['verdict']:>16s} "
          f"{case['captured']!s:>8s} {case['clearance'] * 100:14.1f} {math.degrees(case['heading_inside']):17.1f}")
