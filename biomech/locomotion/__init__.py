"""Whole-body locomotion: loop closures, double support (eq. 16-18), gait phases."""

from biomech.locomotion.double_support import double_support_dynamics

__all__ = ["double_support_dynamics"]
