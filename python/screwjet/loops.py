"""Higher-order local mobility of a single closed loop (MATH.md §7.2).

A single loop of n one-DOF joints closes when the chain that runs through all of them
returns to ground, f(q) = exp(Y_1 q_1) ... exp(Y_n q_n) = I. Along any motion in the loop's
configuration space the terminal twist and all its time derivatives vanish:

    order 1:  J q' = 0
    order 2:  J q'' + F_2(q') = 0,   F_2(x) = sum_{j<i} [S_j, S_i] x_j x_i
    order k:  J q^(k) + F_k(q', ..., q^(k-1)) = 0

with J the spatial Jacobian at q and F_k the (k-1)-th time derivative of the spatial twist
with q^(k) = 0 (the O(n k^2) recursion of MATH.md §6, :func:`screwjet.twist_derivatives`).
Order k is solvable for q^(k) iff the cokernel part P F_k vanishes (P the orthogonal
projector onto the complement of image J). The tangent directions q' that extend to order
k shrink with k; :func:`local_mobility` finds them as a union of subspaces, the motion
branches through q.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ._core import MAX_ORDER, Chain, fk, jacobian, twist_derivatives
from ._linalg import (
    as_configuration,
    as_order,
    as_screws,
    as_tol,
    canonical_basis,
    canonical_sign,
    readonly,
    second_order_forms,
    svd_split,
)

#: Default relative tolerance of the rank and compatibility decisions.
DEFAULT_TOL = 1e-8
#: Default tolerance of the closure check |f(q) - I| (lengths relative to the loop's size).
DEFAULT_CLOSURE_TOL = 1e-9
#: Highest order local_mobility can check (F_k needs twist derivatives of order k - 1).
MAX_MOBILITY_ORDER = MAX_ORDER + 1


@dataclass(frozen=True, eq=False)
class Loop:
    """A single closed loop of one-DOF joints.

    Attributes
    ----------
    chain : Chain
        The serial chain through all joints, from ground back to ground (home = I): the
        loop closes at q iff ``fk(chain, q) = I``.
    screws : (6, n) array
        The joint screws Y_i (w, v) in the spatial frame at the closed configuration q = 0.
    """

    chain: Chain
    screws: np.ndarray

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.screws.shape[1]

    @classmethod
    def from_spatial(cls, screws, home=None, tol: float = DEFAULT_CLOSURE_TOL) -> Loop:
        """A loop from its joint screws at a closed configuration.

        Parameters
        ----------
        screws : (6, n) array
            Y_i = (w_i, v_i) in the spatial frame, one per column, in the order the loop
            runs through the joints (ground, body 1, ..., body n - 1, ground). q = 0 is the
            configuration they describe: exp(Y_1 q_1) ... exp(Y_n q_n) = I at q = 0, so any
            set of screws is a closed loop at q = 0; the geometry (which configurations
            nearby close too) is what :func:`local_mobility` analyses.
        home : (4, 4) array, optional
            The pose of the last body at q = 0, if the screws come from a serial chain
            description: it must be the identity (the last body is ground).
        tol : float
            Tolerance of the check home = I: rotation entries within tol, translation
            within tol * max(1, the largest |v_i|).

        Raises
        ------
        ValueError
            For an empty set of screws, a wrong shape, NaN/inf, screws a Chain rejects
            (axes not of unit length, zero screws), or a home pose that is not the identity
            ("the screws do not close the loop").
        """
        Y = as_screws(screws)
        tol = as_tol(tol)
        if home is not None:
            H = np.asarray(home, dtype=float)
            if H.shape != (4, 4):
                raise ValueError(f"home: expected a (4, 4) pose, got shape {H.shape}")
            if not np.all(np.isfinite(H)):
                raise ValueError("home: contains NaN or inf")
            size = max(1.0, float(np.abs(Y[3:]).max()))
            rot_err = float(np.abs(H[:3, :3] - np.eye(3)).max())
            pos_err = float(np.abs(H[:3, 3]).max())
            if rot_err > tol or pos_err > tol * size or np.abs(H[3] - [0, 0, 0, 1]).max() > tol:
                raise ValueError(
                    "the screws do not close the loop: a loop needs the last body's pose "
                    f"home = I at q = 0, got rotation error {rot_err:.3g} and translation "
                    f"{H[:3, 3].tolist()}"
                )
        chain = Chain.from_spatial(Y, np.eye(4))
        return cls(chain, readonly(Y))


@dataclass(frozen=True, eq=False)
class CompatibilityCondition:
    """One compatibility condition of the loop constraints (MATH.md §7.2).

    Attributes
    ----------
    order : int
        k: the order-k constraint J q^(k) + F_k(q', ..., q^(k-1)) = 0.
    directions : (n, m) array
        The tangent directions q' it was evaluated on (all of ker J for the order-2 forms,
        a candidate branch otherwise; a subspace is checked on sample directions).
    residual : float
        The largest relative cokernel residual |P F_k| / max(|F_k|, c^k) found, after
        solving for the free parameters of q'', ..., q^(k-1) (c the largest joint screw
        norm, at least 1); at order 2 on ker J, the largest entry of the forms relative to
        the bracket size.
    satisfied : bool
        residual <= the tolerance (``LocalMobility.tol``).
    forms : (c, d1, d1) array or None
        Order 2 on ker J only: the symmetric matrices A_l of the quadratic forms
        a -> u_l^T F_2(K a) = a^T A_l a, u_l the cokernel basis, K the ker J basis.
    """

    order: int
    directions: np.ndarray
    residual: float
    satisfied: bool
    forms: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class LocalMobility:
    """Local (finite) mobility of a closed loop at a configuration.

    Attributes
    ----------
    first_order_dof : int
        dim ker J, the first-order (instantaneous) mobility.
    dof : int
        The local DOF: the largest dimension of a branch (0 if rigid).
    kind : str
        'regular' (one branch, all of ker J, or a rigid structure with ker J = 0),
        'bifurcation' (two or more branches), 'shaky' (dof < first_order_dof, at most one
        branch; includes infinitesimally mobile but rigid structures, dof 0).
    branches : list of (n, d) arrays
        Orthonormal bases of the tangent spaces of the motion branches through q (the
        directions q' that satisfy every compatibility condition up to ``order``).
    kernel : (n, first_order_dof) array
        Orthonormal basis K of ker J.
    cokernel : (6, 6 - rank J) array
        Orthonormal basis of the complement of image J.
    conditions : tuple of CompatibilityCondition
        Every condition evaluated, by order.
    order : int
    tol : float
    notes : tuple of str
        What was approximated (see :func:`local_mobility`, Notes).
    """

    first_order_dof: int
    dof: int
    kind: str
    branches: list
    kernel: np.ndarray
    cokernel: np.ndarray
    conditions: tuple
    order: int
    tol: float
    notes: tuple = ()


class _Context:
    """The loop's linearization at q and the F_k evaluations built on it."""

    def __init__(self, loop: Loop, q: np.ndarray, tol: float):
        self.chain = loop.chain
        self.q = q
        self.n = loop.n
        self.tol = tol
        self.J = jacobian(self.chain, q, "spatial")
        self.rank, _, self.U, self.K = svd_split(self.J, tol)
        self.Jpinv = np.linalg.pinv(self.J, rcond=tol)
        self.c = max(1.0, float(np.linalg.norm(self.J, axis=0).max()))

    def F(self, derivs: list[np.ndarray]) -> np.ndarray:
        """F_k(q', ..., q^(k-1)) = d^(k-1) V / dt^(k-1) with q^(k) = 0, k = len(derivs) + 1."""
        qs = np.vstack([self.q, *derivs, np.zeros(self.n)])
        return twist_derivatives(self.chain, qs, "spatial")[-1]

    def residual(self, F: np.ndarray, k: int) -> np.ndarray:
        """Cokernel coordinates U^T F_k, relative to max(|F_k|, c^k)."""
        return (self.U.T @ F) / max(float(np.linalg.norm(F)), self.c**k)

    def derivatives(self, e: np.ndarray, zs: list[np.ndarray]):
        """q' = e, q^(m) = -J^+ F_m + K z_m (m = 2..len(zs) + 1) and the relative cokernel
        residuals of orders 2..len(zs) + 2."""
        derivs = [e]
        res = []
        for m in range(2, len(zs) + 3):
            F = self.F(derivs)
            res.append(self.residual(F, m))
            if m - 2 < len(zs):
                derivs.append(-self.Jpinv @ F + self.K @ zs[m - 2])
        return derivs, res


def _extend_line(ctx: _Context, e: np.ndarray, order: int) -> dict[int, float]:
    """Relative residual of every order 2..order along q' = e (|e| = 1), after solving
    for the free parameters z_m (q^(m) = -J^+ F_m + K z_m). Stops at the first order that
    fails; the returned dict then ends there."""
    d1 = ctx.K.shape[1]
    out: dict[int, float] = {}
    _, res = ctx.derivatives(e, [])
    out[2] = float(np.linalg.norm(res[0]))
    if out[2] > ctx.tol:
        return out
    zs: list[np.ndarray] = []
    for k in range(3, order + 1):
        # order k: the residual is exactly affine in the newest parameter z_{k-1}
        def r_new(z, zs=zs):
            return ctx.derivatives(e, [*zs, z])[1][-1]

        r0 = r_new(np.zeros(d1))
        L = np.column_stack([r_new(np.eye(d1)[j]) - r0 for j in range(d1)])
        z, *_ = np.linalg.lstsq(L, -r0, rcond=None)
        rk = float(np.linalg.norm(r_new(z)))
        if rk <= ctx.tol:
            zs.append(z)
            out[k] = rk
            continue
        # the earlier choices (minimum norm) may be the obstruction: solve orders 3..k jointly
        # (polynomial in all z's) by nonlinear least squares from the sequential solution
        x0 = np.concatenate([*zs, z])

        def joint(x):
            zz = list(x.reshape(-1, d1))
            return np.concatenate(ctx.derivatives(e, zz)[1][1:])

        sol = least_squares(joint, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=400)
        zz = list(sol.x.reshape(-1, d1))
        res = ctx.derivatives(e, zz)[1]
        worst = max(float(np.linalg.norm(r)) for r in res[1:])
        out[k] = worst
        if worst > ctx.tol:
            return out
        zs = zz
    return out


def _sequential_residuals(ctx: _Context, e: np.ndarray, order: int) -> np.ndarray:
    """All relative cokernel residuals of orders 2..order along q' = e with the
    minimum-norm least-squares choice of every free parameter (a smooth function of e,
    for searching)."""
    d1 = ctx.K.shape[1]
    zs: list[np.ndarray] = []
    for _ in range(3, order + 1):

        def r_new(z, zs=zs):
            return ctx.derivatives(e, [*zs, z])[1][-1]

        r0 = r_new(np.zeros(d1))
        L = np.column_stack([r_new(np.eye(d1)[j]) - r0 for j in range(d1)])
        zs.append(np.linalg.lstsq(L, -r0, rcond=None)[0])
    return np.concatenate(ctx.derivatives(e, zs)[1])


def _samples(m: int) -> np.ndarray:
    """Deterministic unit sample directions in R^m: the axes, their sum, 2m random ones."""
    rng = np.random.default_rng(20140301)
    A = np.vstack([np.eye(m), np.ones((1, m)), rng.standard_normal((2 * m, m))])
    return A / np.linalg.norm(A, axis=1, keepdims=True)


def _check_subspace(ctx: _Context, E: np.ndarray, order: int) -> tuple[bool, dict[int, float]]:
    """Whether every direction of span(E) extends to ``order`` (sampled for dim >= 2)."""
    worst: dict[int, float] = {}
    ok = True
    for a in _samples(E.shape[1]):
        res = _extend_line(ctx, E @ a, order)
        for k, r in res.items():
            worst[k] = max(worst.get(k, 0.0), r)
        if max(res) < order or max(res.values()) > ctx.tol:
            ok = False
            break
    return ok, worst


def _contains(E: np.ndarray, x: np.ndarray, tol: float = 1e-6) -> bool:
    return np.linalg.norm(x - E @ (E.T @ x)) <= tol * np.linalg.norm(x)


def _merge(lines: list[np.ndarray], is_branch) -> list[np.ndarray]:
    """Union of subspaces from zero directions: join spans while is_branch(span) holds."""
    spaces: list[np.ndarray] = []
    for x in lines:
        if any(_contains(E, x) for E in spaces):
            continue
        for i, E in enumerate(spaces):
            cand = np.linalg.qr(np.column_stack([E, x]))[0]
            if is_branch(cand):
                spaces[i] = cand
                break
        else:
            spaces.append(x.reshape(-1, 1) / np.linalg.norm(x))
    changed = True
    while changed:
        changed = False
        for i in range(len(spaces)):
            for j in range(i + 1, len(spaces)):
                cand = np.linalg.qr(np.column_stack([spaces[i], spaces[j]]))[0]
                U, s, _ = np.linalg.svd(cand, full_matrices=False)
                cand = U[:, s > 1e-6]
                if cand.shape[1] == spaces[i].shape[1] + spaces[j].shape[1] and is_branch(cand):
                    spaces[i] = cand
                    del spaces[j]
                    changed = True
                    break
            if changed:
                break
    return spaces


def _sphere_zeros(fun, m: int, n_starts: int, threshold: float, seed: int = 7) -> list[np.ndarray]:
    """Unit vectors a in R^m with |fun(a)| <= threshold, by least squares from
    deterministic starts (fun is homogeneous: it is evaluated on a / |a|)."""
    rng = np.random.default_rng(seed)
    found: list[np.ndarray] = []
    starts = np.vstack([np.eye(m), rng.standard_normal((n_starts, m))])
    for a0 in starts:
        a0 = a0 / np.linalg.norm(a0)

        def f(a):
            nrm = np.linalg.norm(a)
            return np.concatenate([fun(a / nrm), [nrm**2 - 1.0]])

        sol = least_squares(f, a0, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=100 * (m + 1))
        a = sol.x / np.linalg.norm(sol.x)
        if np.linalg.norm(fun(a)) <= threshold and not any(abs(a @ b) > 1 - 1e-9 for b in found):
            found.append(canonical_sign(a))
    return found


def _binary_roots(A: np.ndarray, tol: float) -> list[np.ndarray] | None:
    """Common real root lines of binary quadratic forms a^T A_l a (A: (L, 2, 2)), as unit
    2-vectors; None if all forms vanish identically."""
    C = np.stack([A[:, 0, 0], 2 * A[:, 0, 1], A[:, 1, 1]], axis=1)  # on (a1^2, a1 a2, a2^2)
    _, s, Vt = np.linalg.svd(C, full_matrices=True)
    scale = s[0] if s.size else 0.0
    r = int(np.sum(s > tol)) if scale > tol else 0
    if r == 0:
        return None
    cands: list[np.ndarray] = []
    if r == 1:
        c = Vt[0] * s[0]
        M = np.array([[c[0], c[1] / 2], [c[1] / 2, c[2]]])
        lam, V = np.linalg.eigh(M)  # ascending
        big = max(abs(lam[0]), abs(lam[1]))
        if abs(lam[0]) <= tol * big or abs(lam[1]) <= tol * big:
            k = 0 if abs(lam[0]) < abs(lam[1]) else 1
            cands.append(V[:, k])  # a double root line
        elif lam[0] < 0 < lam[1]:
            for sg in (1.0, -1.0):
                cands.append(V[:, 0] * np.sqrt(lam[1]) + sg * V[:, 1] * np.sqrt(-lam[0]))
    elif r == 2:
        nv = Vt[2]  # m(a) = (a1^2, a1 a2, a2^2) must be proportional to nv
        a = np.array([nv[0], nv[1]]) if abs(nv[0]) >= abs(nv[2]) else np.array([nv[1], nv[2]])
        cands.append(a)
    out = []
    for a in cands:
        a = canonical_sign(a / np.linalg.norm(a))
        if max(abs(a @ Al @ a) for Al in A) <= tol * max(1.0, scale) * 10:
            out.append(a)
    return out


def _quadric_cone(rel: np.ndarray, tol: float) -> tuple[list[np.ndarray], int, str]:
    """Common zero set of the quadratic forms a^T A_l a on R^m (rel: (L, m, m), relative
    entries) as a union of subspaces: least squares on the unit sphere from deterministic
    starts, merged where every form vanishes on the span (polarization). Returns the
    subspaces (m, d), the dimension of the cone if it is curved (0 otherwise) and a note."""
    m = rel.shape[1]

    def forms_at(a):
        return np.einsum("a,lab,b->l", a, rel, a)

    def vanishes_on(E):
        return float(np.abs(np.einsum("ia,lij,jb->lab", E, rel, E)).max()) <= 10 * tol

    lines = _sphere_zeros(forms_at, m, 8 * m + 8, 10 * tol)
    spaces = _merge(lines, vanishes_on)
    more = _sphere_zeros(forms_at, m, 8 * m + 8, 10 * tol, seed=8)
    cone_dim = 0
    if any(not any(_contains(E, x) for E in spaces) for x in more):
        # a second batch of starts finds new lines: a curved cone, whose dimension at its
        # (smooth) sample points is m - rank of the gradients (A_l a)_l
        lines = lines + [x for x in more if not any(abs(x @ y) > 1 - 1e-9 for y in lines)]
        cone_dim = max(
            m - int(np.linalg.matrix_rank(np.einsum("lab,b->la", rel, a), tol=1e-6)) for a in lines
        )
        spaces = _merge(lines, vanishes_on)
        note = (
            f"d1 = {m}: the order-2 cone in ker J is not a finite union of subspaces (a "
            f"curved cone of dimension {cone_dim}); the branches are {len(spaces)} sampled "
            "lines of it (least squares on the sphere) and dof is the cone's dimension"
        )
        return spaces, cone_dim, note
    note = (
        f"d1 = {m}: order-2 zero set found by least squares on the sphere ({len(lines)} zero "
        f"directions, merged into {len(spaces)} subspaces)"
    )
    return spaces, 0, note


def local_mobility(
    loop: Loop,
    q,
    order: int = 3,
    tol: float = DEFAULT_TOL,
    closure_tol: float = DEFAULT_CLOSURE_TOL,
) -> LocalMobility:
    """Higher-order local mobility of a single closed loop at q (MATH.md §7.2).

    Parameters
    ----------
    loop : Loop
    q : (n,) array
        A closed configuration: fk(loop.chain, q) = I within ``closure_tol``.
    order : int
        Highest order of the loop constraints to check, 1..MAX_MOBILITY_ORDER (default 3).
    tol : float
        Relative tolerance of every decision: rank of J (singular values above
        ``tol * s_max``), vanishing of the order-2 forms (relative to the size of the
        brackets max_ij |S_i||S_j|), and of the cokernel residuals |P F_k| relative to
        max(|F_k|, c^k) (c the largest joint screw norm, at least 1).
    closure_tol : float
        Rotation entries of fk(q) within closure_tol of I, translation within
        closure_tol * max(1, largest |v_i|).

    Returns
    -------
    LocalMobility
        ``first_order_dof``, ``dof``, ``kind``, ``branches``, the bases ``kernel`` and
        ``cokernel`` and the ``conditions`` evaluated at each order.

    Raises
    ------
    ValueError
        If loop is not a Loop, q has the wrong shape or NaN/inf, q does not close the loop,
        or order/tol are out of range.

    Notes
    -----
    With K (n, d1) a basis of ker J and u_l (l = 1..c) a basis of the complement of
    image J:

    1. **Order 2.** The quadratic forms a -> u_l^T F_2(K a), F_2(x) = sum_{j<i} [S_j, S_i]
       x_j x_i (MATH.md §6, equal to ``twist_derivatives(chain, [q, x, 0])[1]``). If they
       all vanish the whole ker J passes order 2; d1 = 1 and a nonzero form: rigid;
       d1 = 2: the exact common real root lines of the binary forms; d1 >= 3: the common
       zero set as a union of subspaces, found by least squares on the unit sphere from
       deterministic starts and merged where all forms vanish on the span (polarization).
    2. **Orders 3..order**, per candidate (each direction of a subspace candidate is checked
       on sample directions): q'' = -J^+ F_2(x) + K z_2 and the order-3 condition
       P F_3(x, q'') = 0 is affine in z_2; its linear part comes from evaluating it at the
       unit vectors (exact, the map being affine), and it is solvable iff the residual of the
       least-squares solution vanishes. Higher orders likewise with the newest parameter;
       when the minimum-norm choices of the earlier ones leave a residual, all parameters
       are solved for jointly (the conditions are polynomial in them) by nonlinear least
       squares before a failure is declared. A subspace candidate that fails is searched
       for directions that pass (least squares on its unit sphere, then merging).
    3. Kind: regular (a single branch, all of ker J), bifurcation (two or more branches),
       shaky (dof < first_order_dof, at most one branch).

    Limits: a branch passing every order up to ``order`` is reported as mobile, a
    necessary condition (a loop rigid at order ``order + 1`` or beyond is reported mobile:
    raise ``order``); for d1 >= 3 and for subspace candidates failing at order >= 3 the
    zero set is found by sampling and local search, so a branch whose tangent set is a
    curved cone (not a finite union of subspaces) is reported as the sampled lines it
    contains, with a note; a subspace is accepted when its sample directions pass.
    """
    if not isinstance(loop, Loop):
        raise ValueError(
            f"loop: expected a screwjet Loop (Loop.from_spatial), got {type(loop).__name__}"
        )
    q = as_configuration(q, loop.n)
    order = as_order(order, 1, MAX_MOBILITY_ORDER)
    tol = as_tol(tol)
    closure_tol = as_tol(closure_tol, "closure_tol")
    T = fk(loop.chain, q)
    size = max(1.0, float(np.abs(loop.screws[3:]).max()))
    rot_err = float(np.abs(T[:3, :3] - np.eye(3)).max())
    pos_err = float(np.abs(T[:3, 3]).max())
    if rot_err > closure_tol or pos_err > closure_tol * size:
        raise ValueError(
            "q does not close the loop: expected fk(q) = I (a closed configuration), got "
            f"rotation error {rot_err:.3g} and translation error {pos_err:.3g} "
            f"(closure_tol={closure_tol:g})"
        )
    ctx = _Context(loop, q, tol)
    K, U = ctx.K, ctx.U
    d1 = K.shape[1]
    conditions: list[CompatibilityCondition] = []
    notes: list[str] = []
    cone_dim = 0  # > 0: the order-2 zero set is a curved cone of that dimension

    # ---- order 2 on ker J ------------------------------------------------------------
    candidates: list[np.ndarray] = []
    if d1 == 0:
        notes.append("ker J = 0: the loop is rigid at first order (a structure)")
    elif order == 1:
        candidates = [K]
        notes.append("order 1: the branches are ker J, no higher order checked")
    else:
        S = ctx.J
        norms = np.linalg.norm(S, axis=0)
        bscale = float(np.outer(norms, norms).max())
        A = np.einsum("ia,lij,jb->lab", K, second_order_forms(S, U), K)  # (c, d1, d1)
        rel = A / bscale
        worst = float(np.abs(rel).max()) if rel.size else 0.0
        vanish = worst <= tol
        conditions.append(CompatibilityCondition(2, readonly(K), worst, vanish, readonly(A)))
        if vanish:
            candidates = [K]
        elif d1 == 1:
            notes.append("d1 = 1 and a nonzero order-2 form: rigid at order 2")
        elif d1 == 2:
            roots = _binary_roots(rel, tol)
            candidates = [(K @ a).reshape(-1, 1) for a in (roots or [])]
            if not candidates:
                notes.append("the order-2 binary forms have no common real root: rigid")
        else:
            spaces, cone_dim, note = _quadric_cone(rel, tol)
            candidates = [K @ E for E in spaces]
            notes.append(note)

    # ---- orders 3..order per candidate -----------------------------------------------
    branches: list[np.ndarray] = []
    if order >= 3:
        for E in candidates:
            E = np.linalg.qr(E)[0]
            ok, worst = _check_subspace(ctx, E, order)
            for k in sorted(worst):
                if k >= 3:
                    conditions.append(
                        CompatibilityCondition(k, readonly(E), worst[k], worst[k] <= tol)
                    )
            if ok:
                branches.append(E)
                continue
            if E.shape[1] == 1:
                continue
            # search the candidate for directions that pass
            m = E.shape[1]

            def final_residual(a, E=E):
                return _sequential_residuals(ctx, E @ a, order)

            lines = _sphere_zeros(final_residual, m, 4 * m + 4, tol)
            sub = _merge([E @ a for a in lines], lambda F: _check_subspace(ctx, F, order)[0])
            notes.append(
                f"a {m}-dimensional candidate fails at order <= {order}; "
                f"{len(sub)} sub-branches found by search"
            )
            for F in sub:
                ok2, worst2 = _check_subspace(ctx, F, order)
                for k in sorted(worst2):
                    if k >= 3:
                        conditions.append(
                            CompatibilityCondition(k, readonly(F), worst2[k], worst2[k] <= tol)
                        )
                if ok2:
                    branches.append(F)
    else:
        branches = [np.linalg.qr(E)[0] for E in candidates]

    # drop branches contained in others, canonical bases
    branches.sort(key=lambda E: -E.shape[1])
    kept: list[np.ndarray] = []
    for E in branches:
        if not any(all(_contains(F, x) for x in E.T) for F in kept):
            kept.append(E)
    branches = [readonly(canonical_basis(E)) for E in kept]
    dof = max((E.shape[1] for E in branches), default=0)
    if cone_dim and len(branches) >= 2:
        dof = max(dof, cone_dim)
    if len(branches) >= 2:
        kind = "bifurcation"
    elif dof < d1:
        kind = "shaky"
    else:
        kind = "regular"
    return LocalMobility(
        first_order_dof=d1,
        dof=dof,
        kind=kind,
        branches=branches,
        kernel=readonly(K),
        cokernel=readonly(U),
        conditions=tuple(conditions),
        order=order,
        tol=tol,
        notes=tuple(notes),
    )
