"""The real-time iteration's QP on a guessed active set: one banded Cholesky factorisation, exact solutions.

The QP of :mod:`auvsym.ocp.realtime` has a diagonal Hessian ``H = diag(h)`` and constraints
``lba <= A dw <= uba``, ``lbx <= dw <= ubx``. Fixing a guess of the *active set* (which rows and bounds
hold with equality, and at which side) turns it into an equality-constrained QP whose KKT system reduces,
with ``H`` diagonal, to the Schur complement of the active rows,

    ``S = M A D A' M + (I - M)``,   ``D = diag(1/h)`` on the free variables, 0 on the bound ones,

(``M`` the 0/1 mask of active rows; inactive rows get a unit diagonal and a zero multiplier). ``S`` is
banded (the rows are stage by stage, ~60 wide at N = 100): LAPACK's banded Cholesky factorises it in about
a millisecond (:meth:`BandedKKT.factorise`), and one back-substitution then gives the QP's solution for any
bounds that only move the bound variables (the measured first node): the tangential predictor of the
real-time iteration (Diehl's initial-value embedding), exact as long as the active set does not change.
:meth:`BandedKKT.solve` checks that it did not (inactive rows and bounds feasible, active multipliers of
the right sign) and solves on a set whose *bounds* differ from the factorised one's without refactorising:
each variable that changes between bound and free is a rank-one change of ``S``, added by the
Sherman-Morrison-Woodbury formula. :meth:`BandedKKT.active_set_solve` repairs a wrong guess so, by
primal-dual active-set steps (add the violated, drop the wrong-signed), refactorising only when the
active rows change.

Why not a solver CasADi ships: HPIPM (the plain path) is an interior-point method, 12-13 iterations of
~1.1 ms whatever the warm start; qpOASES (the parametric active-set method) needs an inertia-revealing
sparse solver (MA27/MA57) in its Schur-complement mode, and CasADi's own ``ldl`` stalls on this KKT
matrix; the dense active-set solvers (``daqp``, ``qrqp``) factorise 1800 equality rows densely.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.linalg as sl
import scipy.sparse as sp

__all__ = ["ActiveSet", "ActiveSetResult", "BandedKKT", "KKTFactor", "KKTSolution"]

#: primal feasibility tolerance of the checks [QP units: m, rad, m/s, scaled actuator units]: far below
#: HPIPM's own (speed_abs), far above the back-substitution's rounding
_TOLERANCE = 1e-8
#: how wrong a multiplier's sign may be [cost units per QP unit] before its constraint is released: the
#: terminal and funnel rows the plan rests on are degenerate (multiplier and slack both ~0), and at the
#: primal tolerance the steps release and catch them again without end
_DUAL_TOLERANCE = 1e-6


@dataclass(frozen=True)
class ActiveSet:
    """Which constraints hold with equality: ``-1`` at the lower bound, ``+1`` at the upper, ``0`` free.

    Attributes
    ----------
    rows : numpy.ndarray of int8, shape (m,)
        Status of each row of ``A`` (equality rows, ``lba == uba``, count as active whatever it says).
    bounds : numpy.ndarray of int8, shape (n,)
        Status of each variable's bounds (fixed variables, ``lbx == ubx``, count as active).
    """

    rows: np.ndarray
    bounds: np.ndarray

    def changes(self, other: ActiveSet) -> int:
        """Number of rows and bounds whose status differs from ``other``'s."""
        return int(np.count_nonzero(self.rows != other.rows) + np.count_nonzero(self.bounds != other.bounds))


@dataclass(frozen=True)
class KKTFactor:
    """The factorised KKT system of one QP on one active set (:meth:`BandedKKT.factorise`).

    Attributes
    ----------
    active : ActiveSet
    cholesky : numpy.ndarray, shape (bandwidth + 1, m)
        Upper banded Cholesky factor of ``S`` (LAPACK storage).
    a : scipy.sparse.csr_matrix
        The ``A`` it was built from.
    a_nz : numpy.ndarray
        Its nonzeros in CasADi's CSC order (the columns of the updates).
    d : numpy.ndarray, shape (n,)
        ``1/h`` on the free variables, 0 on the bound ones.
    mask : numpy.ndarray of bool, shape (m,)
        The active rows (equalities included).
    bound : numpy.ndarray of bool, shape (n,)
        The bound variables (fixed ones included).
    columns : dict
        ``j -> (u_j, S^-1 u_j)`` of the variables whose bound status an update changed (``u_j = M A e_j``),
        computed once per factorisation (:meth:`BandedKKT.solve`).
    """

    active: ActiveSet
    cholesky: np.ndarray
    a: sp.csr_matrix
    a_nz: np.ndarray
    d: np.ndarray
    mask: np.ndarray
    bound: np.ndarray
    columns: dict = field(default_factory=dict, compare=False, repr=False)


