r"""Time the default ``solve()`` of this checkout against another commit's, on the same machine.

Run from the repository root::

    python benchmarks/compare_commits.py b5740be

The other commit is checked out in a temporary git worktree. Two worker processes, one per
version of the package, rebuild the same stacks (made by *this* checkout's :mod:`stacks` and
handed to both as plain arrays) and time batches of ``solve(tasks, method, bounds=bounds)``
with default options; the batches of the two versions alternate, round after round, so that
both see the same load. Reported per stack and method: each version's median time per call
and the median over rounds of the per-round ratio ``this / other`` with its quartiles. Where
ratios of two bench_step runs made days apart wander with the machine (each against its own
reference), this one compares the two codes in one run.

Writes ``benchmarks/results/compare_commits.json``.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import pickle  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results" / "compare_commits.json"

WORKER = r"""
import json, pickle, sys, time
import lexsdp_teach as lt

with open(sys.argv[1], "rb") as f:
    plain = pickle.load(f)
stacks = {}
for label, (rows, bounds) in plain.items():
    make = {"equality": lt.Task.equality, "inequality": lt.Task.inequality}
    tasks = [make[kind](name, J, rhs, priority=p) for name, kind, J, rhs, p in rows]
    stacks[label] = (tasks, bounds)
print(json.dumps(list(stacks)), flush=True)
for line in sys.stdin:
    label, method, reps = json.loads(line)
    tasks, bounds = stacks[label]
    lt.solve(tasks, method=method, bounds=bounds)
    t0 = time.perf_counter()
    for _ in range(reps):
        lt.solve(tasks, method=method, bounds=bounds)
    print(json.dumps((time.perf_counter() - t0) / reps), flush=True)
"""


def _kind(task) -> str:
    return "equality" if task.is_equality else "inequality"


def plain_stacks(sizes: list[int], uam: bool) -> dict:
    """The benchmark stacks as plain arrays, ``{label: (rows, bounds)}``, for either version."""
    sys.path.insert(0, str(HERE))
    from stacks import synthetic_stack, uam_stacks

    built = {}
    if uam:
        built.update({k: (tasks, bounds) for k, (tasks, bounds, _) in uam_stacks().items()})
    built.update({f"synthetic n={n}": synthetic_stack(n) for n in sizes})
    return {
        label: (
            [(t.name, _kind(t), np.array(t.J), np.array(t.rhs), t.priority) for t in tasks],
            tuple(np.array(b) for b in bounds),
        )
        for label, (tasks, bounds) in built.items()
    }


class Worker:
    """A process that imports one version of the package and times solves on request."""

    def __init__(self, package_root: Path, stacks_file: Path) -> None:
        env = dict(os.environ, PYTHONPATH=str(package_root))
        self.proc = subprocess.Popen(
            [sys.executable, "-c", WORKER, str(stacks_file)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=env,
            cwd=tempfile.gettempdir(),  # not the checkout: PYTHONPATH decides the package
        )
        self.stacks = json.loads(self.proc.stdout.readline())

    def time(self, label: str, method: str, reps: int) -> float:
        self.proc.stdin.write(json.dumps((label, method, reps)) + "\n")
        self.proc.stdin.flush()
        return float(json.loads(self.proc.stdout.readline()))

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait()


def compare(other: Worker, this: Worker, label: str, method: str, rounds: int, budget: float):
    """Alternate batches of the two versions; return the row of the table."""
    first = this.time(label, method, 1)
    reps = max(1, int(budget / max(first, 1e-6)))
    t_other, t_this = [], []
    for r in range(rounds):
        pair = [(other, t_other), (this, t_this)]
        for worker, out in pair if r % 2 else pair[::-1]:
            out.append(worker.time(label, method, reps))
    t_other, t_this = np.array(t_other), np.array(t_this)
    ratios = t_this / t_other
    return {
        "stack": label,
        "method": method,
        "reps_per_batch": reps,
        "rounds": rounds,
        "other_ms": 1e3 * float(np.median(t_other)),
        "this_ms": 1e3 * float(np.median(t_this)),
        "ratio_median": float(np.median(ratios)),
        "ratio_quartiles": [float(np.quantile(ratios, 0.25)), float(np.quantile(ratios, 0.75))],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("commit", help="the commit to compare with, e.g. b5740be")
    parser.add_argument("--sizes", type=int, nargs="*", default=[10, 30])
    parser.add_argument("--methods", nargs="*", default=["lexqp", "lexsdp"])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument(
        "--budget", type=float, default=0.05, help="seconds per batch (default 0.05)"
    )
    parser.add_argument("--no-uam", action="store_true", help="leave out the real UAM steps")
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    wall = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        stacks_file = Path(tmp) / "stacks.pkl"
        stacks_file.write_bytes(pickle.dumps(plain_stacks(args.sizes, not args.no_uam)))
        tree = Path(tmp) / "other"
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(tree), args.commit],
            check=True,
        )
        try:
            other, this = Worker(tree, stacks_file), Worker(ROOT, stacks_file)
            rows = []
            print(f"{'stack':26s} {'method':7s} {'other ms':>9s} {'this ms':>9s}  this/other")
            for label in this.stacks:
                for method in args.methods:
                    row = compare(other, this, label, method, args.rounds, args.budget)
                    rows.append(row)
                    q1, q3 = row["ratio_quartiles"]
                    print(
                        f"{label:26s} {method:7s} {row['other_ms']:9.3f} {row['this_ms']:9.3f} "
                        f"{row['ratio_median']:10.2f}  (quartiles {q1:.2f}-{q3:.2f})"
                    )
            other.close()
            this.close()
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)], check=True
            )
    commit = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(
        json.dumps(
            {
                "meta": {
                    "date": datetime.datetime.now().isoformat(timespec="seconds"),
                    "this_commit": commit,
                    "other_commit": args.commit,
                    "wall_seconds": round(time.perf_counter() - wall, 1),
                    "threads": os.environ.get("OPENBLAS_NUM_THREADS"),
                },
                "results": rows,
            },
            indent=1,
        )
        + "\n",
        encoding="utf-8",
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
