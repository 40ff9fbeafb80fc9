"""Simulation: the paper's case study, as `sharc case-study` runs it (src/sim/case_study.hpp)."""

from ._core.sim import case_study, check_config, modes, population_id  # noqa: F401

__all__ = ["case_study", "check_config", "modes", "population_id"]
