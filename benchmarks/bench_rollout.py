"""Benchmark: the model's shared rollout on the three kinds of use it serves.

1. a 1000 s log at 10 Hz replayed open loop (``auvsym.ident.simulate.rollout``): uniform sample
   times (the C rollout loop) and times with 1 ms jitter (the compiled step in one ``mapaccum``);
2. a 100 s closed-loop depth step at dt = 0.05 s on the 6DOF model (``auvsym.linear`` design
   checks: discrete PID around the compiled step, one CasADi call).

Baseline, measured in the same run: the same RK4 (and PID) written as a numpy loop over the
SymPy/numpy reference right-hand side ``model.rhs``, timed on a tenth of the steps and scaled.
Run: ``PYTHONPATH=. python benchmarks/bench_rollout.py``.
"""

from __future__ import annotations

import time

import numpy as np

import auvsym
from auvsym.ident.simulate import rollout
from auvsym.linear import actuator_limits, trim
from auvsym.linear._rollout import closed_loop_rollout

BASELINE_SHARE = 10


def best(run, repeats=5):
    run()  # builds what is built once (generated code, CasADi Functions)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def rk4(model, x, u, p, h):
    k1 = model.rhs(x, u, p)
    k2 = model.rhs(x + h / 2 * k1, u, p)
    k3 = model.rhs(x + h / 2 * k2, u, p)
    k4 = model.rhs(x + h * k3, u, p)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def numpy_log_rollout(model, x0, inputs, time_, p):
    x = np.asarray(x0, dtype=float)
    for k in range(len(time_) - 1):
        x = rk4(model, x, inputs[:, k], p, time_[k + 1] - time_[k])
    return x


def numpy_closed_loop(model, op, z_ref, gains, tf, direction, steps, dt):
    lower = np.full(len(model.input_names), -np.inf)
    upper = np.full(len(model.input_names), np.inf)
    for name, (lo, hi) in actuator_limits(model).items():
        lower[model.input_index(name)], upper[model.input_index(name)] = lo, hi
    kp, ki, kd = gains
    p, iz = model.param_values(), model.state_index("z")
    x, integral, deriv, z_prev = op.x.copy(), 0.0, 0.0, op.state("z")
    for _ in range(steps):
        z = x[iz]
        e = z_ref - z
        deriv = (tf * deriv - kd * (z - z_prev)) / (tf + dt)
        c = kp * e + ki * integral + deriv
        u_raw = op.u + direction * c
        u = np.clip(u_raw, lower, upper)
        if not (np.abs(u - u_raw).sum() > 1e-12 and e * c > 0):
            integral += e * dt
        x, z_prev = rk4(model, x, u, p, dt), z
    return x


def main() -> None:
    vehicle = auvsym.load_vehicle("remus100_cavr")
    plane = auvsym.build_model(vehicle, dof=3, current=False)
    n = 10_001
    rng = np.random.default_rng(0)
    inputs = np.zeros((len(plane.input_names), n))
    inputs[plane.input_index("n_prop")] = 1500.0
    inputs[plane.input_index("delta_s")] = 0.05 * np.sin(np.arange(n) * 0.1 / 20)
    x0, p = np.array([1.5, 0, 0, 0, 5.0, 0]), plane.param_values()
    part = n // BASELINE_SHARE
    uniform = np.arange(n) * 0.1
    for label, time_ in (("uniform", uniform), ("1 ms jitter", uniform + 1e-3 * rng.standard_normal(n))):
        shared = best(lambda time_=time_: rollout(plane, x0, inputs, time_, p))
        baseline = best(lambda time_=time_: numpy_log_rollout(plane, x0, inputs[:, :part], time_[:part], p), 1)
        baseline *= (n - 1) / (part - 1)
        end = rollout(plane, x0, inputs[:, :part], time_[:part], p)[:, -1]
        error = np.abs(end - numpy_log_rollout(plane, x0, inputs[:, :part], time_[:part], p)).max()
        print(f"log replay, {n} samples, {label:11s}: shared rollout {shared * 1e3:7.2f} ms, numpy RK4 loop "
              f"{baseline:6.2f} s (scaled from {part}), speed-up {baseline / shared:6.0f}x, max state difference "
              f"{error:.1e}")

    model = auvsym.build_model(vehicle, dof=6)
    op = trim(model, 1.5, 10.0)
    direction = np.zeros(len(model.input_names))
    direction[[model.input_index("n_vctt_fwd"), model.input_index("n_vctt_aft")]] = 1.0
    gains, tf, dt, duration, z_ref = (800.0, 2.5, 15.1), 0.1, 0.05, 100.0, op.state("z") + 1.0
    steps = int(round(duration / dt))

    def shared_loop(duration=duration):
        return closed_loop_rollout(model, op, z_ref=z_ref, gains=gains, tf=tf, direction=direction,
                                   duration=duration, dt=dt)

    shared = best(shared_loop)
    baseline = best(lambda: numpy_closed_loop(model, op, z_ref, gains, tf, direction, steps // BASELINE_SHARE, dt), 1)
    baseline *= BASELINE_SHARE
    short = shared_loop(duration / BASELINE_SHARE)["x"][-1]
    error = np.abs(short - numpy_closed_loop(model, op, z_ref, gains, tf, direction, steps // BASELINE_SHARE, dt)).max()
    print(f"closed-loop depth step, 6DOF, {steps} steps: shared step in one CasADi call {shared * 1e3:6.2f} ms, "
          f"numpy PID + RK4 loop {baseline:6.2f} s (scaled from {steps // BASELINE_SHARE}), speed-up "
          f"{baseline / shared:5.0f}x, max state difference {error:.1e}")


if __name__ == "__main__":
    main()
