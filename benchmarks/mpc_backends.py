"""The linear MPC per solve with every QP backend, beside qpmpc with the same solver on the same QP.

Run ``python benchmarks/mpc_backends.py [--out benchmarks/results] [--repeats 5]`` (needs the
``bench`` extra: qpmpc and the solvers); writes ``mpc_backends.md``. The walk is the generator
benchmark's (:func:`analysis.benchmark.walk`, 10 steps at dt = 50 ms, LIPM H = 0.313 m), the MPC's
default parameters but the horizon (16 and 64) and ``solver``; ``--weights`` adds runs with
``zmp_weight = 100``, where the polygon constraints are active.

* **ours**: ``LinearMPC(solver=...)`` online, compute time / QP solves (:mod:`generators.linear_mpc`:
  DAQP and OSQP through their own interfaces, the others through ``qpsolvers.solve_qp`` on the
  condensed dense QP, Clarabel on the sparse one beyond N = 24).
* **qpmpc**: the same receding horizon (the same session) with each QP built by
  ``qpmpc.MPCQP`` from an ``MPCProblem`` (the cart-table of both axes as its state, the polygon
  rows as its stage constraints, the fine samples of the first period on stage 0 and the last MPC
  sample on stage N - 1 through ``A``, ``B``) and solved by ``qpsolvers.solve_problem`` with the
  same solver, tolerances and warm start; qpmpc's input cost is replaced by ours (the ZMP term
  is not one of qpmpc's costs). ``sparse=True`` for the sparse solvers, as qpmpc advises.

Both walks are compared (max |CoM difference|): the same problem, solved twice. Times are the
minimum over ``--repeats`` (the machine is shared: the load is printed beside each row).

``--spread K`` adds a table of ours with DAQP (the default ``zmp_weight``, N = 16 and 64) timed in
K fresh processes one after the other: the minimum, median and maximum of each process's best CPU
time per solve. On the 2-core VM of issue 12 the same code measured 48-98 us per solve at N = 16
from one process to the next, with nothing else running, so one process's minimum is a draw from
that spread, not the machine's figure.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import qpmpc
import qpsolvers
from scipy.linalg import block_diag
from scipy.sparse import csc_matrix

from analysis.benchmark import COM_HEIGHT, machine_info, walk
from analysis.tables import write_markdown
from generators.linear_mpc import LinearMPC
from generators.linear_mpc.qp import PolygonQP, shift_period
from generators.linear_mpc.solve import SPARSE, backend_options
from zmpbench import LIPM, zmp_reference
from zmpbench.errors import SolverError

SOLVERS = ("daqp", "osqp", "quadprog", "proxqp", "clarabel", "highs", "piqp")
HORIZONS = (16, 64)
DT = 0.05


class QpmpcQP(PolygonQP):
    """The walk's QP built and solved by qpmpc at every MPC period (module docstring)."""

    def __init__(self, params, s, reference) -> None:
        super().__init__(params, s, reference)
        assert self.fixed, "the benchmark walk has fixed-direction rows"
        N, m = params.horizon, s.m
        A, B, C = s.coarse.A, s.coarse.B, s.coarse.C
        self.A6, self.B6 = block_diag(A, A), block_diag(B, B)
        D = self.dirs  # (R, 2): a row d on (C x_x, C x_y)
        on_state = lambda c: np.hstack([np.outer(D[:, 0], c), np.outer(D[:, 1], c)])  # noqa: E731
        self.C_mid = on_state(C[0])
        self.C_last = on_state((C @ A)[0])
        self.D_last = np.hstack([D[:, :1] * (C @ B)[0, 0], D[:, 1:] * (C @ B)[0, 0]])
        self.C_fine = [on_state(s.Zx[N + ell - 1]) for ell in range(1, m)]
        zu = s.Zu[N:, 0]
        self.D_fine = [
            np.hstack([D[:, :1] * zu[ell - 1], D[:, 1:] * zu[ell - 1]]) for ell in range(1, m)
        ]
        self.perm = np.array([d * N + i for i in range(N) for d in range(2)])  # qpmpc (u_i, d)
        P = np.kron(np.eye(2), s.H)
        self.P = P[np.ix_(self.perm, self.perm)]
        self.options = backend_options(params)
        if params.solver == "daqp":
            self.options = {"primal_tol": params.eps_abs / 100}
        elif params.solver == "osqp":
            self.options = {"eps_abs": params.eps_abs, "eps_rel": params.eps_rel}
        self.sparse = params.solver in SPARSE
        self.x_ws: np.ndarray | None = None

    def solve(self, k, X, u_prev, r):
        p, s, N, m, R = self.params, self.s, self.params.horizon, self.s.m, self.R
        idx = self.polygons(k)
        b = self.polyb[idx]  # (S, R): rows 0..N-1 the MPC samples, then the fine samples
        zero_u = np.zeros((R, 2))
        C_list, D_list, e_list = [], [], []
        for i in range(N):  # stage i constrains x_i (= X_i, i >= 1) and, last, X_N
            Cs, Ds, es = [], [], []
            if i == 0:
                Cs += self.C_fine
                Ds += self.D_fine
                es += [b[N + ell - 1] for ell in range(1, m)]
            else:
                Cs.append(self.C_mid), Ds.append(zero_u), es.append(b[i - 1])
            if i == N - 1:
                Cs.append(self.C_last), Ds.append(self.D_last), es.append(b[N - 1])
            C_list.append(np.vstack(Cs)), D_list.append(np.vstack(Ds))
            e_list.append(np.concatenate(es))
        problem = qpmpc.MPCProblem(
            transition_state_matrix=self.A6,
            transition_input_matrix=self.B6,
            ineq_state_matrix=C_list,
            ineq_input_matrix=D_list,
            ineq_vector=e_list,
            nb_timesteps=N,
            terminal_cost_weight=0.0,  # qpmpc needs a state cost; ours replaces P and q
            stage_state_cost_weight=None,
            stage_input_cost_weight=1.0,
            initial_state=X.T.reshape(-1),
            goal_state=np.zeros(6),
        )
        mpc_qp = qpmpc.MPCQP(problem, sparse=self.sparse)
        g = s.Gx @ X + s.Gr @ r + np.outer(s.Gu, u_prev) + np.outer(s.Gt, r[-1])
        mpc_qp.q = g.T.reshape(-1)[self.perm]
        mpc_qp.P = csc_matrix(self.P) if self.sparse else self.P
        init = None if self.x_ws is None or p.solver == "highs" else self.x_ws[self.perm]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sol = qpsolvers.solve_problem(
                mpc_qp.problem, solver=p.solver, initvals=init, **self.options
            )
        if not sol.found:
            raise SolverError(k * s.dt, "no solution", f"qpmpc+{p.solver}")
        x = np.empty(2 * N)
        x[self.perm] = sol.x
        if self.x_ws is None:
            self.x_ws = np.empty(2 * N)
        shift_period(x.reshape(2, N).T, self.x_ws.reshape(2, N).T)
        return np.array([x[0], x[N]])


