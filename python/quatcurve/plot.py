"""Figures in the style of the paper: a curve projected on the unit sphere (the image
``R(q(t)) · a`` of a fixed body axis ``a``), with |Ω| and |Ω̇| over time below.

Uses matplotlib with the Agg backend (no display needed).
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["AXES", "sphere_points", "draw_sphere", "plot_curve"]

AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def sphere_points(quats: np.ndarray, axis: Sequence[float] = AXES["x"]) -> np.ndarray:
    """``R(q) · axis`` for scalar-last quaternions ``quats`` (m, 4): points on the unit sphere.

    >>> sphere_points(np.array([[0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)]])).round(12)
    array([[0., 1., 0.]])
    """
    return Rotation.from_quat(np.asarray(quats).reshape(-1, 4)).apply(np.asarray(axis, float))


def draw_sphere(ax: Any, n: int = 18) -> None:
    """A light wireframe unit sphere on the 3-D axes ``ax``.

    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig = plt.figure(); draw_sphere(fig.add_subplot(projection="3d")); plt.close(fig)
    """
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 2 * n + 1), np.linspace(0, np.pi, n + 1))
    ax.plot_wireframe(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v),
                      color="0.8", linewidth=0.4)
    ax.set_box_aspect((1, 1, 1))
    for s in "xyz":
        getattr(ax, f"set_{s}lim")(-1.05, 1.05)
        getattr(ax, f"set_{s}label")(s)


def plot_curve(
    curve: Any,
    path: str,
    t: Optional[np.ndarray] = None,
    controls: Optional[np.ndarray] = None,
    axis: str = "x",
    title: Optional[str] = None,
    samples: int = 400,
) -> str:
    """Writes ``path`` (PNG): the curve's image of body axis ``axis`` on the unit sphere, the
    ``controls`` (scalar-last quaternions, marked), and |Ω| (rad/s), |Ω̇| (rad/s²) over ``t``.

    >>> import os, tempfile, quatcurve as qc
    >>> c = qc.BSpline(Rotation.from_rotvec([[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 1]]))
    >>> p = plot_curve(c, os.path.join(tempfile.mkdtemp(), "c.png"), controls=c._args[0])
    >>> os.path.getsize(p) > 10000
    True
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ._convert import as_choice, as_count

    a = AXES[as_choice(axis, "axis", tuple(AXES))]
    if t is None:
        n = as_count(samples, "samples")
        if not 2 <= n <= 10**6:
            raise ValueError(f"samples = {n} is out of range [2, 1000000]")
        t = np.linspace(*curve.domain, n)
    k = curve.kinematics(t, order=2)
    pts = sphere_points(k.q, a)
    fig = plt.figure(figsize=(7, 9))
    gs = fig.add_gridspec(3, 1, height_ratios=[3, 1, 1])
    ax = fig.add_subplot(gs[0], projection="3d")
    draw_sphere(ax)
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color="C0", linewidth=2, label=rf"$R(q(t))\,e_{axis}$")
    if controls is not None and len(controls):
        c = sphere_points(np.asarray(controls), a)
        ax.scatter(c[:, 0], c[:, 1], c[:, 2], color="C3", s=30, depthshade=False, label="control/key rotations")
    ax.legend(loc="upper left", fontsize=8)
    if title:
        ax.set_title(title)
    for row, (vals, label) in enumerate([(k.omega, r"$|\Omega|$ (rad/s)"), (k.alpha, r"$|\dot\Omega|$ (rad/s$^2$)")], start=1):
        axr = fig.add_subplot(gs[row])
        axr.plot(t, np.linalg.norm(vals, axis=1), color=f"C{row}")
        axr.set_ylabel(label)
        axr.grid(alpha=0.3)
    axr.set_xlabel("t")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
