"""Benchmark: trim + linearisation of the 6DOF model at 100 speeds (target <= 0.5 s).

auvsym path: IPOPT on the CasADi right-hand side (warm-started sweep) and the exact CasADi Jacobians,
mapped over all speeds in one call. Baseline, measured in the same run: the same bounded min-effort
trim with scipy SLSQP on the SymPy/numpy reference right-hand side (finite-difference gradients) and
python-control's finite-difference ``linearize`` of a ``control.nlsys`` of it. The baseline runs on
every 10th speed and is scaled to 100. Run: ``PYTHONPATH=. python benchmarks/bench_linear.py``.
"""

from __future__ import annotations

import time

import control
import numpy as np
from scipy.optimize import minimize

import auvsym
from auvsym.linear import actuator_limits, linear_states, linearize_sweep, trim_sweep
from auvsym.linear.operating_point import _problem

N_SPEEDS = 100
BASELINE_EVERY = 10


def auvsym_path(model, speeds, batch=True):
    start = time.perf_counter()
    ops = trim_sweep(model, speeds, batch=batch)
    mid = time.perf_counter()
    systems = linearize_sweep(model, ops, compiled=False)
    end = time.perf_counter()
    return ops, systems, mid - start, end - mid


def baseline_path(model, speeds):
    """scipy SLSQP trim (same variables, bounds, constraints and objective) + python-control FD linearize."""
    problem = _problem(model, "both", None)
    limits = actuator_limits(model)
    names = model.state_names
    keep = [model.state_index(n) for n in linear_states(model)]
    inputs = [model.input_index(n) for n in model.actuator_names]
    held = problem.rows
    n_s = len(problem.free_states)
    scale = np.array([max(abs(v) for v in limits[model.input_names[i]]) for i in problem.free_inputs])
    power = np.array([4.0 if model.input_names[i].startswith("n_") and model.input_names[i] != "n_prop" else 2.0
                      for i in problem.free_inputs])
    weight = np.array([1e-3 if model.input_names[i] == "n_prop" else 1.0 for i in problem.free_inputs])
    out = []
    for speed in speeds:
        def unpack(z, speed=speed):
            x = np.zeros(len(names))
            x[model.state_index("u")], x[model.state_index("z")] = speed, 10.0
            x[problem.free_states] = z[:n_s]
            u = np.zeros(len(model.input_names))
            u[problem.free_inputs] = z[n_s:]
            return x, u

        def effort(z):
            return float(np.sum(weight * np.abs(z[n_s:] / scale) ** power) + 1e-6 * np.sum(z[:n_s] ** 2))

        def residual(z):
            x, u = unpack(z)
            return model.rhs(x, u)[held]

        z0 = problem.guess(speed)
        lb, ub = problem.lbz.copy(), problem.ubz.copy()
        if speed == 0:
            k = n_s + problem.free_inputs.index(model.input_index("n_prop"))
            lb[k] = ub[k] = 0.0
        sol = minimize(effort, np.clip(z0, lb, ub), method="SLSQP", bounds=list(zip(lb, ub, strict=True)),
                       constraints=[{"type": "eq", "fun": residual}], options={"maxiter": 200, "ftol": 1e-14})
        x0, u0 = unpack(sol.x)

        def update(t, x, u, params, x0=x0):
            xf = x0.copy()
            xf[keep] = x
            uf = np.zeros(len(model.input_names))
            uf[inputs] = u
            return model.rhs(xf, uf)[keep]

        nl = control.nlsys(update, None, states=len(keep), inputs=len(inputs), outputs=len(keep))
        out.append((sol, control.linearize(nl, x0[keep], u0[inputs])))
    return out


def main():
    model = auvsym.build_model(auvsym.load_vehicle("remus100_cavr"), dof=6)
    speeds = np.linspace(0.0, 2.0, N_SPEEDS)
    # First call: builds the IPOPT problems (single and batched) and the CasADi functions (one-time cost).
    t0 = time.perf_counter()
    auvsym_path(model, speeds)
    model.rhs(np.zeros(12), np.zeros(len(model.input_names)))
    setup = time.perf_counter() - t0
    ops, systems, t_trim, t_lin = min((auvsym_path(model, speeds) for _ in range(3)), key=lambda r: r[2] + r[3])
    _, _, s_trim, s_lin = auvsym_path(model, speeds, batch=False)
    print(f"first call (builds the NLPs and CasADi functions, once per model and grid size): {setup:.2f} s")
    print(f"auvsym batched   : trim {t_trim * 1e3:7.1f} ms + linearise {t_lin * 1e3:6.1f} ms = "
          f"{(t_trim + t_lin):.3f} s for {N_SPEEDS} speeds (target <= 0.5 s); "
          f"feasible {sum(op.feasible for op in ops)}/{N_SPEEDS}, max residual {max(op.residual for op in ops):.1e}")
    print(f"auvsym sequential: trim {s_trim * 1e3:7.1f} ms + linearise {s_lin * 1e3:6.1f} ms = "
          f"{(s_trim + s_lin):.3f} s (one warm-started IPOPT solve per speed)")
    sample = speeds[::BASELINE_EVERY]
    t0 = time.perf_counter()
    base = baseline_path(model, sample)
    t_base = (time.perf_counter() - t0) * N_SPEEDS / len(sample)
    ok = sum(sol.success for sol, _ in base)
    errs = [np.max(np.abs(fd.A - systems[k * BASELINE_EVERY].A)) for k, (_, fd) in enumerate(base)]
    print(f"baseline (scipy SLSQP + SymPy rhs + python-control FD linearize): {t_base:.2f} s for {N_SPEEDS} "
          f"speeds (measured on {len(sample)}); converged {ok}/{len(sample)}; max |A - A_fd| {max(errs):.1e}")
    print(f"speed-up: {t_base / (t_trim + t_lin):.0f}x")


if __name__ == "__main__":
    main()
