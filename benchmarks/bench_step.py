r"""Time one control step of the UAM task stack for every method and backend.

Run from the repository root::

    python benchmarks/bench_step.py

Stacks (see :mod:`stacks`): the real UAM step at two states of the mission (navigation and
manipulation), and synthetic stacks of the same shape with n = 10, 30 and 100 unknowns.

Each configuration (a method, a backend, options) is timed on the same stack again and again,
*interleaved* with the reference: DAQP's hierarchical solver called directly on the stacked
rows (:func:`daqp_reference`). Medians are reported, and each as a ratio to the reference's
median over the same repetitions, so that the ratios stay meaningful on a busy machine where
the absolute times wander. The first call of each configuration is timed apart (``first``):
it includes what is built once and kept (solver workspaces, compiled cvxpy models).

Peak memory is ``tracemalloc``'s peak during one call: allocations made through Python
(numpy arrays included), not the solvers' internal C/Rust memory.

Accuracy: every strict-hierarchy configuration must give the same :math:`\ddot q` as the
lexicographic QP through the level-by-level cascade with Clarabel (the package's default) to
1e-6 in the max norm; the script exits with status 1 if one does not. ``ls`` (equality tasks
only) and ``wqp`` (weights instead of priorities) solve other problems: their difference is
shown, not checked.

Linear algebra runs single-threaded (``OPENBLAS_NUM_THREADS=1`` etc., unless already set): a
controller runs one step at a time, and threads only add noise at these sizes.

Second reference: DAQP's call alone on arrays prepared outside the timed region (``DAQP solver
call only``); each row also reports ``ratio_to_raw_daqp``, its time over that call's. The
configurations ``... kept Stack`` keep one :class:`lexsdp_teach.Stack` between calls, as a
control loop does.

Writes the table to the terminal and everything to ``benchmarks/results/bench_step.json``
(``targets`` holds, per stack, the goals of the kept-stack issue measured in the run, and
``meta.commit`` the commit it was run at).
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import datetime  # noqa: E402
import functools  # noqa: E402
import importlib.metadata  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import daqp  # noqa: E402
import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from stacks import synthetic_stack, uam_stacks  # noqa: E402

import lexsdp_teach as lt  # noqa: E402
from lexsdp_teach.backends import available_backends, daqp_  # noqa: E402
from lexsdp_teach.methods.cascade import run_cascade  # noqa: E402
from lexsdp_teach.tasks import check_bounds, group_levels  # noqa: E402

RESULTS = HERE / "results" / "bench_step.json"
BEFORE_CERTIFICATION = HERE / "results" / "bench_step_before_certification.json"
"""The full run stored at b5740be, before every level was certified (issue 10's baseline)."""
TOLERANCE = 1e-6


# ---------------------------------------------------------------------------- the reference
def daqp_arrays(tasks, bounds) -> dict:
    r"""The arrays DAQP's hierarchical solver takes, for a stack and a box.

    The rows of all tasks are stacked in priority order, each normalised to unit norm, with its
    own soft weight :math:`\rho_0/\|a_i\|^2` so that every residual counts as in (39); the box
    is the first level; :math:`H = I` breaks ties. Rows of zeros (a task restricted to columns
    that do not move it) are left out: their residual does not depend on :math:`x`.
    """
    order = sorted(tasks, key=lambda t: t.priority)
    n = order[0].n
    A = np.concatenate([t.J for t in order])
    b = np.concatenate([t.rhs for t in order])
    eq = np.concatenate([np.full(t.rows, t.is_equality) for t in order])
    level = np.concatenate([np.full(t.rows, t.priority) for t in order])
    norms = np.sqrt(np.einsum("ij,ij->i", A, A))
    live = norms > 0
    A, b, eq, level, norms = A[live], b[live], eq[live], level[live], norms[live]
    A, b = A / norms[:, None], b / norms
    counts = np.unique(level, return_counts=True)[1].tolist()
    lower, upper = bounds
    return {
        "n": n,
        "A": A,
        "bu": np.concatenate([upper, b]),
        "bl": np.concatenate([lower, np.where(eq, b, -1e30)]),
        "sense": np.concatenate([np.zeros(n, np.intc), np.where(eq, 5, 0).astype(np.intc)]),
        "rho": daqp_.RHO * np.concatenate([np.ones(n), 1.0 / norms**2]),
        "bp": np.concatenate([[0], n + np.cumsum([0] + counts)]).astype(np.intc),
    }


def daqp_call(arrays: dict) -> np.ndarray:
    """One call of DAQP's hierarchical solver on prepared arrays (a fresh solver)."""
    n = arrays["n"]
    model = daqp.Model()
    model.setup(
        np.eye(n),
        np.zeros(n),
        arrays["A"],
        arrays["bu"].copy(),
        arrays["bl"].copy(),
        arrays["sense"].copy(),
        break_points=arrays["bp"],
    )
    model.settings = daqp_.SETTINGS
    model.soft_weights(rho_l=arrays["rho"], rho_u=arrays["rho"])
    x, _, flag, _ = model.solve()
    if flag not in (1, 2):
        raise RuntimeError(f"the DAQP reference failed (exit flag {flag})")
    return np.asarray(x)


def daqp_reference(tasks, bounds) -> np.ndarray:
    """DAQP's hierarchical solver called directly on the stack: arrays, then one call.

    The lexicographic QP in one call, with no bookkeeping: no level records, no validation, a
    fresh solver every time (see :func:`daqp_arrays`).
    """
    return daqp_call(daqp_arrays(tasks, bounds))


# ---------------------------------------------------------------------------- configurations
def _solve(method, backend, **options):
    def run(tasks, bounds):
        return lt.solve(tasks, method=method, backend=backend, bounds=bounds, **options).x

    return run


def _kept(method, backend, **options):
    """The stack kept between steps (:class:`lexsdp_teach.Stack`), given the tasks each step."""
    kept = {}  # one Stack per benchmark stack (its bounds are part of it)

    def run(tasks, bounds):
        if id(tasks) not in kept:
            kept[id(tasks)] = lt.Stack(method=method, backend=backend, bounds=bounds, **options)
        return kept[id(tasks)].solve(tasks).x

    return run


def _ls(tasks, bounds):
    return lt.solve([t for t in tasks if t.is_equality], method="ls").x


def _prepare_hook(tasks, bounds):
    """Only the DAQP backend's call, on levels grouped beforehand (what solve() adds is not
    timed: validation, grouping, option checks)."""
    levels = group_levels(tasks)
    n = tasks[0].n
    box = check_bounds(bounds, n)
    return lambda: daqp_.solve_hierarchy(levels, n, box).x


CONFIGS = [
    # label, function, method, backend, options, checked
    ("DAQP solver call only", None, "lexqp", "daqp", {"solver_only": True}, True),
    ("ls numpy (equalities only)", _ls, "ls", None, {}, False),
    ("wqp clarabel", _solve("wqp", "clarabel"), "wqp", "clarabel", {}, False),
    ("wqp cvxpy", _solve("wqp", "cvxpy"), "wqp", "cvxpy", {}, False),
    ("lexqp daqp", _solve("lexqp", "daqp"), "lexqp", "daqp", {}, True),
    ("lexqp daqp (backend call only)", None, "lexqp", "daqp", {"hook": True}, True),
    *(
        (
            f"{method} {backend} kept Stack{label}",
            _kept(method, backend, **extra),
            method,
            backend,
            {"kept": True, **extra},
            True,
        )
        for method, backend in (("lexqp", "daqp"), ("lexqp", "clarabel"), ("lexsdp", "clarabel"))
        for label, extra in (("", {}), (", warm_start=False", {"warm_start": False}))
    ),
    ("lexqp clarabel", _solve("lexqp", "clarabel"), "lexqp", "clarabel", {}, True),
    (
        "lexqp clarabel polish=False",
        _solve("lexqp", "clarabel", polish=False),
        "lexqp",
        "clarabel",
        {"polish": False},
        True,
    ),
    (
        "lexqp clarabel eliminate=False",
        _solve("lexqp", "clarabel", eliminate=False),
        "lexqp",
        "clarabel",
        {"eliminate": False},
        True,
    ),
    (
        "lexqp clarabel shortcut=False",
        _solve("lexqp", "clarabel", shortcut=False),
        "lexqp",
        "clarabel",
        {"shortcut": False},
        True,
    ),
    ("lexqp cvxpy", _solve("lexqp", "cvxpy"), "lexqp", "cvxpy", {}, True),
    ("lexsdp clarabel", _solve("lexsdp", "clarabel"), "lexsdp", "clarabel", {}, True),
    (
        "lexsdp clarabel eliminate=False",
        _solve("lexsdp", "clarabel", eliminate=False),
        "lexsdp",
        "clarabel",
        {"eliminate": False},
        True,
    ),
    (
        "lexsdp clarabel shortcut=False",
        _solve("lexsdp", "clarabel", shortcut=False),
        "lexsdp",
        "clarabel",
        {"shortcut": False},
        True,
    ),
    (
        "lexsdp clarabel single_cone",
        _solve("lexsdp", "clarabel", single_cone=True),
        "lexsdp",
        "clarabel",
        {"single_cone": True},
        True,
    ),
    ("lexsdp cvxpy", _solve("lexsdp", "cvxpy"), "lexsdp", "cvxpy", {}, True),
    ("lexsdp sdpa", _solve("lexsdp", "sdpa"), "lexsdp", "sdpa", {}, True),
]


# ---------------------------------------------------------------------------- measuring
def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def interleaved(fn, ref, *, budget: float, min_reps: int, max_reps: int):
    """Time ``fn`` and ``ref`` alternately; return both lists of seconds."""
    t_fn, t_ref = [], []
    start = time.perf_counter()
    while len(t_fn) < max_reps:
        t_ref.append(_timed(ref))
        t_fn.append(_timed(fn))
        if len(t_fn) >= min_reps and time.perf_counter() - start > budget:
            break
    return np.array(t_fn), np.array(t_ref)


def peak_kib(fn) -> float:
    """Peak memory (KiB) allocated through Python during one call."""
    tracemalloc.start()
    try:
        fn()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return peak / 1024


def breakdown(tasks, bounds, method: str, *, budget: float) -> dict:
    r"""Split one ``solve(..., backend="clarabel")`` step into cascade, polish and backend.

    The cascade (:func:`lexsdp_teach.methods.cascade.run_cascade`) is run once more with an
    instant level solver that returns the final answer's coordinates
    :math:`z = N^\top(x^* - x_0)` (optimal at every level): what it costs is the cascade's own
    bookkeeping with every level's certificate and the shortcut's tries (which solve every
    level of the UAM steps, so there the instant solver is never called), with and without
    polishing; the rest of the full step is the backend (building the level problems and
    calling Clarabel).
    """
    n = tasks[0].n
    levels, box = group_levels(tasks), check_bounds(bounds, n)
    x_star = lt.solve(tasks, method=method, backend="clarabel", bounds=bounds).x

    def instant(problem):
        return problem.N.T @ (x_star - problem.x0), "solved"

    def cascade(polish):
        return lambda: run_cascade(
            levels, n, box, instant, method=method, backend=None, polish=polish
        )

    full = lambda: lt.solve(tasks, method=method, backend="clarabel", bounds=bounds)  # noqa: E731
    t_full, t_on = interleaved(full, cascade(True), budget=budget, min_reps=3, max_reps=100)
    t_off, _ = interleaved(
        cascade(False), lambda: None, budget=budget / 2, min_reps=3, max_reps=100
    )
    total, on, off = (1e3 * float(np.median(t)) for t in (t_full, t_on, t_off))
    return {"total_ms": total, "cascade_ms": off, "polish_ms": on - off, "backend_ms": total - on}


def _versions() -> dict:
    out = {}
    for package in ("numpy", "scipy", "clarabel", "daqp", "cvxpy", "sdpa-python"):
        try:
            out[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            out[package] = None
    return out


def _stack_info(tasks) -> dict:
    levels = group_levels(tasks)
    return {
        "n": tasks[0].n,
        "levels": len(levels),
        "rows": [int(lv.E.shape[0] + lv.C.shape[0]) for lv in levels],
        "inequality_rows": [int(lv.C.shape[0]) for lv in levels],
    }


def bench_stack(name, tasks, bounds, *, budget, skip, log) -> list[dict]:
    """Time every configuration on one stack."""
    n = tasks[0].n
    x_acc = lt.solve(tasks, method="lexqp", backend="clarabel", bounds=bounds).x
    x_ref = daqp_reference(tasks, bounds)
    ref = lambda: daqp_reference(tasks, bounds)  # noqa: E731
    rows = [
        {
            "stack": name,
            "n": n,
            "label": "DAQP hierarchical (reference)",
            "method": "lexqp",
            "backend": "daqp (direct)",
            "options": {},
            "checked": True,
            "max_abs_diff": float(np.max(np.abs(x_ref - x_acc))),
        }
    ]
    t_ref_all = []
    available = available_backends()
    for label, fn, method, backend, options, checked in CONFIGS:
        row = {
            "stack": name,
            "n": n,
            "label": label,
            "method": method,
            "backend": backend,
            "options": {
                k: v for k, v in options.items() if k not in ("hook", "solver_only", "kept")
            },
            "checked": checked,
        }
        if backend is not None and not available.get(backend, False):
            row["skipped"] = f"backend {backend!r} not installed"
            rows.append(row)
            continue
        if any(s in label for s in skip.get(n, ())):
            row["skipped"] = "left out at this size (--quick)"
            rows.append(row)
            continue
        if options.get("hook"):
            call = _prepare_hook(tasks, bounds)
        elif options.get("solver_only"):
            call = functools.partial(daqp_call, daqp_arrays(tasks, bounds))
        else:
            call = lambda fn=fn: fn(tasks, bounds)  # noqa: E731
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                t0 = time.perf_counter()
                x = call()
                row["first_ms"] = 1e3 * (time.perf_counter() - t0)
            except Exception as exc:  # a failing configuration is reported, not fatal
                row["error"] = f"{type(exc).__name__}: {str(exc).split(' -> ')[0]}"
                rows.append(row)
                log(f"  {label:44s} ERROR {row['error'][:80]}")
                continue
            slow = row["first_ms"] > 300
            t_fn, t_ref = interleaved(
                call, ref, budget=budget, min_reps=3 if slow else 9, max_reps=300
            )
            row["peak_kib"] = peak_kib(call)
        t_ref_all.extend(t_ref)
        row.update(
            {
                "median_ms": 1e3 * float(np.median(t_fn)),
                "ref_median_ms": 1e3 * float(np.median(t_ref)),
                "ratio": float(np.median(t_fn) / np.median(t_ref)),
                "reps": int(t_fn.size),
                "max_abs_diff": float(np.max(np.abs(np.asarray(x) - x_acc))),
            }
        )
        row["agrees"] = bool(row["max_abs_diff"] <= TOLERANCE) if checked else None
        rows.append(row)
        log(
            f"  {label:44s} {row['median_ms']:10.3f} ms  x{row['ratio']:9.2f}  "
            f"(first {row['first_ms']:8.1f} ms, {row['reps']:3d} reps, diff "
            f"{row['max_abs_diff']:.1e})"
        )
    rows[0].update(
        {
            "median_ms": 1e3 * float(np.median(t_ref_all)),
            "ratio": 1.0,
            "reps": len(t_ref_all),
            "peak_kib": peak_kib(ref),
            "agrees": bool(rows[0]["max_abs_diff"] <= TOLERANCE),
        }
    )
    rows[0]["ref_median_ms"] = rows[0]["median_ms"]
    raw = next((r for r in rows if r["label"] == RAW_LABEL and "ratio" in r), None)
    for r in rows:  # the second reference: DAQP's call alone, on arrays prepared beforehand
        if raw is not None and "ratio" in r:
            r["ratio_to_raw_daqp"] = r["ratio"] / raw["ratio"]
    return rows


RAW_LABEL = "DAQP solver call only"


def _before_certification() -> dict:
    """``{(stack, label): ratio}`` of the run stored from before every level was certified."""
    if not BEFORE_CERTIFICATION.exists():
        return {}
    stored = json.loads(BEFORE_CERTIFICATION.read_text(encoding="utf-8"))
    return {
        (r["stack"], r["label"]): r["ratio"]
        for r in stored["results"]
        if r.get("ratio") is not None
    }


def targets(rows: list[dict]) -> dict:
    """The per-step goals of the kept-stack issue, measured in this run, per stack.

    ``..._over_before_certification``: the configuration's ratio to the DAQP reference over
    the same ratio in the stored run from before certification (issue 10's goal: at most
    1.25 for the default path).
    """
    out = {}
    before = _before_certification()
    for stack in dict.fromkeys(r["stack"] for r in rows):
        by = {r["label"]: r for r in rows if r["stack"] == stack and "median_ms" in r}

        def get(label, key="median_ms", by=by):
            return by[label].get(key) if label in by else None

        def over_before(label, stack=stack):
            old, new = before.get((stack, label)), get(label, "ratio")
            return new / old if old and new else None

        qp, sdp = get("lexqp clarabel kept Stack"), get("lexsdp clarabel kept Stack")
        qp_cold = get("lexqp clarabel kept Stack, warm_start=False")
        sdp_cold = get("lexsdp clarabel kept Stack, warm_start=False")
        out[stack] = {
            "daqp_kept_over_raw_daqp": get("lexqp daqp kept Stack", "ratio_to_raw_daqp"),
            "daqp_kept_over_daqp_reference": get("lexqp daqp kept Stack", "ratio"),
            "lexqp_clarabel_kept_ms": qp,
            "lexsdp_clarabel_kept_ms": sdp,
            "lexsdp_over_lexqp_clarabel": sdp / qp if qp and sdp else None,
            "daqp_kept_cold_over_raw_daqp": get(
                "lexqp daqp kept Stack, warm_start=False", "ratio_to_raw_daqp"
            ),
            "lexqp_clarabel_kept_cold_ms": qp_cold,
            "lexsdp_clarabel_kept_cold_ms": sdp_cold,
            "lexsdp_over_lexqp_clarabel_cold": (
                sdp_cold / qp_cold if qp_cold and sdp_cold else None
            ),
            "default_lexsdp_ms": get("lexsdp clarabel"),
            "default_lexqp_over_before_certification": over_before("lexqp clarabel"),
            "default_lexsdp_over_before_certification": over_before("lexsdp clarabel"),
            "daqp_over_before_certification": over_before("lexqp daqp"),
            "all_agree": all(r.get("agrees") is not False for r in by.values()),
        }
    return out


def _commit() -> str | None:
    import subprocess

    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=HERE, capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def format_table(rows: list[dict]) -> str:
    """The results as a text table, one block per stack."""
    lines = []
    for stack in dict.fromkeys(r["stack"] for r in rows):
        block = [r for r in rows if r["stack"] == stack]
        lines.append(
            f"\n{stack} (n = {block[0]['n']}), ratios to the DAQP reference "
            f"({block[0]['median_ms']:.3f} ms)"
        )
        lines.append(
            f"  {'configuration':44s} {'median ms':>10s} {'ratio':>9s} "
            f"{'first ms':>9s} {'peak KiB':>9s} {'max|dx|':>8s}  check"
        )
        for r in block:
            if "median_ms" not in r:
                lines.append(f"  {r['label']:44s} {r.get('skipped') or r.get('error', '')}")
                continue
            check = {True: "ok", False: "FAIL", None: "-"}[r["agrees"]]
            lines.append(
                f"  {r['label']:44s} {r['median_ms']:10.3f} {r['ratio']:9.2f} "
                f"{r.get('first_ms', float('nan')):9.1f} {r['peak_kib']:9.0f} "
                f"{r['max_abs_diff']:8.1e}  {check}"
            )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--sizes",
        type=int,
        nargs="*",
        default=[10, 30, 100],
        help="synthetic stack sizes (default 10 30 100)",
    )
    parser.add_argument(
        "--budget",
        type=float,
        default=0.4,
        help="seconds of repetitions per configuration (default 0.4)",
    )
    parser.add_argument("--no-uam", action="store_true", help="leave out the real UAM step")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="leave out the slow configurations at n = 100 (cvxpy, SDPA, "
        "single_cone: seconds per step)",
    )
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    skip = {100: ("cvxpy", "sdpa", "single_cone")} if args.quick else {}
    wall = time.perf_counter()
    stacks = {}
    if not args.no_uam:
        print("running the UAM mission to collect two states ...", flush=True)
        for name, (tasks, bounds, info) in uam_stacks().items():
            stacks[f"{name} ({info['mode']})"] = (tasks, bounds, info)
    for n in args.sizes:
        tasks, bounds = synthetic_stack(n)
        stacks[f"synthetic n={n}"] = (tasks, bounds, {"seed": 0})
    rows, described, split = [], {}, {}
    for name, (tasks, bounds, info) in stacks.items():
        print(f"\n{name}", flush=True)
        described[name] = {**_stack_info(tasks), **info}
        rows += bench_stack(
            name, tasks, bounds, budget=args.budget, skip=skip, log=lambda s: print(s, flush=True)
        )
        split[name] = {
            m: breakdown(tasks, bounds, m, budget=args.budget) for m in ("lexqp", "lexsdp")
        }
    print(format_table(rows))
    print("\nKept-stack goals (ratios in this run):")
    nan = float("nan")
    for name, t in targets(rows).items():
        print(
            f"  {name:34s} daqp kept / raw daqp {t['daqp_kept_over_raw_daqp'] or nan:6.2f}"
            f"  lexqp clarabel {t['lexqp_clarabel_kept_ms'] or nan:7.2f} ms"
            f"  lexsdp/lexqp {t['lexsdp_over_lexqp_clarabel'] or nan:5.2f}"
            f"  default lexsdp {t['default_lexsdp_ms'] or nan:8.2f} ms"
            f"  (warm_start=False: daqp kept / raw {t['daqp_kept_cold_over_raw_daqp'] or nan:6.2f},"
            f" lexqp clarabel {t['lexqp_clarabel_kept_cold_ms'] or nan:7.2f} ms)"
            f"  default / before certification: lexqp "
            f"{t['default_lexqp_over_before_certification'] or nan:5.2f}, lexsdp "
            f"{t['default_lexsdp_over_before_certification'] or nan:5.2f}"
        )
    print("\nWhere a Clarabel step goes (ms): total = cascade bookkeeping + polish + backend")
    for name, methods in split.items():
        for m, d in methods.items():
            print(
                f"  {name:34s} {m:7s} {d['total_ms']:9.2f} = {d['cascade_ms']:8.2f} + "
                f"{d['polish_ms']:8.2f} + {d['backend_ms']:8.2f}"
            )
    failed = [r for r in rows if r.get("agrees") is False]
    result = {
        "meta": {
            "date": datetime.datetime.now().isoformat(timespec="seconds"),
            "command": "python benchmarks/bench_step.py " + " ".join(argv or sys.argv[1:]),
            "python": platform.python_version(),
            "machine": platform.machine(),
            "processor": platform.processor(),
            "cpu_count": os.cpu_count(),
            "threads": {v: os.environ.get(v) for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")},
            "versions": _versions(),
            "tolerance": TOLERANCE,
            "wall_seconds": round(time.perf_counter() - wall, 1),
            "reference": daqp_reference.__doc__.strip().split("\n")[0],
            "accuracy_reference": "lexqp, backend clarabel, default options",
            "commit": _commit(),
            "second_reference": RAW_LABEL + ": DAQP's call alone on arrays prepared outside "
            "the timed region; every row's ratio_to_raw_daqp is its time over that call's",
        },
        "targets": targets(rows),
        "stacks": described,
        "results": rows,
        "breakdown": split,
    }
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    print(f"\nwrote {args.output} ({result['meta']['wall_seconds']} s)")
    if failed:
        print(
            "DISAGREE with the reference beyond 1e-6: "
            + ", ".join(f"{r['stack']} / {r['label']}" for r in failed)
        )
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
