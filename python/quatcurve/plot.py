"""Figures in the style of the paper: an orientation curve drawn on the unit sphere, with its rates.

A curve ``q(t)`` is shown as the path ``R(q(t)) · a`` that a fixed body axis ``a`` traces on
the unit sphere (as in Kim, Kim & Shin's figures), with the magnitudes of the body angular
velocity ``|Ω|`` (rad/s) and acceleration ``|Ω̇|`` (rad/s²) over time below: :func:`plot_curve`.
:func:`plot_trajectory` compares a curve with the data it was built from (rates against the
data's finite differences, residuals, the path). :func:`sphere_points`, :func:`draw_sphere` and
:func:`finite_difference_rates` are the pieces, for figures of your own.

The plotting functions draw through matplotlib's object-oriented API (a
``matplotlib.figure.Figure`` on an Agg canvas) and write a PNG file, or return the figure when
given no path: no display needed, and neither the selected backend nor pyplot's figures are
touched.
``AXES`` maps the names ``"x"``, ``"y"``, ``"z"`` to the body axes' unit vectors.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["AXES", "sphere_points", "draw_sphere", "plot_curve", "plot_trajectory", "finite_difference_rates"]

AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def sphere_points(quats: np.ndarray, axis: Sequence[float] = AXES["x"]) -> np.ndarray:
    """Rotate a body axis by each quaternion: the points ``R(q) · axis`` on the unit sphere.

    Parameters
    ----------
    quats : array_like, shape (m, 4)
        Quaternions, scalar-last (normalised; non-zero).
    axis : array_like, shape (3,), optional
        The body axis (default x, ``(1, 0, 0)``); a unit vector gives points on the unit
        sphere, others points on the sphere of its length.

    Returns
    -------
    ndarray, shape (m, 3)
        The rotated axis, world frame.

    Raises
    ------
    ValueError
        If `quats` is not (m, 4), or a quaternion is not finite or zero (``quats[i]``), or
        `axis` is not a finite 3-vector.

    Examples
    --------
    >>> import numpy as np
    >>> from quatcurve.plot import sphere_points
    >>> q = np.array([[0, 0, 0, 1], [0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)]])   # 0°, 90° about z
    >>> sphere_points(q).round(12)
    array([[1., 0., 0.],
           [0., 1., 0.]])
    """
    from ._convert import as_finite_quats, as_vec3

    return Rotation.from_quat(as_finite_quats(quats, "quats")).apply(as_vec3(axis, "axis"))


def draw_sphere(ax: Any, n: int = 18) -> None:
    """Draw a light wireframe unit sphere on 3-D axes, with equal aspect and labelled axes.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
        The axes (``fig.add_subplot(projection="3d")``).
    n : int, optional
        Latitude lines (default 18; twice as many longitude lines).

    See Also
    --------
    sphere_points : Points to plot on it.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from quatcurve.plot import draw_sphere
    >>> fig = Figure()
    >>> ax = fig.add_subplot(projection="3d")
    >>> draw_sphere(ax)
    >>> [float(x) for x in ax.get_xlim()], ax.get_zlabel()
    ([-1.05, 1.05], 'z')
    """
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 2 * n + 1), np.linspace(0, np.pi, n + 1))
    ax.plot_wireframe(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v),
                      color="0.8", linewidth=0.4)
    ax.set_box_aspect((1, 1, 1))
    for s in "xyz":
        getattr(ax, f"set_{s}lim")(-1.05, 1.05)
        getattr(ax, f"set_{s}label")(s)


def _samples(samples: Any) -> int:
    """The number of curve points to draw, 2 to 1,000,000 (an error, never clamped)."""
    from ._convert import as_count

    n = as_count(samples, "samples")
    if not 2 <= n <= 10**6:
        raise ValueError(f"samples = {n} is out of range [2, 1000000]")
    return n


def _figure(figsize: Any) -> Any:
    """A matplotlib ``Figure`` on its own Agg canvas: saving it selects no backend and pyplot
    never holds it (a library does not change process-wide settings)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig


