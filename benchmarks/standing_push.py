"""Standing push recovery per direction against the ankle-strategy bound (issue 13, target b).

``python -m benchmarks.standing_push [--stabilizer lipm_tracking] [--generator preview_control]
[--directions 0 45 ...] [--out benchmarks/results/standing_push_<stabilizer>.md]``

HOAP-2 stands on both feet (:func:`standing_plan`: the paper's stance, a rest longer than the
test, so no step is taken); a short push (:data:`PUSH_S` = 20 ms, much shorter than
``1/omega`` = 0.16 s) at the pelvis at :data:`PUSH_AT_S`; "recovered" means no fall within
:data:`AFTER_S` = 3 s after it ends (an IK stop counts as not recovered and is reported apart).
The largest recovered impulse is bisected within ``[0, 1.2 J_max]`` to ``tol`` (default 15 %)
of ``J_max``, so that the first walk is at the issue's target, 60 % (the full study of issue 13
bisects to 5 %), with ``J_max = m omega d`` from
:func:`~zmpbench.sim.disturbances.standing_push_bound`. The push acts on the pelvis, about
40 mm above the CoM: it also gives the body an angular momentum, so the CoM's velocity change is
not exactly ``J / m`` (the bound is for a CoM push; the table states both).
"""

from __future__ import annotations

import argparse
import math
import time
import warnings
from pathlib import Path

from zmpbench.plan import FootstepPlan
from zmpbench.sim import simulate_walk
from zmpbench.sim.disturbances import standing_push_bound
from zmpbench.sim.settings import Push, WalkSettings

PUSH_AT_S = 0.5
PUSH_S = 0.02
AFTER_S = 3.0
DIRECTIONS = (0.0, 180.0, 90.0, 270.0, 45.0, 135.0, 225.0, 315.0)


def standing_plan(rest: float = PUSH_AT_S + PUSH_S + AFTER_S + 1.0) -> FootstepPlan:
    """The paper's stance (feet 0.078 m apart) and a first step after ``rest`` seconds."""
    return FootstepPlan.straight_walk(1, 0.1, 0.078, 1.5, initial_rest=rest)


def push_walk(impulse: float, direction_deg: float, stabilizer: str, generator: str):
    """The standing walk with one push of ``impulse`` [N s] towards ``direction_deg``."""
    a = math.radians(direction_deg)
    f = impulse / PUSH_S
    push = Push(PUSH_AT_S, PUSH_S, (f * math.cos(a), f * math.sin(a), 0.0))
    s = WalkSettings().replace(
        {
            "feedback.stabilizer": stabilizer,
            "timing.max_time": PUSH_AT_S + PUSH_S + AFTER_S,
            "disturbances.pushes": (push,),
        }
    )
    return simulate_walk(standing_plan(), generator, settings=s)


def largest_recovered(
    direction_deg: float, stabilizer: str, generator: str, bound: float, tol: float = 0.15
):
    """Bisection (module docstring): (largest recovered [N s], the lowest failure's reason,
    walks). A walk that ends early (fall or IK stop) is a failure."""
    lo, hi = 0.0, 1.2 * bound
    why, n = None, 0
    while hi - lo > tol * bound + 1e-12:
        mid = 0.5 * (lo + hi)
        res = push_walk(mid, direction_deg, stabilizer, generator)
        n += 1
        if res.fell or res.fall_reason:
            hi, why = mid, res.fall_reason
        else:
            lo = mid
    return lo, why, n


def main(argv=None) -> None:
    warnings.filterwarnings("ignore")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stabilizer", default="lipm_tracking")
    ap.add_argument("--generator", default="preview_control")
    ap.add_argument("--directions", type=float, nargs="+", default=list(DIRECTIONS))
    ap.add_argument("--tol", type=float, default=0.15, help="bisection width / bound")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    from zmpbench.robots import get_robot

    robot = get_robot()
    rows = []
    t0 = time.perf_counter()
    for d in args.directions:
        bound = standing_push_bound(robot, d)
        got, why, n = largest_recovered(d, args.stabilizer, args.generator, bound, args.tol)
        rows.append((d, bound, got, why, n))
        print(f"{d:6.1f} deg: bound {bound:.2f} N s, recovered {got:.2f} ({100 * got / bound:.0f} %)"
              f", {n} walks; first failure: {why}", flush=True)  # fmt: skip
    wall = time.perf_counter() - t0
    out = Path(args.out or f"benchmarks/results/standing_push_{args.stabilizer}.md")
    lines = [
        f"# Standing push recovery, `{args.stabilizer}` on `{args.generator}`\n",
        f"`python -m benchmarks.standing_push --stabilizer {args.stabilizer} --generator "
        f"{args.generator}`: push {1e3 * PUSH_S:.0f} ms at the pelvis at t = {PUSH_AT_S} s, "
        f"recovered = no fall within {AFTER_S} s after it; bisection in [0, 1.2 bound] to "
        f"{100 * args.tol:.0f} % of the bound. {wall:.0f} s of wall time (one process).\n",
        "| direction [deg] | bound m·ω·d [N s] | recovered [N s] | share of bound [%] | "
        "first failure above |",
        "| --- | --- | --- | --- | --- |",
    ]
    for d, b, g, why, _ in rows:
        at_least = "≥ " if why is None else ""  # never failed: the bracket's top was not walked
        why = why or "none in the bracket"
        lines.append(
            f"| {d:g} | {b:.2f} | {at_least}{g:.2f} | {at_least}{100 * g / b:.0f} | {why} |"
        )
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
