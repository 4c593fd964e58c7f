"""Locomotion: gait phases, impacts and passive dynamic walking."""