@dataclass(frozen=True)
class ActiveSetResult:
    """The outcome of :meth:`BandedKKT.active_set_solve`.

    Attributes
    ----------
    factor : KKTFactor or None
        The last factorisation (None if none could be made: dependent active rows).
    active : ActiveSet
        The last active set tried (the optimal one when ``solution`` is not None).
    solution : KKTSolution or None
        The QP's solution, None when the steps ran out (or the active rows became dependent).
    factorisations : int
        Banded Cholesky factorisations made.
    steps : int
        Active sets tried (each one back-substitution, with the updates of its changed bounds).
    """

    factor: KKTFactor | None
    active: ActiveSet
    solution: KKTSolution | None
    factorisations: int
    steps: int


@dataclass(frozen=True)
class KKTSolution:
    """The solution of the equality-constrained QP of an active set, and whether it solves the QP.

    Attributes
    ----------
    x : numpy.ndarray, shape (n,)
        Primal solution (the step).
    lam_a, lam_x : numpy.ndarray
        Multipliers of the rows and bounds, CasADi's convention (``H x + g + A' lam_a + lam_x = 0``,
        negative at a lower bound, positive at an upper one, zero on inactive constraints).
    optimal : bool
        No inactive constraint violated and no active multiplier of the wrong sign (beyond the tolerance):
        then ``x`` is the inequality-constrained QP's solution.
    repaired : ActiveSet
        The primal-dual active-set step's next guess (the same set when ``optimal``).
    """

    x: np.ndarray
    lam_a: np.ndarray
    lam_x: np.ndarray
    optimal: bool
    repaired: ActiveSet


