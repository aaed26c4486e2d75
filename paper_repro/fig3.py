"""Seed paper Fig. 3: a gradually rising ZMP reference through the convolution sum: less jerk.

Run ``python -m paper_repro.fig3 [--out DIR]``; writes ``fig3.png``, ``fig3.svg`` and ``fig3.json``.
The numbers come from :func:`analysis.paper.fig3_response`: a linear ramp of 0.1 m centred at
t = 2 s whose duration comes from the jerk-bound design of Sec. II-C (Eqs. 9, 11) with a 3 m/s^3
bound and a 0.12 m/s maximum CoM speed; T_s = 10 ms, H = l = 1 m. This module only draws them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from analysis.paper import fig3_response
from paper_repro._common import draw_response, parse_args, save_figure

NAME = "fig3"


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Draw Fig. 3 into ``--out`` (default ``figures/``); returns the files written."""
    args = parse_args(argv, __doc__.splitlines()[0])
    resp = fig3_response()
    p, m = resp.parameters, resp.metrics
    title = (
        f"Fig. 3 (seed paper): ramp ZMP reference, {p['step_height_m']:g} m over "
        f"{p['ramp_duration_s']:.3f} s\nramp from Eqs. 9, 11: |jerk| $\\leq$ {p['design_max_jerk_m_s3']:g} m/s$^3$, "
        f"max |CoM speed| {p['design_max_com_speed_m_s']:g} m/s"
    )
    note = (
        f"max |jerk| = {m['max_abs_jerk_m_s3']:.3g} m/s$^3$ "
        f"(step of Fig. 2: {m['step_max_abs_jerk_m_s3']:.3g}, {m['jerk_reduction_factor']:.0f}x less)\n"
        f"max |acc| = {m['max_abs_acc_m_s2']:.3g} m/s$^2$, "
        f"peak CoM speed = {m['peak_com_speed_m_s']:.3g} m/s"
    )
    fig = draw_response(resp, title, note, jerk_bound=p["design_max_jerk_m_s3"])
    return save_figure(fig, resp.to_json(), args.out, NAME)


if __name__ == "__main__":
    main()