def plot_curve(
    curve: Any,
    path: Optional[str] = None,
    t: Optional[np.ndarray] = None,
    controls: Optional[np.ndarray] = None,
    axis: str = "x",
    title: Optional[str] = None,
    samples: int = 400,
) -> Any:
    """Plot a curve on the unit sphere with its rates, in the style of the paper.

    The figure (770 × 990 pixels) has the path of body axis `axis` on the unit sphere, the
    `controls` marked on it, and below ``|Ω|`` (rad/s) and ``|Ω̇|`` (rad/s²), the magnitudes of the
    body angular velocity and acceleration, over `t`.

    Parameters
    ----------
    curve : quatcurve.Curve
        The curve (anything with ``domain`` and ``kinematics(t, order=2)``).
    path : str, optional
        The PNG file to write (overwritten if it exists); without it the figure is returned
        unsaved (for a notebook, or to draw on further).
    t : array_like, optional
        The times to draw (default `samples` equally spaced over the domain).
    controls : array_like, shape (k, 4), optional
        Control or key rotations to mark, scalar-last quaternions.
    axis : {"x", "y", "z"}, optional
        The body axis drawn on the sphere (default ``"x"``).
    title : str, optional
        The figure's title.
    samples : int, optional
        The number of times without `t` (default 400; 2 to 1,000,000).

    Returns
    -------
    str or matplotlib.figure.Figure
        `path` when given, else the figure.

    Raises
    ------
    ValueError
        If `axis` is not one of the choices, `samples` is out of range, a time leaves the
        domain (``t[i]``), or `controls` is not (k, 4), not finite or zero (``controls[i]``).
    OSError
        If the file cannot be written.

    See Also
    --------
    plot_trajectory : A curve against its data.

    Examples
    --------
    >>> import os, tempfile
    >>> from matplotlib.image import imread
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.plot import plot_curve
    >>> tmp = tempfile.TemporaryDirectory()
    >>> controls = R.from_rotvec([[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 1]])
    >>> c = qc.BSpline(controls)
    >>> path = plot_curve(c, os.path.join(tmp.name, "c.png"), controls=controls.as_quat(),
    ...                   title="a cubic B-spline")
    >>> imread(path).shape            # height, width, RGBA
    (990, 770, 4)
    >>> tmp.cleanup()

    Without a path, the figure (a notebook shows it):

    >>> fig = plot_curve(c)
    >>> len(fig.axes), fig.axes[2].get_xlabel()
    (3, 't')
    """
    from ._convert import as_choice

    a = AXES[as_choice(axis, "axis", tuple(AXES))]
    if t is None:
        t = np.linspace(*curve.domain, _samples(samples))
    k = curve.kinematics(t, order=2)
    pts = sphere_points(k.q, a)
    fig = _figure((7, 9))
    gs = fig.add_gridspec(3, 1, height_ratios=[3, 1, 1])
    ax = fig.add_subplot(gs[0], projection="3d")
    draw_sphere(ax)
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color="C0", linewidth=2, label=rf"$R(q(t))\,e_{axis}$")
    if controls is not None and len(controls):
        from ._convert import as_finite_quats

        c = sphere_points(as_finite_quats(controls, "controls"), a)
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
    return _save(fig, path, dpi=110)


def _save(fig: Any, path: Optional[str], dpi: int) -> Any:
    """``path`` after saving ``fig`` there as a PNG, or ``fig`` itself without a path."""
    if path is None:
        return fig
    fig.savefig(path, dpi=dpi)
    return path