class BandedKKT:
    """Exact solutions of the real-time iteration's QP on an active set (module docstring).

    Parameters
    ----------
    a_sparsity : casadi.Sparsity
        Sparsity of ``A`` (m x n), rows stage by stage (so that ``A A'`` is banded); fixed once.
    h : numpy.ndarray, shape (n,)
        The diagonal Hessian (positive).
    infinity : float
        Bounds at or beyond it are absent (never active), as HPIPM is told.

    Attributes
    ----------
    bandwidth : int
        Half-bandwidth of ``A A'`` (the banded Cholesky's).
    """

    def __init__(self, a_sparsity: ca.Sparsity, h: np.ndarray, infinity: float):
        self.h = np.asarray(h, float).ravel()
        self.infinity = float(infinity)
        m, n = a_sparsity.size1(), a_sparsity.size2()
        self.m, self.n = m, n
        # A as CSR (scipy's sparse product, the one costly step of a factorisation); CasADi hands its
        # nonzeros in CSC order, so the permutation between the two is computed once
        colind, row = np.array(a_sparsity.colind()), np.array(a_sparsity.row())
        order = sp.csc_matrix((np.arange(len(row), dtype=float), row, colind), shape=(m, n)).tocsr()
        self._csr_order = order.data.astype(int)
        self._indptr, self._indices = order.indptr, order.indices
        self._rows_m = np.arange(m)
        self._csr_rows = np.repeat(self._rows_m, np.diff(order.indptr))
        self._row, self._colind, self._col = row, colind, np.repeat(np.arange(n), np.diff(colind))
        pattern = sp.csr_matrix((np.ones(len(row)), order.indices, order.indptr), shape=(m, n))
        i, j = (pattern @ pattern.T).nonzero()
        self.bandwidth = int(np.max(np.abs(i - j)))

    def _A(self, a_nz: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``A v`` from A's nonzeros (CSC order)."""
        return np.bincount(self._row, weights=a_nz * v[self._col], minlength=self.m)

    def _column_values(self, factor: KKTFactor, j: int) -> np.ndarray:
        """The nonzeros of column ``j`` of the factorised ``A`` (rows ``self._row[colind[j]:colind[j+1]]``)."""
        return factor.a_nz[self._colind[j]:self._colind[j + 1]]

    def sanitised(self, active: ActiveSet, lba: np.ndarray, uba: np.ndarray, lbx: np.ndarray,
                  ubx: np.ndarray) -> ActiveSet:
        """``active`` with equalities marked active and no constraint active at an absent (infinite) bound.

        Parameters
        ----------
        active : ActiveSet
        lba, uba : numpy.ndarray, shape (m,)
            Row bounds (``lba == uba``: an equality).
        lbx, ubx : numpy.ndarray, shape (n,)
            Variable bounds (``lbx == ubx``: a fixed variable).

        Returns
        -------
        ActiveSet
        """
        rows = np.where(lba == uba, 1, active.rows).astype(np.int8)
        rows[(rows < 0) & (lba <= -self.infinity)] = 0
        rows[(rows > 0) & (uba >= self.infinity)] = 0
        bounds = np.where(lbx == ubx, 1, active.bounds).astype(np.int8)
        bounds[(bounds < 0) & (lbx <= -self.infinity)] = 0
        bounds[(bounds > 0) & (ubx >= self.infinity)] = 0
        return ActiveSet(rows, bounds)

    def factorise(self, a_nz: np.ndarray, active: ActiveSet) -> KKTFactor | None:
        """Factorise the Schur complement of an active set (``active`` already :meth:`sanitised`).

        Parameters
        ----------
        a_nz : numpy.ndarray
            The nonzeros of ``A`` (CasADi's CSC order).
        active : ActiveSet

        Returns
        -------
        KKTFactor or None
            None if ``S`` is not positive definite (the active rows are linearly dependent).
        """
        mask, bound = active.rows != 0, active.bounds != 0
        d = np.where(bound, 0.0, 1.0 / self.h)
        values = a_nz[self._csr_order]
        a = sp.csr_matrix((values, self._indices, self._indptr), shape=(self.m, self.n))
        # S = (M A D^1/2)(M A D^1/2)' + I - M, its upper band in LAPACK's storage
        scaled = sp.csr_matrix((values * np.sqrt(d)[self._indices] * mask[self._csr_rows], self._indices,
                                self._indptr), shape=(self.m, self.n))
        S = scaled @ scaled.T
        # both triangles scattered into a band twice as wide (cheaper than selecting the upper one), of
        # which LAPACK's upper storage is the first half
        rows, b = np.repeat(self._rows_m, np.diff(S.indptr)), self.bandwidth
        band = np.zeros((2 * b + 1) * self.m)
        band[(b + rows - S.indices) * self.m + S.indices] = S.data
        band = band.reshape(2 * b + 1, self.m)[:b + 1]
        band[b, ~mask] = 1.0
        try:
            cholesky = sl.cholesky_banded(band, check_finite=False)
        except np.linalg.LinAlgError:
            return None
        return KKTFactor(active=active, cholesky=cholesky, a=a, a_nz=a_nz, d=d, mask=mask, bound=bound)

    def solve(self, factor: KKTFactor, g: np.ndarray, lba: np.ndarray, uba: np.ndarray, lbx: np.ndarray,
              ubx: np.ndarray, active: ActiveSet | None = None, tolerance: float = _TOLERANCE,
              max_changes: int | None = None) -> KKTSolution | None:
        """Solve the equality-constrained QP of an active set with ``factor`` and check it.

        ``active`` may differ from the factorised set in its bounds: a variable that changes between bound
        and free changes ``S`` by ``+-u_j u_j'/h_j``, which the Sherman-Morrison-Woodbury formula adds to
        the factorisation (one back-substitution per changed variable, kept in ``factor.columns``, and a
        small dense solve), so the result is the new set's exact solution without refactorising.

        Parameters
        ----------
        factor : KKTFactor
            From :meth:`factorise` on the same ``A``.
        g : numpy.ndarray, shape (n,)
            Gradient of the QP.
        lba, uba : numpy.ndarray, shape (m,)
            Row bounds.
        lbx, ubx : numpy.ndarray, shape (n,)
            Variable bounds (e.g. the measured first node's: any values).
        active : ActiveSet, optional
            The set to solve on (:meth:`sanitised`; default ``factor.active``); its rows must be the
            factorised ones.
        tolerance : float
            Primal feasibility and multiplier sign tolerance of the check [QP units].
        max_changes : int, optional
            Most bound changes the repaired set may make (the largest violations first; default all).

        Returns
        -------
        KKTSolution or None
            None if ``active``'s rows differ from the factorised ones, or the update is singular.
        """
        active = factor.active if active is None else active
        a, mask = factor.a, factor.mask
        if not np.array_equal(active.rows != 0, mask):
            return None
        bound = active.bounds != 0
        d = np.where(bound, 0.0, 1.0 / self.h)
        x_bound = np.where(bound, np.where(active.bounds > 0, ubx, lbx), 0.0)
        row_value = np.where(mask, np.where(active.rows > 0, uba, lba), 0.0)
        rhs = np.where(mask, a @ (x_bound - d * g) - row_value, 0.0)
        nu = sl.cho_solve_banded((factor.cholesky, False), rhs, check_finite=False)
        changed = np.flatnonzero(bound != factor.bound)
        if changed.size:
            U, W = self._columns(factor, changed)
            # freed variables add u u'/h to S, newly bound ones remove it: C^-1 = diag(+-h)
            small = np.diag(np.where(factor.bound[changed], 1.0, -1.0) * self.h[changed]) + U.T @ W
            try:
                nu = nu - W @ np.linalg.solve(small, U.T @ nu)
            except np.linalg.LinAlgError:
                return None
        nu = np.where(mask, nu, 0.0)
        At_nu = a.T @ nu
        x = d * (-g - At_nu) + x_bound
        lam_x = np.where(bound, -(self.h * x + g + At_nu), 0.0)
        return self._checked(active, a @ x, x, nu, lam_x, lba, uba, lbx, ubx, tolerance, max_changes)

    def _columns(self, factor: KKTFactor, changed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``U = M A[:, changed]`` and ``S^-1 U`` (dense, m x k), the new columns solved in one call."""
        new = [j for j in changed if j not in factor.columns]
        if new:
            U = np.zeros((self.m, len(new)))
            for k, j in enumerate(new):
                rows = self._row[self._colind[j]:self._colind[j + 1]]
                U[rows, k] = self._column_values(factor, j) * factor.mask[rows]
            W = sl.cho_solve_banded((factor.cholesky, False), U, check_finite=False)
            for k, j in enumerate(new):
                factor.columns[j] = (U[:, k], W[:, k])
        pairs = [factor.columns[j] for j in changed]
        return np.column_stack([u for u, _ in pairs]), np.column_stack([w for _, w in pairs])

    def _checked(self, active, ax, x, lam_a, lam_x, lba, uba, lbx, ubx, tolerance,
                 max_changes=None) -> KKTSolution:
        """The optimality check and the primal-dual active-set step's repaired guess (``ax = A x``), its
        bound changes limited to the ``max_changes`` largest violations (a damped step: the full one
        overshoots, releasing tens of weakly active bounds that the next step catches again)."""
        rows, bounds = active.rows.copy(), active.bounds.copy()
        free_rows, free_bounds = lba < uba, lbx < ubx  # equalities never leave the active set
        below = free_rows & (rows == 0) & (ax < lba - tolerance)
        above = free_rows & (rows == 0) & (ax > uba + tolerance)
        # a constraint held at its lower bound pulls with a non-positive multiplier, at its upper with a
        # non-negative one: the wrong sign says the optimum lies inside
        dual = max(tolerance, _DUAL_TOLERANCE)
        release_rows = free_rows & (((rows < 0) & (lam_a > dual)) | ((rows > 0) & (lam_a < -dual)))
        # the bounds' violations [QP units] and wrong-signed multipliers, positive where a change is due
        score = np.where(free_bounds & (bounds == 0), np.maximum(lbx - x, x - ubx),
                         np.where(free_bounds & (bounds < 0), lam_x - dual + tolerance,
                                  np.where(free_bounds & (bounds > 0), -lam_x - dual + tolerance, 0.0)))
        due = score > tolerance
        optimal = not (below.any() or above.any() or release_rows.any() or due.any())
        if max_changes is not None and np.count_nonzero(due) > max_changes:
            due[:] = False
            due[np.argpartition(-score, max_changes)[:max_changes]] = True
        rows[below], rows[above], rows[release_rows] = -1, 1, 0
        bounds[due & (bounds != 0)] = 0
        bounds[due & (bounds == 0) & (x < lbx)] = -1
        bounds[due & (bounds == 0) & (x > ubx)] = 1
        return KKTSolution(x=x, lam_a=lam_a, lam_x=lam_x, optimal=optimal, repaired=ActiveSet(rows, bounds))

    def active_set_solve(self, a_nz: np.ndarray, g: np.ndarray, lba: np.ndarray, uba: np.ndarray,
                         lbx: np.ndarray, ubx: np.ndarray, guess: ActiveSet, factor: KKTFactor | None = None,
                         max_factorisations: int = 3, max_steps: int = 10, max_updates: int = 60,
                         max_changes: int | None = None) -> ActiveSetResult:
        """Solve the QP by primal-dual active-set steps from ``guess``: solve, repair, repeat.

        Each step solves on the repaired set with the factorisation at hand, its changed bounds added by
        updates (:meth:`solve`); a new factorisation is made only when the active rows change or more than
        ``max_updates`` bounds have.

        Parameters
        ----------
        a_nz : numpy.ndarray
            Nonzeros of ``A`` (CasADi's CSC order).
        g, lba, uba, lbx, ubx : numpy.ndarray
            The rest of the QP's data.
        guess : ActiveSet
            Starting active set (e.g. the previous sample's).
        factor : KKTFactor, optional
            A factorisation of this ``A`` to start from (then ``max_factorisations`` may be 0).
        max_factorisations : int
            New factorisations allowed.
        max_steps : int
            Active sets tried before giving up.
        max_updates : int
            Changed bounds handled by updates before refactorising.
        max_changes : int, optional
            Most bound changes per step (damped steps, :meth:`solve`; default all).

        Returns
        -------
        ActiveSetResult
        """
        active = self.sanitised(guess, lba, uba, lbx, ubx)
        factorisations = 0
        for step in range(1, max_steps + 1):
            stale = factor is None or not np.array_equal(active.rows != 0, factor.mask) \
                or np.count_nonzero((active.bounds != 0) != factor.bound) > max_updates
            if stale:
                if factorisations == max_factorisations:
                    return ActiveSetResult(factor, active, None, factorisations, step - 1)
                factor, factorisations = self.factorise(a_nz, active), factorisations + 1
                if factor is None:
                    return ActiveSetResult(None, active, None, factorisations, step)
            solution = self.solve(factor, g, lba, uba, lbx, ubx, active, max_changes=max_changes)
            if solution is None:
                return ActiveSetResult(factor, active, None, factorisations, step)
            if solution.optimal:
                return ActiveSetResult(factor, active, solution, factorisations, step)
            active = self.sanitised(solution.repaired, lba, uba, lbx, ubx)
        return ActiveSetResult(factor, active, None, factorisations, max_steps)

    def identified(self, x: np.ndarray, lam_a: np.ndarray, lam_x: np.ndarray, a_nz: np.ndarray, lba: np.ndarray,
                   uba: np.ndarray, lbx: np.ndarray, ubx: np.ndarray) -> ActiveSet:
        """An active-set guess from an interior-point solution: the constraints whose multiplier exceeds
        their slack (the interior-point iterates approach complementarity from the inside, where the
        active constraints' slacks and the inactive ones' multipliers go to zero together).

        Parameters
        ----------
        x, lam_a, lam_x : numpy.ndarray
            The solution and its multipliers (CasADi's convention).
        a_nz : numpy.ndarray
            Nonzeros of ``A``.
        lba, uba, lbx, ubx : numpy.ndarray
            Bounds.

        Returns
        -------
        ActiveSet
        """
        ax = self._A(a_nz, x)
        rows = np.where(-lam_a > ax - lba, -1, np.where(lam_a > uba - ax, 1, 0))
        bounds = np.where(-lam_x > x - lbx, -1, np.where(lam_x > ubx - x, 1, 0))
        return self.sanitised(ActiveSet(rows.astype(np.int8), bounds.astype(np.int8)), lba, uba, lbx, ubx)
