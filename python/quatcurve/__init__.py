"""quatcurve: smooth unit-quaternion curves in the cumulative form of Kim, Kim & Shin (1995).

Orientation curves (Bézier, Hermite, B-spline of any order and knots, piecewise slerp) with
exact physical angular velocity, acceleration and jerk, evaluated by a Rust core. Rotations are
``scipy.spatial.transform.Rotation`` objects or ``(n, 4)`` quaternion arrays, scalar-last
``(x, y, z, w)`` unless ``scalar_first=True``.

>>> import numpy as np, quatcurve as qc
>>> from scipy.spatial.transform import Rotation as R
>>> c = qc.BSpline(R.from_rotvec([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0], [0, 1, 0.5]]))
>>> t = np.linspace(*c.domain, 7)
>>> c(t).as_quat().shape, c(t, 1).shape, c.angular_acceleration(t, frame="world").shape
((7, 4), (7, 3), (7, 3))
"""

from ._bezier import Bezier, Hermite
from ._bspline import BSpline, ConvergenceError, FitReport, MinimumEnergyReport, PiecewiseSlerp
from ._curve import Curve, Kinematics
from ._hermite_spline import HermiteSpline
from .motion import MotionFitReport, MotionKinematics, PositionCurve, RigidMotion, sweep
from . import io  # noqa: E402  (quatcurve.io: trajectory files)
from .clip import AnimationClip, ClipChannel  # glTF animation clips (quatcurve.clip)

__all__ = ["Curve", "Kinematics", "Bezier", "Hermite", "BSpline", "PiecewiseSlerp", "HermiteSpline", "FitReport", "MinimumEnergyReport", "ConvergenceError",
           "PositionCurve", "RigidMotion", "MotionKinematics", "MotionFitReport", "sweep", "AnimationClip", "ClipChannel"]
__version__ = "0.1.0"
