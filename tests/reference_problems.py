"""Shared reference problems with known answers, and random stacks for property tests."""

from __future__ import annotations

import warnings
from fractions import Fraction

import numpy as np

from lexsdp_teach import Task


def slack_example(variant: int = 1) -> list[Task]:
    """Appendix A.1, (111): x <= 3 (priority 1); 0.5 x = 2, -x + 5 <= 0, and x - 3.5 <= 0
    (variant 1) or x <= 0 (variant 2) at priority 2."""
    last = (
        Task.inequality("x - 3.5 <= 0", [1.0], [3.5], priority=2)
        if variant == 1
        else Task.inequality("x <= 0", [1.0], [0.0], priority=2)
    )
    return [
        Task.inequality("x - 3 <= 0", [1.0], [3.0], priority=1),
        Task.equality("0.5 x - 2 = 0", [0.5], [2.0], priority=2),
        Task.inequality("-x + 5 <= 0", [-1.0], [-5.0], priority=2),
        last,
    ]


def uam_like_stack(rng: np.random.Generator, n: int = 10, regularise: bool = True) -> list[Task]:
    """A stack shaped like the thesis's UAM step: 7 levels, inequalities at three of them."""
    tasks = [
        Task.inequality("obstacle", rng.normal(size=(1, n)), [-abs(rng.normal())], priority=1),
        Task.inequality(
            "joint position limits",
            np.vstack([np.eye(n)[:3], -np.eye(n)[:3]]),
            rng.normal(size=6),
            priority=2,
        ),
        Task.inequality(
            "joint velocity limits", rng.normal(size=(4, n)), rng.normal(size=4), priority=3
        ),
        Task.equality("arm CoG", rng.normal(size=(2, n)), rng.normal(size=2), priority=4),
        Task.equality("platform pose", rng.normal(size=(4, n)), rng.normal(size=4), priority=5),
        Task.equality("EE pose", rng.normal(size=(6, n)), rng.normal(size=6), priority=6),
    ]
    if regularise:
        tasks.append(Task.equality("acceleration", np.eye(n), np.zeros(n), priority=7))
    return tasks


def random_stack(
    rng: np.random.Generator,
    n: int,
    levels: int,
    *,
    inequalities: bool = True,
    regularise: bool = True,
) -> list[Task]:
    """Random levels of 1-3 rows each, mixing equality and inequality tasks."""
    tasks = []
    for p in range(1, levels + 1):
        for j in range(int(rng.integers(1, 3))):
            rows = int(rng.integers(1, 4))
            J = rng.normal(size=(rows, n))
            rhs = rng.normal(size=rows)
            if inequalities and rng.random() < 0.5:
                tasks.append(Task.inequality(f"in{p}.{j}", J, rhs, priority=p))
            else:
                tasks.append(Task.equality(f"eq{p}.{j}", J, rhs, priority=p))
    if regularise:
        tasks.append(Task.equality("regularisation", np.eye(n), np.zeros(n), priority=levels + 1))
    return tasks