def finite_difference_rates(times: np.ndarray, rotations: Rotation) -> tuple:
    """Estimate the body rates of sampled rotations by finite differences.

    For comparison with a curve's exact rates: ``Ω_i = Log(q_i⁻¹ q_{i+1}) / Δt_i`` (body
    frame, rad/s) at the interval midpoints, and Ω̇ the differences of those (rad/s²) at their
    midpoints. Both are second-order accurate at the midpoints for equal spacing.

    Parameters
    ----------
    times : array_like, shape (n,)
        Sample times, strictly increasing (s).
    rotations : scipy.spatial.transform.Rotation
        The n sampled rotations.

    Returns
    -------
    t_mid : ndarray, shape (n - 1,)
        The interval midpoints.
    omega : ndarray, shape (n - 1, 3)
        Body angular velocity at `t_mid` (rad/s).
    t_mid2 : ndarray, shape (n - 2,)
        The midpoints of `t_mid`.
    alpha : ndarray, shape (n - 2, 3)
        Body angular acceleration at `t_mid2` (rad/s²).

    Raises
    ------
    ValueError
        If `times` is empty, not 1-D, not finite or not strictly increasing (naming the first
        repeated or decreasing one, ``times[i]``), or `rotations` does not hold one rotation per
        time.
    TypeError
        If `times` is not numeric.

    Examples
    --------
    A rotation about z at the angle ``t²``: Ω = 2t and Ω̇ = 2, exactly at the midpoints:

    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.plot import finite_difference_rates
    >>> t = np.array([0.0, 0.5, 1.0, 1.5])
    >>> tm, w, tm2, a = finite_difference_rates(t, R.from_rotvec(np.c_[0 * t, 0 * t, t**2]))
    >>> tm.tolist(), w[:, 2].round(12).tolist(), a[:, 2].round(12).tolist()
    ([0.25, 0.75, 1.25], [0.5, 1.5, 2.5], [2.0, 2.0])
    """
    from ._convert import as_sorted

    t = as_sorted(times, "times")  # a repeated time would divide by zero
    if not isinstance(rotations, Rotation) or rotations.single or len(rotations) != len(t):
        got = type(rotations).__name__ if not isinstance(rotations, Rotation) else 1 if rotations.single else len(rotations)
        raise ValueError(f"rotations must be a Rotation of {len(t)} (one per time), got {got}")
    dt = np.diff(t)
    w = (rotations[:-1].inv() * rotations[1:]).as_rotvec() / dt[:, None]
    tm = 0.5 * (t[1:] + t[:-1])
    a = np.diff(w, axis=0) / np.diff(tm)[:, None]
    return tm, w, 0.5 * (tm[1:] + tm[:-1]), a


def _thin(n: int, at_most: int) -> np.ndarray:
    """Indices of at most ``at_most`` of ``n`` points, evenly spread (first and last kept)."""
    return np.unique(np.linspace(0, n - 1, min(n, at_most)).round().astype(int)) if n else np.zeros(0, int)


