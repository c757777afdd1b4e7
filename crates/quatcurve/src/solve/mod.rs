//! The one nonlinear solver of the crate: banded Gauss–Newton / Levenberg–Marquardt.

pub(crate) mod band;