# ---------------------------------------------------------------------------- references
def found_by_property_search() -> dict[str, tuple[list[Task], tuple | None]]:
    """Stacks the property tests once answered wrongly, ``name -> (tasks, bounds)``.

    * ``far optimum``: a level of two rows parallel to 1e-6 whose optimum lies 1e7 away,
      below a level whose inequality rows the shortcut held active (their multipliers, in units
      of the gradient, were within tolerance of zero, the cost they hid was 1.66);
    * ``soft boundary``: nearly parallel equality and inequality rows in one level and a box
      written with 1e30 and 1e12; the shortcut's point sat 5e5 away with an inequality row on
      its boundary, counted as a two-sided square, and cost 0.16 instead of 0.106;
    * ``two holds together``: rows parallel to 3e-7 whose optimum lies 1e9 away, beyond two
      upper bounds that every solver held active; letting either go alone moves it outwards,
      only both together go inwards (the point cost 0.31 where 0 is reached);
    * ``wedge apex``: two inequality rows parallel to 2e-6 met at the apex of their wedge
      (2.8e5 away), then a contradictory pair along which SDPA drifts to 1e10; its polish took
      the drifted point, not the one nearest to the apex, and the final x broke level 1 (cost
      30.3 instead of 0);
    * ``two wedges``: the same at two levels; the shortcut met level 1 at its apex, 3e5 away,
      though the wedge reaches to within 0.25 of the origin, and SDPA then broke level 1 (cost
      21.8 instead of 0);
    * ``drifting SDP``: a contradictory pair of inequalities leaves a line free; SDPA wanders
      1e10 along it, and a hard row of the level above, far from that point, was left out of
      the level below.
    """
    far = [
        Task.inequality(
            "in1.0",
            [
                [-0.627728644247594, 0.08647052174491614, 0.3821043873164103, 1.0205438168286733],
                [-0.48593310762999503, 0.7488463756835706, 0.540403467104568, 0.455732244917692],
            ],
            [1.5461832365110653, 0.24713142869449606],
            priority=1,
        ),
        Task.equality(
            "eq1.1",
            [
                [-0.1463422783582497, -0.8438531662791834, -0.6352033706465166, 0.8131959320795333],
                [-0.4390268350747491, -2.53155949883755, -1.9056101119395497, 2.4395877962386],
            ],
            [-1.4069120351612538, 0.48338936739628635],
            priority=1,
        ),
        Task.equality(
            "eq2.0",
            [
                [
                    -0.08411049990083701,
                    -0.7876229390650775,
                    -0.20606833263309582,
                    0.16474651678149943,
                ],
                [
                    -0.08411000605969045,
                    -0.7876224052081305,
                    -0.20606988045738603,
                    0.16474806438792164,
                ],
            ],
            [1.3873486101712367, -0.4326981961687602],
            priority=2,
        ),
    ]
    boundary = [
        Task.equality(
            "eq1.0",
            [
                [
                    -0.7753995221728587,
                    -0.4775921087524595,
                    -0.5696269100584991,
                    0.6103757082321899,
                    -1.8311644316073648,
                ],
                [
                    -0.7754001761822636,
                    -0.4775909626340992,
                    -0.5696270878102647,
                    0.6103753315664934,
                    -1.831163000127751,
                ],
            ],
            [0.5261723590436129, 0.9864076476936535],
            priority=1,
        ),
        Task.inequality(
            "in1.1",
            [
                [
                    0.5488329089163277,
                    2.7418254814548444,
                    -0.4979478312299644,
                    -2.0931451155530225,
                    0.20066338883070067,
                ],
                [
                    0.5488335484449339,
                    2.7418250783028633,
                    -0.4979479456166155,
                    -2.093144237042078,
                    0.20066365257300126,
                ],
            ],
            [1.514927263645441, 0.9264467543009105],
            priority=1,
        ),
    ]
    box = (np.full(5, -1e30), np.array([2.0, 1e12, 2.0, 1e12, 2.0]))
    drifting = [
        Task.inequality(
            "in1.0",
            [[0.0, 0.0], [-0.56776961, -0.45264929]],
            [-0.21559716, -2.01998613],
            priority=1,
        ),
        Task.inequality(
            "in2.0",
            [[-0.23193238, -0.86521308], [0.23193238, 0.86521308]],
            [-1.0, -1.0],
            priority=2,
        ),
        Task.equality("eq3.0", [[-0.35263079, -0.28128742]], [-0.66804635], priority=3),
    ]
    parallel = [
        [-0.22049669871786245, 1.920238744661098, -1.1884796569073488, 1.3333368577473992],
        [-0.22049575677272215, 1.9202394600799535, -1.1884795233118588, 1.3333373513575195],
    ]
    together = [
        Task.equality("eq1.0", parallel, [-0.13676581623119285, 0.6564570179090767], priority=1),
        Task.equality("eq2.0", parallel[1:], [0.2994721207963002], priority=2),
    ]
    half_box = (np.full(4, -1e30), np.array([2.0, 1e12, 2.0, 1e12]))
    wedge = [
        Task.inequality(
            "in1.0",
            [[-0.60158422, 0.0191885], [-0.60158318, 0.01918904]],
            [-1.08568354, -1.24426494],
            priority=1,
        ),
        Task.inequality(
            "in2.0",
            [[-0.34288111, 0.69100262], [0.34288111, -0.69100262]],
            [-1.0, -1.0],
            priority=2,
        ),
        Task.equality("eq3.0", [[-0.43131894, 1.21450443]], [-0.78957622], priority=3),
    ]
    two_wedges = [
        Task.inequality(
            "in1.0",
            [
                [-2.5556650313141818, 0.41809884672577885, -0.5677696061279298],
                [-2.5556617083146653, 0.4180990725123921, -0.5677699587587242],
            ],
            [-0.2812874181513504, -0.6680463461089501],
            priority=1,
        ),
        Task.inequality(
            "in2.0",
            [
                [-1.0551505512051214, -0.39080097723465473, 0.48194538850678587],
                [1.0551505512051214, 0.39080097723465473, -0.48194538850678587],
            ],
            [-1.0, -1.0],
            priority=2,
        ),
        Task.inequality(
            "in2.1",
            [
                [-0.19980212906658, 0.024259565076664623, 1.545820851212812],
                [-0.19980239868690733, 0.024259321517985544, 1.5458218535264132],
            ],
            [-0.8864599431605871, -0.291720232439864],
            priority=2,
        ),
        Task.equality(
            "eq3.0",
            [
                [0.8825389674564839, 0.5803500161908991, 0.09151670328235219],
                [0.6701043548284794, -2.8281623068437627, 1.02130681750008],
            ],
            [-0.9596447598081417, -1.6686198426559695],
            priority=3,
        ),
    ]
    return {
        "far optimum": (far, None),
        "two wedges": (two_wedges, None),
        "wedge apex": (wedge, None),
        "two holds together": (together, half_box),
        "soft boundary": (boundary, box),
        "drifting SDP": (drifting, None),
    }


