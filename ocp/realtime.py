"""Real-time iteration (RTI) tracking MPC: one Gauss-Newton SQP step per sample, its QP solved by HPIPM.

A full re-solve (:func:`auvsym.ocp.verify.run_mpc`) runs IPOPT to convergence on the economic objective at
every sample. The real-time iteration (Diehl, Bock and Schloeder, 2005) instead takes one SQP step per
sample of a *tracking* problem: stay close to the reference (the optimal plan, shifted to the present)
in the weights of :func:`auvsym.ocp.verify.tracking_weights`, from the measured state and actuators, in the
measured current, with the remaining time fixed, subject to the same dynamics, funnel and terminal
tolerances. For a least-squares cost the Gauss-Newton Hessian is the cost's own (constant) Hessian and
a good approximation of the Lagrangian's, so no second derivatives are evaluated: one step costs the
compiled, mapped stage Jacobians of :mod:`auvsym.ocp.derivatives` and one QP.

The QP is solved by HPIPM (CasADi's ``conic`` interface), a Riccati-based interior-point method that
exploits the stage structure. It is laid out as HPIPM requires: variables ``[x_0 u_0 ... x_N]`` with
``x_k = [X_k; T_k]``, ``u_k = adot_k``; constraints ``[gap_0 path_0 gap_1 path_1 ... path_N]`` with
``-I`` on the next state. Shooting transcription only (collocation states would be QP controls).

Each iteration has two phases, as acados runs them: the **preparation** (:meth:`RealTimeIteration.prepare`:
linearise at the shifted iterate, i.e. the compiled stage Jacobians, and assemble the QP data), done
before the next measurement arrives; and the **feedback** (:meth:`RealTimeIteration.feedback`: insert the
measured state, the present actuators and the remaining time, which enter the QP only as the bounds of
the first node, and solve the QP once), the only delay between a measurement and the new controls.
:meth:`RealTimeIteration.step` runs both, one after the other: the same iterates as one combined QP.

With ``predictor`` the feedback is not an interior-point solve but the exact solution of the
same QP on its active set (:mod:`auvsym.ocp.active_set`): the preparation factorises the QP's KKT system
(one banded Cholesky) on the last feedback's active set, shifted along the plan, and repairs it by
active-set steps for the measurement it expects (the predicted first node off by the last measurement's
offset: a current or a model error persists from sample to sample). The measurement enters the QP only
through the bounds of the fixed first node, so while the active set holds the solution is affine in it and
the feedback is one back-substitution: the tangential predictor of Diehl's initial-value embedding. Its
check (no inactive constraint violated, no active multiplier of the wrong sign) decides; when it fails the
feedback takes damped active-set steps on the same factorisation (bound changes added by Woodbury
updates, one refactorisation if the active rows change), and when those do not settle within their
budget it falls back to the plain HPIPM solve (counted in :attr:`RealTimeIteration.fallbacks`). Why the
guess is the last *measured* QP's active set and not the predicted node's own: the plan's actuators rest
on their limits over most of the horizon, weakly active, and a few centimetres of measurement error
release or catch tens of those bounds, while consecutive measurements err alike. It is not the default:
at the fast, small shifts of issue 19's benchmark (0.05 s) the feedback is one back-substitution almost
always, but in the 1 Hz MPC of D3 the active set moves too far between samples (the estimated current
changes, navigation noise) and most feedbacks fall back to HPIPM, which then costs more than the plain
feedback (README, "Real-time iteration at N = 100").
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .active_set import ActiveSet, BandedKKT, KKTFactor, KKTSolution
from .derivatives import compiled_stage_derivatives, stage_jacobian_rows
from .problem import DockingProblem
from .verify import tracking_weights

__all__ = ["RealTimeIteration", "RTIStep", "PreparedQP"]

_REGULARISATION = 1e-6  # on the final-time entries, which carry no weight (T is fixed by a bound)
_QP_INFINITY = 1e4  # HPIPM sees bounds as numbers: +-1e4 on a step is unbounded here, and keeps it well scaled
_TERMINAL_WEIGHT = 10.0  # Qf = 10 Q, as the TVLQR
_QP_ITERATIONS = 50  # HPIPM stops at 15 by default; the re-plans of the D3 problems take 9-25
_REPAIR_FACTORISATIONS = 10  # to make HPIPM's active set exact (first sample, after a fallback: rare)
_PREPARATION_FACTORISATIONS = 2  # the preparation's budget for repairing the previous active set
_FEEDBACK_STEPS = 8  # active sets the feedback may try (mostly updates of the prepared factorisation)
_FEEDBACK_UPDATES = 60  # bounds whose status the feedback may change (one back-substitution each)
_FEEDBACK_FACTORISATIONS = 1  # a change of the active rows (a funnel wall caught or left) refactorises
_FEEDBACK_CHANGES = 12  # bound changes per feedback step (damped: the full steps overshoot, see active_set)


@dataclass(frozen=True)
class RTIStep:
    """One real-time iteration.

    Attributes
    ----------
    w : numpy.ndarray
        The new decision vector (see :class:`auvsym.ocp.layout.StageLayout`).
    time : float
        Wall time of the iteration [s]: preparation, feedback and the gap check of the new iterate.
    qp_iterations : int
        HPIPM's interior-point iterations (of the fallback, or of the preparation's first active-set
        guess), plus the preparation's active-set factorisations with ``predictor``.
    success : bool
        HPIPM converged and the new iterate's dynamics gaps are below ``RealTimeIteration.max_gap``.
    status : str
        HPIPM's return status.
    step : float
        Largest entry of the step, in the decision vector's units.
    preparation_time : float
        Wall time of the preparation phase [s] (linearisation and QP data, before the measurement).
    feedback_time : float
        Wall time of the feedback phase [s] (the measurement inserted, one back-substitution or one HPIPM
        solve).
    predicted : bool
        The feedback was the back-substitution of the prepared active set (no HPIPM solve).
    """

    w: np.ndarray
    time: float
    qp_iterations: int
    success: bool
    status: str
    step: float
    preparation_time: float = 0.0
    feedback_time: float = 0.0
    predicted: bool = False


@dataclass(frozen=True)
class PreparedQP:
    """The QP of one real-time iteration before the measurement (:meth:`RealTimeIteration.prepare`).

    Attributes
    ----------
    w : numpy.ndarray, shape (layout.size,)
        The linearisation point.
    current : numpy.ndarray, shape (nc,)
        The current [m/s] it was linearised in.
    data : dict
        HPIPM's ``a`` (casadi.DM; None until a fallback needs it with ``predictor``) and ``g``, ``lba``,
        ``uba`` and the variable bounds ``lbx``, ``ubx`` (numpy, the first node's placeholders set by the
        feedback), ``a_nz`` the nonzeros of ``a``.
    time : float
        Wall time of the preparation [s].
    factor : KKTFactor, optional
        The factorised KKT system the QP at the predicted first node was solved with (``predictor``; None
        when the active-set steps failed: the feedback then solves with HPIPM).
    active : ActiveSet, optional
        That QP's optimal active set (the feedback's first guess).
    iterations : int
        Active sets tried, plus HPIPM iterations when the first guess came from HPIPM.
    """

    w: np.ndarray
    current: np.ndarray
    data: dict
    time: float
    factor: KKTFactor | None = None
    active: ActiveSet | None = None
    iterations: int = 0


def _selection(assemble: ca.Function) -> tuple:
    """Where the QP's rows and row bounds take their numbers from (``assemble``: stage values ``G``,
    Jacobians ``J``, terminal ``gN``, ``JN`` -> ``A``, ``lba``, ``uba``), found by probing it with distinct
    integers: each nonzero of ``A`` is one Jacobian entry, signed; each bound a constant plus or minus one
    value (none where the constant is infinite).

    Returns
    -------
    tuple
        ``((a_index, a_sign), (lba0, uba0, b_index, b_sign))``: ``A``'s nonzeros are
        ``a_sign * [J; JN][a_index]``, the bounds ``lba0 + b_sign * [G; gN][b_index]`` (and ``uba0``).
    """
    sizes = [assemble.nnz_in(i) for i in range(4)]
    zeros = [ca.DM(assemble.sparsity_in(i), 0.0) for i in range(4)]
    ids = np.arange(1.0, sizes[1] + sizes[3] + 1)
    a = np.array(assemble(zeros[0], ca.DM(assemble.sparsity_in(1), ids[:sizes[1]]), zeros[2],
                          ca.DM(assemble.sparsity_in(3), ids[sizes[1]:]))[0].nonzeros())
    if np.any(np.abs(a) < 1) or np.any(np.abs(a) != np.rint(np.abs(a))):
        raise AssertionError("the QP's A is not a signed selection of the stage Jacobians")
    ids = np.arange(1.0, sizes[0] + sizes[2] + 1)
    _, low0, high0 = (np.array(x).ravel() for x in assemble(*zeros))
    _, low, high = (np.array(x).ravel() for x in assemble(ca.DM(assemble.sparsity_in(0), ids[:sizes[0]]),
                                                            zeros[1], ca.DM(assemble.sparsity_in(2), ids[sizes[0]:]),
                                                            zeros[3]))
    with np.errstate(invalid="ignore"):  # a bound infinite on one side moves with the other one
        moved = np.where(np.isfinite(low0), low - low0, np.where(np.isfinite(high0), high - high0, 0.0))
    return ((np.abs(a).astype(int) - 1, np.sign(a)),
            (low0, high0, np.maximum(np.abs(moved).astype(int) - 1, 0), np.sign(moved)))


class RealTimeIteration:
    """The RTI scheme of one problem: the QP data function and the HPIPM solver, built once.

    Parameters
    ----------
    problem : DockingProblem
        A shooting transcription.
    Q, R : numpy.ndarray, optional
        Tracking weights on the extended state (nX, nX) and on the actuator rates (na, na); default
        :func:`auvsym.ocp.verify.tracking_weights`.
    max_gap : float
        Largest dynamics gap (nonlinear, at the new iterate; m, rad, m/s, scaled actuator units) of a
        step that counts as a success: a converged QP whose linearisation was poor is refused rather
        than flown.
    predictor : bool
        Prepare the active set's factorisation and answer the feedback by one back-substitution (module
        docstring); False (default): the feedback is the plain HPIPM solve.
    expect : bool
        With ``predictor``, repair the prepared active set for the expected measurement (module docstring):
        a faster feedback for a slower preparation; False: the feedback starts from the shifted last set.

    Attributes
    ----------
    problem : DockingProblem
    max_gap : float
    predictor, expect : bool
    phase_times : list of tuple of float
        ``(preparation, feedback)`` wall times [s] of every feedback phase run (:meth:`phase_medians`).
    fallbacks : int
        Feedbacks that solved with HPIPM although ``predictor`` (active set changed, or none prepared).
    """

    def __init__(self, problem: DockingProblem, Q: np.ndarray | None = None, R: np.ndarray | None = None,
                 max_gap: float = 0.05, predictor: bool = False, expect: bool = True):
        if problem.transcription != "shooting":
            raise ValueError("the real-time iteration needs the shooting transcription (collocation states "
                             "would be QP controls without curvature)")
        self.problem = problem
        d = compiled_stage_derivatives(problem)
        lay, nx, na = problem.layout, problem.dyn.nx, problem.dyn.na
        N, S, nX = lay.N, lay.stage, lay.nX
        default_Q, default_R = tracking_weights(problem)
        Q = default_Q if Q is None else np.asarray(Q, float)
        R = default_R if R is None else np.asarray(R, float)
        stage_weight = ca.diagcat(ca.DM(Q), _REGULARISATION, ca.DM(R))
        hessian = ca.diagcat(*[stage_weight] * N, ca.DM(_TERMINAL_WEIGHT * Q), _REGULARISATION)
        w, w_ref = ca.MX.sym("w", lay.size), ca.MX.sym("w_ref", lay.size)
        x0, a0 = ca.MX.sym("x0", nx), ca.MX.sym("a0", na)
        c, T = ca.MX.sym("c", problem.dyn.nc), ca.MX.sym("T")
        P = problem.stage_parameters(c)
        Z, ZN, zN = problem.stage_variables(w)
        G, J = d["stage_jac"].map(N)(Z, ZN, P)
        g_N, J_N = d["final_jac"](zN, P)
        m, gap = G.size1(), nX + 1
        self.max_gap = max_gap
        # the gaps after a step: the stage values alone, not the Jacobians
        values = problem.stage.map(N)(Z, ZN, P)[0]
        self._max_gap = ca.Function("dock_rti_max_gap", [w, c], [ca.mmax(ca.fabs(values[:gap, :]))], ["w", "c"],
                                    ["gap"])
        lbg, ubg = problem.lbg, problem.ubg
        self._jacobians = ca.Function("dock_rti_jacobians", [w, c], [G, J, g_N, J_N])
        # the QP's rows are a fixed selection of the stage Jacobians (assembled from symbols, to be probed)
        stage_values, jacobians = G, (G, J, g_N, J_N)
        G, J, g_N, J_N = (ca.MX.sym(name, x.sparsity()) for name, x in zip("G J gN JN".split(), jacobians,
                                                                          strict=True))
        rows, low, high, ng = [], [], [], []
        for k, stage in enumerate(stage_jacobian_rows(problem, J)):
            first = nx + k * m  # the stage's first row in the NLP's g (after the initial-state rows)
            rows.append(-stage[:gap, :])  # X_{k+1} - F(z_k) = 0, written F(z_k) - X_{k+1} = 0 (-I on x_{k+1})
            low.append(G[:gap, k])
            high.append(G[:gap, k])
            if k == 0:  # node 0's path constraints are inactive (see ocp.problem)
                ng.append(0)
                continue
            rows.append(stage[gap:, :])
            low.append(ca.DM(lbg[first + gap:first + m]) - G[gap:, k])
            high.append(ca.DM(ubg[first + gap:first + m]) - G[gap:, k])
            ng.append(m - gap)
        rows.append(ca.horzcat(ca.MX(g_N.numel(), N * S), J_N))
        low.append(ca.DM(lbg[-g_N.numel():]) - g_N)
        high.append(ca.DM(ubg[-g_N.numel():]) - g_N)
        ng.append(g_N.numel())
        assemble = ca.Function("dock_rti_assemble", [G, J, g_N, J_N],
                               [ca.vertcat(*rows), ca.vertcat(*low), ca.vertcat(*high)])
        self._selection = _selection(assemble)
        A, low, high = assemble(*jacobians)
        G = stage_values
        # the measured state, the actuators' present values and the remaining time are fixed by bounds
        lbx, ubx = ca.DM(problem.lbx), ca.DM(problem.ubx)
        fixed = ca.vertcat(x0, a0, T)
        lbx = ca.vertcat(fixed, lbx[nX + 1:]) - w
        ubx = ca.vertcat(fixed, ubx[nX + 1:]) - w
        # (HPIPM crashes when called inside an MX Function here, so the QP data and the QP are two calls)
        self._hessian = hessian
        self._a_sparsity = A.sparsity()
        self._data = ca.Function("dock_rti_qp_data", [w, w_ref, x0, a0, c, T],
                                 [ca.mtimes(hessian, w - w_ref), A, low, high, lbx, ubx],
                                 ["w", "w_ref", "x0", "a0", "c", "T"], ["g", "a", "lba", "uba", "lbx", "ubx"])
        # HPIPM's "speed_abs" mode: absolute tolerances, fewest iterations (9 against 13-15 in the other
        # modes on the default scenario, steps within 1e-3 of the "balance" mode's)
        options = {"N": N, "nx": [gap] * (N + 1), "nu": [na] * N + [0], "ng": ng, "print_time": False,
                   "error_on_fail": False, "inf": _QP_INFINITY,
                   "hpipm": {"mode": "speed_abs", "iter_max": _QP_ITERATIONS}}
        self._qp = ca.conic("dock_rti_qp", "hpipm", {"h": hessian.sparsity(), "a": A.sparsity()}, options)
        # the path rows of stages 1..N-1 (gap rows first in each stage), to shift an active set along the plan
        starts = np.cumsum([0] + [gap + n for n in ng[:-1]])
        self._path_rows = np.array([starts[k] + gap + np.arange(ng[k]) for k in range(1, N)])
        self._last_T = None  # the remaining time [s] of the last feedback's QP
        self._last_offset = None  # the last measurement's offset from its predicted first node (QP units)
        self.predictor, self.expect = predictor, expect
        self._jacobian_buffer = self._jacobians.buffer()  # numpy in and out, no conversions (active-set path)
        self._h = np.array(ca.diag(hessian)).ravel()
        self._bounds = np.array(problem.lbx, float), np.array(problem.ubx, float)
        self._kkt = BandedKKT(A.sparsity(), np.array(ca.diag(hessian)).ravel(), _QP_INFINITY)
        self._active: ActiveSet | None = None  # the last feedback's active set: the next preparation's guess
        self._unrepaired: tuple | None = None  # a fallback's QP and HPIPM's guess of its active set
        self.phase_times: list[tuple[float, float]] = []
        self.fallbacks = 0

    def phase_medians(self) -> dict[str, float]:
        """Median wall times [s] of the phases of the iterations run so far (:attr:`phase_times`).

        Returns
        -------
        dict
            ``{"preparation": ..., "feedback": ..., "iterations": count, "fallbacks": count}`` (NaN times
            before the first).
        """
        times = np.array(self.phase_times).reshape(-1, 2)
        if not times.size:
            return {"preparation": float("nan"), "feedback": float("nan"), "iterations": 0, "fallbacks": 0}
        return {"preparation": float(np.median(times[:, 0])), "feedback": float(np.median(times[:, 1])),
                "iterations": len(times), "fallbacks": self.fallbacks}

    def prepare(self, w: np.ndarray, reference: np.ndarray, current: np.ndarray, shift: float = 0.0) -> PreparedQP:
        """The preparation phase: linearise at ``w`` and assemble the QP, before the measurement.

        Parameters
        ----------
        w : numpy.ndarray, shape (layout.size,)
            The linearisation point: the previous iterate, shifted to the present.
        reference : numpy.ndarray, shape (layout.size,)
            The plan to track, shifted to the present (often the same as ``w``).
        current : numpy.ndarray, shape (nc,)
            Ocean current [m/s] (NED) to linearise in (the latest estimate).
        shift : float
            Time [s] the plan was shifted by since the last feedback (``predictor``: its active set, the
            guess, is shifted along, node by node in time).

        Returns
        -------
        PreparedQP
        """
        start = time.perf_counter()
        w = np.asarray(w, float)
        nX = self.problem.layout.nX
        # the first node's values are placeholders (its bounds become 0, and are set by the feedback)
        inputs = (w, reference, w[:self.problem.dyn.nx], w[self.problem.dyn.nx:nX], current, w[nX])
        data = self._buffered_data(inputs) if self.predictor else self._converted_data(inputs)
        if self.predictor and self._unrepaired is not None:  # after a fallback: HPIPM's active set made exact
            *last, guess = self._unrepaired                      # on its own QP
            result = self._kkt.active_set_solve(*last, guess, max_factorisations=_REPAIR_FACTORISATIONS,
                                                max_steps=_REPAIR_FACTORISATIONS)
            self._active, self._unrepaired = (guess if result.solution is None else result.active), None
        if self.predictor and self._active is not None:
            self._active = self._shifted(self._active, shift, self._last_T, float(w[nX]))
        factor, active, iterations = self._prepared_active_set(data) if self.predictor else (None, None, 0)
        return PreparedQP(w=w, current=np.asarray(current, float), data=data, time=time.perf_counter() - start,
                          factor=factor, active=active, iterations=iterations)

    def _converted_data(self, inputs: tuple) -> dict:
        """The QP data by a plain call: ``a`` a casadi.DM (for HPIPM), the vectors numpy."""
        data = dict(zip(self._data.name_out(), self._data(*inputs), strict=True))
        for key in ("g", "lba", "uba", "lbx", "ubx"):
            data[key] = np.array(data[key]).ravel()
        data["a_nz"] = np.array(data["a"].nonzeros())
        return data

    def _buffered_data(self, inputs: tuple) -> dict:
        """The QP data without CasADi's assembly: the mapped stage Jacobians by a buffer evaluation (numpy in
        and out), the rows gathered from them by the selection found once (:func:`_selection`), the rest
        in numpy; ``a`` as its nonzeros ``a_nz`` (the casadi.DM HPIPM needs is made only when a fallback
        asks, :meth:`_hpipm_a`). Saves the ~2 ms of assembling and converting the same numbers."""
        w, reference, *_, current, _ = inputs
        buffer, evaluate = self._jacobian_buffer
        arrays = [np.ascontiguousarray(w, float), np.ascontiguousarray(current, float)]
        out = [np.empty(self._jacobians.nnz_out(i)) for i in range(4)]
        for i, x in enumerate(arrays):
            buffer.set_arg(i, memoryview(x))
        for i, x in enumerate(out):
            buffer.set_res(i, memoryview(x))
        evaluate()
        (a_index, a_sign), (low, high, b_index, b_sign) = self._selection
        values, jacobian = np.concatenate([out[0], out[2]]), np.concatenate([out[1], out[3]])
        first = self.problem.layout.nX + 1
        lbx, ubx = self._bounds[0] - w, self._bounds[1] - w
        lbx[:first] = ubx[:first] = 0.0  # the predicted node (placeholders the feedback replaces)
        return {"g": self._h * (w - np.asarray(reference, float)), "a": None, "a_nz": a_sign * jacobian[a_index],
                "lba": low + b_sign * values[b_index], "uba": high + b_sign * values[b_index], "lbx": lbx,
                "ubx": ubx}

    def _hpipm_a(self, data: dict) -> ca.DM:
        """HPIPM's ``a`` of the QP data (built from the nonzeros once if the buffer evaluation left it out)."""
        if data["a"] is None:
            data["a"] = ca.DM(self._a_sparsity, data["a_nz"])
        return data["a"]

    def _shifted(self, active: ActiveSet, shift: float, T_old: float, T_new: float) -> ActiveSet:
        """``active`` moved along the plan: node k of the new grid (at ``shift + k T_new / N`` s on the old
        plan's clock) takes the statuses of the old node nearest in time; the terminal node keeps its own."""
        if shift == 0.0 and T_old == T_new:
            return active
        N, S = self.problem.N, self.problem.layout.stage
        k = np.arange(N)
        old = np.clip(np.rint((shift + k * T_new / N) * N / T_old), 0, N - 1).astype(int)
        rows, bounds = active.rows.copy(), active.bounds.copy()
        bounds[:N * S] = active.bounds[:N * S].reshape(N, S)[old].ravel()
        rows[self._path_rows] = active.rows[self._path_rows[np.maximum(old[1:], 1) - 1]]
        return ActiveSet(rows, bounds)

    def _expected(self, data: dict, factor: KKTFactor, active: ActiveSet) -> tuple[KKTFactor, ActiveSet, int]:
        """The active set repaired, before the measurement, for the measurement expected: the predicted node
        off by the last measurement's offset (a current or a model error persists from one sample to the
        next), so that the feedback is most often the one back-substitution of a set that holds."""
        first = self.problem.layout.nX + 1
        lbx, ubx = data["lbx"].copy(), data["ubx"].copy()
        lbx[:first] = ubx[:first] = self._last_offset
        result = self._kkt.active_set_solve(data["a_nz"], data["g"], data["lba"], data["uba"], lbx, ubx, active,
                                            factor=factor, max_factorisations=_PREPARATION_FACTORISATIONS,
                                            max_steps=_FEEDBACK_STEPS, max_changes=_FEEDBACK_CHANGES)
        if result.solution is None:
            return factor, active, 0
        return result.factor, result.active, result.steps

    def _prepared_active_set(self, data: dict) -> tuple[KKTFactor | None, ActiveSet | None, int]:
        """The KKT system of the QP on the feedback's first guess of its active set, factorised.

        The guess is the last feedback's optimal active set: the measurement error of one sample is much
        like the next one's (a current, a model error), so the measured QP's active set is much like the
        last one, while the predicted node's (no error) is not (the saturated actuators' bounds of the
        plan are weakly active: a few centimetres release or catch tens of them). Without one (the first
        sample), or when it cannot be factorised, the guess is the predicted node's QP's own active set:
        identified from an HPIPM solve and repaired by active-set steps.
        """
        qp = (data["a_nz"], data["g"], data["lba"], data["uba"], data["lbx"], data["ubx"])
        if self._active is not None:
            active = self._kkt.sanitised(self._active, *qp[2:])
            factor = self._kkt.factorise(data["a_nz"], active)
            if factor is not None:
                return self._expected(data, factor, active) if self.expect else (factor, active, 0)
        hpipm = self._qp(h=self._hessian, g=data["g"], a=self._hpipm_a(data), lba=data["lba"], uba=data["uba"],
                         lbx=data["lbx"], ubx=data["ubx"])
        spent = int(self._qp.stats().get("iter_count", 0))
        guess = self._kkt.identified(*(np.array(hpipm[k]).ravel() for k in ("x", "lam_a", "lam_x")), *qp[0:1],
                                     *qp[2:])
        result = self._kkt.active_set_solve(*qp, guess, max_factorisations=_REPAIR_FACTORISATIONS,
                                            max_steps=_REPAIR_FACTORISATIONS)
        if result.solution is None:
            return None, None, spent + result.steps
        return result.factor, result.active, spent + result.steps

    def feedback(self, prepared: PreparedQP, x0: np.ndarray, a0: np.ndarray, T: float) -> RTIStep:
        """The feedback phase: insert the measurement into a prepared QP and solve it once (HPIPM).

        Parameters
        ----------
        prepared : PreparedQP
            From :meth:`prepare`.
        x0 : numpy.ndarray, shape (nx,)
            Measured reduced state (NED, body velocities).
        a0 : numpy.ndarray, shape (na,)
            Present actuator values (scaled units).
        T : float
            Remaining time to the dock [s] (fixed in this step).

        Returns
        -------
        RTIStep
            ``time`` counts the preparation, this phase and the gap check of the new iterate.
        """
        start = time.perf_counter()
        w = prepared.w
        first = self.problem.layout.nX + 1
        fixed = np.concatenate([np.asarray(x0, float), np.asarray(a0, float), [float(T)]]) - w[:first]
        lbx, ubx = prepared.data["lbx"].copy(), prepared.data["ubx"].copy()
        lbx[:first] = ubx[:first] = fixed
        solution = self._predicted(prepared, lbx, ubx) if prepared.factor is not None else None
        if solution is not None:
            step, converged, iterations = solution[0].x, True, prepared.iterations + solution[1]
            status = "tangential predictor" if solution[1] == 1 else f"active-set feedback ({solution[1]} sets)"
        else:
            step, converged, status, iterations = self._hpipm_step(prepared, lbx, ubx)
            iterations += prepared.iterations
            self.fallbacks += self.predictor
        w_next = w + step
        feedback = time.perf_counter() - start
        self._last_T, self._last_offset = float(w[first - 1]), fixed
        self.phase_times.append((prepared.time, feedback))
        success = converged and np.all(np.isfinite(w_next)) \
            and float(self._max_gap(w_next, prepared.current)) <= self.max_gap
        return RTIStep(w=w_next, time=prepared.time + time.perf_counter() - start, qp_iterations=iterations,
                       success=bool(success), status=status, step=float(np.max(np.abs(step))),
                       preparation_time=prepared.time, feedback_time=feedback, predicted=solution is not None)

    def _predicted(self, prepared: PreparedQP, lbx: np.ndarray, ubx: np.ndarray) -> tuple[KKTSolution, int] | None:
        """The measured QP solved from the prepared factorisation and active set (back-substitutions, bound
        updates, one refactorisation if the active rows change), or None when that is not enough."""
        data = prepared.data
        result = self._kkt.active_set_solve(data["a_nz"], data["g"], data["lba"], data["uba"], lbx, ubx,
                                            prepared.active, factor=prepared.factor,
                                            max_factorisations=_FEEDBACK_FACTORISATIONS, max_steps=_FEEDBACK_STEPS,
                                            max_updates=_FEEDBACK_UPDATES, max_changes=_FEEDBACK_CHANGES)
        if result.solution is None:
            return None
        self._active = result.active
        return result.solution, result.steps

    def _hpipm_step(self, prepared: PreparedQP, lbx: np.ndarray, ubx: np.ndarray) -> tuple[np.ndarray, bool, str, int]:
        """The plain feedback: one HPIPM solve of the measured QP (step, converged, status, iterations)."""
        data = prepared.data
        result = self._qp(h=self._hessian, g=data["g"], a=self._hpipm_a(data), lba=data["lba"], uba=data["uba"],
                          lbx=lbx, ubx=ubx)
        stats = self._qp.stats()
        step = np.array(result["x"]).ravel()
        if self.predictor:  # the next preparation starts from this QP's active set (made exact there)
            guess = self._kkt.identified(step, np.array(result["lam_a"]).ravel(), np.array(result["lam_x"]).ravel(),
                                         data["a_nz"], data["lba"], data["uba"], lbx, ubx)
            self._active, self._unrepaired = guess, (data["a_nz"], data["g"], data["lba"], data["uba"], lbx, ubx,
                                                     guess)
        return step, bool(stats.get("success")), str(stats.get("return_status", "")), int(stats.get("iter_count", -1))

    def step(self, w: np.ndarray, reference: np.ndarray, x0: np.ndarray, a0: np.ndarray, current: np.ndarray,
             T: float) -> RTIStep:
        """One real-time iteration from the decision vector ``w``: :meth:`prepare`, then :meth:`feedback`.

        Parameters
        ----------
        w : numpy.ndarray, shape (layout.size,)
            The linearisation point: the previous iterate, shifted to the present.
        reference : numpy.ndarray, shape (layout.size,)
            The plan to track, shifted to the present (often the same as ``w``).
        x0 : numpy.ndarray, shape (nx,)
            Measured reduced state (NED, body velocities).
        a0 : numpy.ndarray, shape (na,)
            Present actuator values (scaled units).
        current : numpy.ndarray, shape (nc,)
            Measured ocean current [m/s] (NED).
        T : float
            Remaining time to the dock [s] (fixed in this step).

        Returns
        -------
        RTIStep
        """
        return self.feedback(self.prepare(w, reference, current), x0, a0, T)