def run_walk(gen: LinearMPC, ref, model, qpmpc_form: bool) -> tuple[float, float, np.ndarray, int]:
    """Wall and thread CPU time, CoM and solves of one walk (ours, or the same session with
    qpmpc's QP)."""
    c0, t0 = time.thread_time(), time.perf_counter()
    prep = gen.setup(model, ref.dt)
    session = gen.session(ref, model, prep)
    if qpmpc_form:
        session.qp = QpmpcQP(gen.params, prep, ref)
    m = session.period_samples
    states = session.run()
    wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    return wall, cpu, states.com, -(-len(ref) // m)


def load() -> str:
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--weights", action="store_true", help="also zmp_weight = 100")
    ap.add_argument("--spread", type=int, default=0, metavar="K",
                    help="also time DAQP in K fresh processes (module docstring)")  # fmt: skip
    ap.add_argument("--one", type=int, default=0, metavar="N", help=argparse.SUPPRESS)
    args = ap.parse_args()
    ref, model = zmp_reference(walk(10), DT), LIPM(COM_HEIGHT)
    if args.one:  # one process of --spread: the best CPU us per solve of DAQP at horizon N
        gen = LinearMPC(horizon=args.one, solver="daqp")
        runs = [run_walk(gen, ref, model, False) for _ in range(args.repeats)]
        print(min(c / n for _, c, _, n in runs) * 1e6)
        return
    info = machine_info()
    rows = []
    for zw in (1e4, 100.0) if args.weights else (1e4,):
        for N in HORIZONS:
            for solver in SOLVERS:
                if solver not in qpsolvers.available_solvers and solver not in ("daqp", "osqp"):
                    continue
                gen = LinearMPC(horizon=N, solver=solver, zmp_weight=zw)
                row = {"zmp_weight": zw, "horizon": N, "solver": solver}
                res = {}
                for form in ("ours", "qpmpc"):
                    best, best_cpu, com, n = float("inf"), float("inf"), None, 0
                    try:
                        reps = args.repeats if form == "ours" else max(1, args.repeats // 2)
                        for _ in range(reps):
                            t, c, com, n = run_walk(gen, ref, model, form == "qpmpc")
                            best, best_cpu = min(best, t), min(best_cpu, c)
                        res[form] = (best / n * 1e6, best_cpu / n * 1e6, com)
                    except SolverError as exc:
                        res[form] = (None, None, None)
                        row[f"{form}_error"] = str(exc)[:80]
                ours, theirs = res["ours"][0], res["qpmpc"][0]
                row["ours_us"] = ours
                row["qpmpc_us"] = theirs
                row["qpmpc / ours"] = theirs / ours if ours and theirs else None
                row["ours_cpu_us"] = res["ours"][1]
                row["qpmpc_cpu_us"] = res["qpmpc"][1]
                if res["ours"][1] and res["qpmpc"][1]:
                    row["cpu qpmpc / ours"] = res["qpmpc"][1] / res["ours"][1]
                if res["ours"][2] is not None and res["qpmpc"][2] is not None:
                    row["max_dcom_m"] = float(np.abs(res["ours"][2] - res["qpmpc"][2]).max())
                row["load"] = load()
                rows.append(row)
                print(row, flush=True)
    info["load average (1, 5, 15 min) at end"] = load()
    pre = "\n".join(
        [
            f"Generated by `python benchmarks/mpc_backends.py --repeats {args.repeats}"
            + (" --weights`" if args.weights else "`")
            + ". See the script's docstring for what is timed.",
            "",
            *(f"- {k}: {v}" for k, v in info.items()),
            "",
            "Per solve [us] = time of the walk (set-up, session, all solves) / QP solves, "
            "minimum over the repeats (qpmpc: half the repeats); `_us` wall time, `_cpu_us` this "
            "thread's CPU time (`time.thread_time`, less disturbed by the other processes on a "
            "loaded machine). `qpmpc / ours` > 1: ours is faster. `max_dcom_m`: the two walks' "
            "largest CoM difference.",
        ]
    )
    write_markdown(rows, args.out / "mpc_backends.md", title="Linear MPC per solve by QP backend",
                   preamble=pre)  # fmt: skip
    if args.spread:
        spread_table(args)


def spread_table(args: argparse.Namespace) -> None:
    """``--spread``: DAQP per solve in ``args.spread`` fresh processes (module docstring)."""
    rows = []
    for N in HORIZONS:
        load0 = load()
        us = [
            float(subprocess.run(
                [sys.executable, __file__, "--one", str(N), "--repeats", str(args.repeats)],
                check=True, capture_output=True, text=True,
            ).stdout.split()[-1])
            for _ in range(args.spread)
        ]  # fmt: skip
        rows.append({
            "horizon": N, "processes": len(us), "min_cpu_us": min(us),
            "median_cpu_us": statistics.median(us), "max_cpu_us": max(us),
            "load at start": load0, "load at end": load(),
        })  # fmt: skip
        print(rows[-1], flush=True)
    pre = (
        f"Generated by `python benchmarks/mpc_backends.py --spread {args.spread} --repeats "
        f'{args.repeats}`: `LinearMPC(solver="daqp")`, default parameters, on the benchmark '
        "walk, in fresh processes one after the other; each process's best thread CPU time per "
        "solve over the repeats (set-up, session, all solves / QP solves, as in "
        "`mpc_backends.md`). Machine: " + ", ".join(f"{k} {v}" for k, v in machine_info().items())
    )
    write_markdown(rows, args.out / "mpc_daqp_spread.md",
                   title="Linear MPC with DAQP per solve, spread over processes",
                   preamble=pre)  # fmt: skip


if __name__ == "__main__":
    main()
