r"""Time the course's closed-loop simulations, layer by layer.

Run from the repository root::

    python benchmarks/bench_sim.py

Runs, each ``--repeat`` times (the fastest repetition is kept):

* the UAM mission (``lexsdp_teach.scenarios.uam_mission()``, 628 steps) with the DAQP backend
  and with the default Clarabel backend;
* the two 4-link simulations of Appendix B (``planar4_scenario(1)``, ``(2)``, 360 steps).

Each run also counts what answered its steps (``steps_by_path``): the kept stack's warm start
(the previous step's active set, certified in one pass), DAQP's point certified in one pass,
or the level-by-level cascade.

The two UAM runs follow the same path (to about 1e-11 in :math:`q`) and end at the same step.
Before every level was certified they did not: on the mission's damped last level
(:math:`\ddot q = -K_v\dot q`) DAQP's own point leaves the last-level cost above the optimum
(0.0447 against 0.0437 at t = 2 s), the arm kept drifting and the run ended 19 steps later;
the certificate now refuses that point and the polish returns the optimum
(``tests/test_backends_daqp.py``).

:func:`~lexsdp_teach.sim.simulate` keeps one :class:`lexsdp_teach.Stack` for the whole run.

For each: the total wall time, the time inside :func:`lexsdp_teach.solve` and the solver time
the solutions report, and the share of each layer of a step as :func:`lexsdp_teach.sim.simulate`
records it (``SimResult.timings``): ``tasks`` (the manager and building every robot task from
the State, the lazy Jacobians included), ``solve``, ``kinematics`` (integration and the next
State's forward kinematics) and ``record``. Robot-side time per step is ``tasks +
kinematics``.

On a shared machine absolute times wander with the load; a fixed numpy workload (10 000
products of 4x4 matrices, the kind of operation the kinematics is made of) is timed between the
runs as a reference, and every time is also given as a ratio to it.

Linear algebra runs single-threaded (``OPENBLAS_NUM_THREADS=1``, unless set). Writes the table
to the terminal and everything to ``benchmarks/results/bench_sim.json``.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from lexsdp_teach import Stack  # noqa: E402
from lexsdp_teach.scenarios import planar4_scenario, uam_mission  # noqa: E402

HERE = Path(__file__).resolve().parent
RUNS = {
    "uam_mission daqp": (uam_mission, {"backend": "daqp"}),
    "uam_mission clarabel": (uam_mission, {"backend": None}),
    "planar4 simulation 1": (lambda: planar4_scenario(1), {}),
    "planar4 simulation 2": (lambda: planar4_scenario(2), {}),
}


def reference_workload() -> float:
    """Seconds for 10 000 products of two 4x4 matrices (the machine's speed right now).

    The fastest of five tries, so that one interruption does not count.
    """
    a, b = np.eye(4), np.full((4, 4), 0.5)
    best = np.inf
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(10_000):
            a @ b
        best = min(best, time.perf_counter() - start)
    return best


def _how_solved(sol) -> str:
    """``"warm start"``, ``"one pass"`` (DAQP's point) or ``"cascade"``: what answered a step."""
    if sol.info.get("warm_start"):
        return "warm start"
    return "one pass" if sol.info.get("one_pass") else "cascade"


def measure(make, options: dict, repeat: int) -> dict:
    """The fastest of ``repeat`` runs, with its layer times and a reference timed around it."""
    best = None
    solve = Stack.solve
    for _ in range(repeat):
        scenario = make()
        counts: dict[str, int] = {}

        def counted(self, *args, counts=counts, **kwargs):
            sol = solve(self, *args, **kwargs)
            how = _how_solved(sol)
            counts[how] = counts.get(how, 0) + 1
            return sol

        before = reference_workload()
        Stack.solve = counted
        try:
            result = scenario.run(method="lexqp", progress=False, **options)
        finally:
            Stack.solve = solve
        reference = 0.5 * (before + reference_workload())
        if best is None or result.wall_time < best[0].wall_time:
            best = (result, reference, counts)
    result, reference, counts = best
    layers = {k: float(v.sum()) for k, v in result.timings.items()}
    steps = result.steps
    return {
        "steps": steps,
        "wall_s": result.wall_time,
        "solve_call_s": layers["solve"],
        "solver_reported_s": float(result.solve_times.sum()),
        "layers_s": layers,
        "shares": {k: v / result.wall_time for k, v in layers.items()},
        "robot_side_ms_per_step": 1e3 * (layers["tasks"] + layers["kinematics"]) / steps,
        "reference_s": reference,
        "wall_over_reference": result.wall_time / reference,
        "backend": result.backend,
        "end_t": float(result.t[-1]),
        "steps_by_path": counts,
    }


def commit() -> str:
    try:
        return subprocess.check_output(["git", "rev-parse", "HEAD"], cwd=HERE, text=True).strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per simulation (best kept)")
    parser.add_argument("--output", type=Path, default=HERE / "results" / "bench_sim.json")
    args = parser.parse_args()
    results = {}
    print(
        f"{'run':22s} {'steps':>5s} {'wall s':>7s} {'solve s':>8s} {'tasks':>6s} "
        f"{'solve':>6s} {'kinem':>6s} {'record':>6s} {'robot ms/step':>13s} {'/ref':>6s}"
    )
    for name, (make, options) in RUNS.items():
        r = measure(make, options, args.repeat)
        results[name] = r
        s = r["shares"]
        print(
            f"{name:22s} {r['steps']:5d} {r['wall_s']:7.2f} {r['solve_call_s']:8.2f} "
            f"{s['tasks']:6.0%} {s['solve']:6.0%} {s['kinematics']:6.0%} {s['record']:6.0%} "
            f"{r['robot_side_ms_per_step']:13.3f} {r['wall_over_reference']:6.1f}  "
            + ", ".join(f"{k} {v}" for k, v in sorted(r["steps_by_path"].items()))
        )
    out = {
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "commit": commit(),
        "machine": {
            "python": platform.python_version(),
            "processor": platform.processor(),
            "cpus": os.cpu_count(),
            "load_average": list(os.getloadavg()),
        },
        "repeat": args.repeat,
        "runs": results,
    }
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
    print(f"written to {args.output}")


if __name__ == "__main__":
    main()
