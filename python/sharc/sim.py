"""Simulation: the paper's case study, as `sharc case-study` runs it (src/sim/case_study.hpp)."""

from ._core.sim import case_study  # noqa: F401

__all__ = ["case_study"]