def exact_equality_costs(tasks: list[Task]) -> list[Fraction]:
    r"""Level costs of the strict hierarchy of an equality stack, in exact rational arithmetic.

    Independent of the package: level by level, :math:`\min \|E x - g\|^2` over the affine
    set :math:`x = x_0 + N z` the levels above left (normal equations are exact here), then
    :math:`N \leftarrow N\,\mathrm{null}(E N)`. Entries must be exact in floating point
    (small integers).
    """
    n = tasks[0].n
    x0 = [Fraction(0)] * n
    N = [[Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    costs = []
    for p in sorted({t.priority for t in tasks}):
        E = [[Fraction(v) for v in row] for t in tasks if t.priority == p for row in t.J]
        g = [Fraction(v) for t in tasks if t.priority == p for v in t.rhs]
        k = len(N[0]) if N else 0
        r = [
            gi - sum(e * x for e, x in zip(row, x0, strict=True))
            for row, gi in zip(E, g, strict=True)
        ]
        if k:
            EN = _matmul(E, N)
            ENt = _transpose(EN)
            z = _solve_consistent(
                _matmul(ENt, EN), [sum(a * b for a, b in zip(col, r, strict=True)) for col in ENt]
            )
            x0 = [x + sum(N[i][j] * z[j] for j in range(k)) for i, x in enumerate(x0)]
            B = _null_basis(EN, k)
            N = _matmul(N, B) if B else []
        res = [
            sum(e * x for e, x in zip(row, x0, strict=True)) - gi
            for row, gi in zip(E, g, strict=True)
        ]
        costs.append(sum(v * v for v in res))
    return costs


def _transpose(M):
    return [list(col) for col in zip(*M, strict=True)] if M else []


def _matmul(A, B):
    Bt = _transpose(B)
    return [[sum(a * b for a, b in zip(row, col, strict=True)) for col in Bt] for row in A]


def _rref(M, cols: int):
    M = [row[:] for row in M]
    pivots, r = [], 0
    for c in range(cols):
        pivot = next((i for i in range(r, len(M)) if M[i][c] != 0), None)
        if pivot is None:
            continue
        M[r], M[pivot] = M[pivot], M[r]
        M[r] = [v / M[r][c] for v in M[r]]
        for i in range(len(M)):
            if i != r and M[i][c] != 0:
                M[i] = [a - M[i][c] * b for a, b in zip(M[i], M[r], strict=True)]
        pivots.append(c)
        r += 1
    return M, pivots


def _null_basis(M, k: int):
    """Columns spanning the null space of M (exact), as a k x (k - rank) matrix."""
    R, pivots = _rref(M, k) if M else ([], [])
    free = [c for c in range(k) if c not in pivots]
    basis = []
    for f in free:
        v = [Fraction(0)] * k
        v[f] = Fraction(1)
        for row, pc in zip(R, pivots, strict=False):
            v[pc] = -row[f]
        basis.append(v)
    return _transpose(basis) if basis else []


def _solve_consistent(A, b):
    """One solution of the consistent system A z = b (exact)."""
    k = len(A[0]) if A else 0
    R, pivots = _rref([row + [bi] for row, bi in zip(A, b, strict=True)], k)
    z = [Fraction(0)] * k
    for row, pc in zip(R, pivots, strict=False):
        z[pc] = row[k]
    return z


class ReferenceFailed(RuntimeError):
    """The reference itself could not solve a level (the example is then skipped)."""


def cvxpy_cascade_costs(
    tasks: list[Task], bounds=None, slack_weight: float = 1.0, tol: float = 1e-7
) -> list[float]:
    r"""Level costs of the strict hierarchy by a plain cvxpy cascade, independent of the package.

    Each level: :math:`\min \|E x - g\|^2 + \rho\|w\|^2` s.t. :math:`C x - w \le d`, the box,
    the kept inequality rows of the levels above, and :math:`Q^\top x = Q^\top x^*_{above}` with
    :math:`Q` an orthonormal basis of the *row space* of every row locked above (found by an SVD
    with a relative cutoff), so that a row repeated below adds no constraint. Rows with rhs
    ``+inf`` are dropped, and so are rows and bounds farther than 1e8 from the origin (they
    are never active on these small stacks, and left in they spoil Clarabel's accuracy: this
    reference is plain, not robust).
    """
    import cvxpy as cp

    n = tasks[0].n
    locked = np.zeros((0, n))
    kept_C, kept_d = np.zeros((0, n)), np.zeros(0)
    costs, x_prev = [], np.zeros(n)
    for p in sorted({t.priority for t in tasks}):
        level = [t for t in tasks if t.priority == p]
        E = np.vstack([t.J for t in level if t.is_equality] or [np.zeros((0, n))])
        g = np.concatenate([t.rhs for t in level if t.is_equality] or [np.zeros(0)])
        C = np.vstack([t.J for t in level if not t.is_equality] or [np.zeros((0, n))])
        d = np.concatenate([t.rhs for t in level if not t.is_equality] or [np.zeros(0)])
        with np.errstate(divide="ignore", invalid="ignore"):
            live = np.isfinite(d) & ~(d / np.linalg.norm(C, axis=1) > 1e8)
        x = cp.Variable(n)
        cons, cost = [], 0.0
        if live.any():
            w = cp.Variable(int(live.sum()))
            cons.append(C[live] @ x - w <= d[live])
            cost = slack_weight * cp.sum_squares(w)
        if kept_C.shape[0]:
            cons.append(kept_C @ x <= kept_d)
        if bounds is not None:
            lo, up = (np.broadcast_to(v, (n,)).astype(float) for v in bounds)
            lo_live, up_live = np.abs(lo) < 1e8, np.abs(up) < 1e8
            cons += [x[lo_live] >= lo[lo_live], x[up_live] <= up[up_live]]
        Q = _row_space(locked)
        if Q.shape[1]:
            cons.append(Q.T @ x == Q.T @ x_prev)
        if E.shape[0]:
            cost = cost + cp.sum_squares(E @ x - g)
        problem = cp.Problem(cp.Minimize(cost), cons)
        for tolerance in (1e-12, 1e-9):
            try:
                with warnings.catch_warnings():
                    # an inaccurate status is read below: the looser tolerance is tried next
                    warnings.filterwarnings("ignore", "Solution may be inaccurate")
                    problem.solve(
                        solver=cp.CLARABEL,
                        tol_gap_abs=tolerance,
                        tol_gap_rel=tolerance,
                        tol_feas=tolerance,
                    )
            except cp.error.SolverError:
                continue
            if problem.status == cp.OPTIMAL:
                break
        if problem.status != cp.OPTIMAL or x.value is None:
            raise ReferenceFailed(f"the reference cascade failed at priority {p}")
        xs = np.asarray(x.value, dtype=float)
        if Q.shape[1] and np.max(np.abs(Q.T @ (xs - x_prev))) > 1e-7:
            # a point far out (1e11 where a bound of 1e12 was left out) keeps the rows above
            # only to the solver's relative tolerance: not to the 1e-6 the costs are compared to
            raise ReferenceFailed(f"the reference cascade lost the levels above at priority {p}")
        res_in = C @ xs - d
        viol = live & (res_in > tol * np.maximum(1.0, np.linalg.norm(C, axis=1)))
        keep = live & ~viol
        locked = np.vstack([locked, E, C[viol]])
        kept_C = np.vstack([kept_C, C[keep]])
        kept_d = np.concatenate([kept_d, np.maximum(d[keep], C[keep] @ xs)])
        x_prev = xs
        r_e = E @ xs - g
        costs.append(float(r_e @ r_e + slack_weight * np.sum(np.maximum(res_in[live], 0) ** 2)))
    return costs


def _row_space(M: np.ndarray) -> np.ndarray:
    if M.shape[0] == 0:
        return np.zeros((M.shape[1], 0))
    norms = np.linalg.norm(M, axis=1)
    S = M[norms > 0] / norms[norms > 0, None]
    if S.shape[0] == 0:
        return np.zeros((M.shape[1], 0))
    _, s, Vt = np.linalg.svd(S, full_matrices=False)
    return Vt[s > 1e-9].T


# Table 2 of the thesis: the UAM priorities in navigation and in manipulation
TABLE2 = {
    "navigation": {
        "obstacle": 1,
        "joint_position_limits": 2,
        "joint_velocity_limits": 3,
        "arm_cog": 4,
        "platform_pose": 5,
        "ee_pose": 6,
    },
    "manipulation": {
        "obstacle": 1,
        "joint_position_limits": 2,
        "joint_velocity_limits": 3,
        "arm_cog": 6,
        "platform_pose": 5,
        "ee_pose": 4,
    },
}