def plot_trajectory(curve: Any, traj: Any, path: Optional[str] = None, position: Any = None,
                    residuals: Optional[np.ndarray] = None, title: Optional[str] = None, samples: int = 4000,
                    axis: str = "x") -> Any:
    """Plot a curve against the data it was built from.

    The figure (1100 × 1000 pixels) shows per-axis body Ω (rad/s) and Ω̇ (rad/s²) over time,
    with the data's finite-difference rates (:func:`finite_difference_rates`) overlaid and
    marked as such (clipped to the curve's range when noisy); the orientation residuals at the
    data (deg); and the path in 3-D when `position` is given, else the image of body axis `axis`
    on the unit sphere with the data's. Long data (20,000 keys) stays readable: at most
    `samples` curve points and a thinned, small-marker data trace.

    Parameters
    ----------
    curve : quatcurve.Curve
        The orientation curve.
    traj : quatcurve.io.Trajectory
        The data (``times``, ``rotations``, and ``positions`` for the path).
    path : str, optional
        The PNG file to write (overwritten if it exists); without it the figure is returned
        unsaved.
    position : quatcurve.PositionCurve, optional
        A position curve ``p(t)`` to draw as the path, with the data's positions.
    residuals : array_like, shape (n, 3), optional
        Orientation residuals at the data as rotation vectors (rad), such as a fit's; default
        the curve's own misses ``Log(q(t_i)⁻¹ q_i)``.
    title : str, optional
        The figure's title.
    samples : int, optional
        Curve points drawn (default 4000; 2 to 1,000,000).
    axis : {"x", "y", "z"}, optional
        The body axis drawn on the sphere (default ``"x"``).

    Returns
    -------
    str or matplotlib.figure.Figure
        `path` when given, else the figure.

    Raises
    ------
    ValueError
        If `axis` is not one of the choices, `samples` is out of range, a data time lies
        outside the curve's domain (``t[i]``), or `residuals` is not (n, 3) or not finite
        (``residuals[i]``).
    TypeError
        If `samples` is not an integer.
    OSError
        If the file cannot be written.

    See Also
    --------
    plot_curve : One curve in the paper's style.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np, quatcurve as qc
    >>> from matplotlib.image import imread
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.plot import plot_trajectory
    >>> tmp = tempfile.TemporaryDirectory()
    >>> t = np.linspace(0, 2, 50)
    >>> data = qc.io.Trajectory(t, R.from_rotvec(np.c_[np.sin(t), t, 0 * t]))
    >>> curve = qc.BSpline.interpolate(data.times, data.rotations)
    >>> path = plot_trajectory(curve, data, os.path.join(tmp.name, "fit.png"), title="interpolation")
    >>> imread(path).shape            # height, width, RGBA
    (1000, 1100, 4)
    >>> tmp.cleanup()
    """
    from ._convert import as_choice

    a = AXES[as_choice(axis, "axis", tuple(AXES))]
    ts = np.linspace(*curve.domain, _samples(samples))
    k = curve.kinematics(ts, order=2)
    td, rot = np.asarray(traj.times), traj.rotations
    if residuals is None:
        residuals = (curve(td).inv() * rot).as_rotvec()
    else:
        from ._convert import as_points

        residuals = as_points(residuals, "residuals")
        if len(residuals) != len(td):
            raise ValueError(f"residuals must have one row per data time ({len(td)}), got {len(residuals)}")
    tm, w, tm2, alpha = finite_difference_rates(td, rot) if len(td) > 2 else (td[:0],) * 4
    fig = _figure((11, 10))
    gs = fig.add_gridspec(3, 2, height_ratios=[1, 1, 1.4])
    for row, (vals, fd_t, fd, label) in enumerate([(k.omega, tm, w, r"$\Omega$ (rad/s, body)"),
                                                    (k.alpha, tm2, alpha, r"$\dot\Omega$ (rad/s$^2$, body)")]):
        ax = fig.add_subplot(gs[row, :])
        keep = _thin(len(fd_t), 3000)
        for j, name in enumerate("xyz"):
            ax.plot(ts, vals[:, j], color=f"C{j}", linewidth=1.2, label=f"{name} (curve)")
            if len(keep):
                ax.plot(fd_t[keep], fd[keep, j], ".", color=f"C{j}", markersize=2, alpha=0.35,
                        label=f"{name} (finite differences of the data)" if j == 0 else None)
        lo, hi = float(vals.min()), float(vals.max())
        pad = 0.25 * (hi - lo) + 1e-9 * max(1.0, abs(hi))
        if len(keep) and (fd[keep].min() < lo - pad or fd[keep].max() > hi + pad):  # noisy data: the curve's range
            ax.set_ylim(lo - pad, hi + pad)
            ax.text(0.01, 0.03, "finite differences clipped to the curve's range", transform=ax.transAxes, fontsize=7)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7, ncol=4)
        if row == 0 and title:
            ax.set_title(title)
    ax.set_xlabel("t (s since the first stamp)")
    ax = fig.add_subplot(gs[2, 0])
    keep = _thin(len(td), 6000)
    ax.plot(td[keep], np.degrees(np.linalg.norm(residuals, axis=1))[keep], ".", markersize=2, color="C3")
    ax.set_ylabel("orientation residual (deg)")
    ax.set_xlabel("t (s)")
    ax.grid(alpha=0.3)
    if position is not None:
        ax3 = fig.add_subplot(gs[2, 1], projection="3d")
        p = position(ts)
        ax3.plot(p[:, 0], p[:, 1], p[:, 2], color="C0", linewidth=1)
        if traj.positions is not None:
            pd = traj.positions[keep]
            ax3.scatter(pd[:, 0], pd[:, 1], pd[:, 2], s=1, color="C3", depthshade=False)
        ax3.set_title("path (positions)", fontsize=9)
    else:
        ax3 = fig.add_subplot(gs[2, 1], projection="3d")
        draw_sphere(ax3, n=12)
        pts = sphere_points(k.q, a)
        ax3.plot(pts[:, 0], pts[:, 1], pts[:, 2], color="C0", linewidth=1)
        d = sphere_points(rot[keep].as_quat(), a)
        ax3.scatter(d[:, 0], d[:, 1], d[:, 2], s=1, color="C3", depthshade=False)
        ax3.set_title(f"body axis {axis} on the unit sphere", fontsize=9)
    fig.tight_layout()
    return _save(fig, path, dpi=100)
