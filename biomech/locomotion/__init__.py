"""Locomotion: gait phases, impacts and passive dynamic walking; loop closures and the
double-support closed chain (eq. 16-18)."""

from biomech.locomotion.double_support import double_support_dynamics

__all__ = ["double_support_dynamics"]
