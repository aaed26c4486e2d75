"""Seed paper Fig. 2: a step ZMP reference through the convolution sum, and the jerk it causes.

Run ``python -m paper_repro.fig2 [--out DIR]``; writes ``fig2.png``, ``fig2.svg`` and ``fig2.json``.
The numbers come from :func:`analysis.paper.fig2_response` (0.1 m step at t = 2 s, 5 s window,
T_s = 10 ms, H = l = 1 m); this module only draws them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from analysis.paper import fig2_response
from paper_repro._common import draw_response, parse_args, save_figure

NAME = "fig2"


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Draw Fig. 2 into ``--out`` (default ``figures/``); returns the files written."""
    args = parse_args(argv, __doc__.splitlines()[0])
    resp = fig2_response()
    p, m = resp.parameters, resp.metrics
    title = (
        f"Fig. 2 (seed paper): step ZMP reference, {p['step_height_m']:g} m at "
        f"t = {p['step_time_s']:g} s"
    )
    note = (
        f"max |jerk| = {m['max_abs_jerk_m_s3']:.3g} m/s$^3$\n"
        f"max |acc| = {m['max_abs_acc_m_s2']:.3g} m/s$^2$"
    )
    fig = draw_response(resp, title, note, note_at_top=False)
    return save_figure(fig, resp.to_json(), args.out, NAME)


if __name__ == "__main__":
    main()
