"""Training and evaluation of the intention classifier on arrays: `sharc train`, `evaluate` and
`generate` (src/learn, src/sim/dataset.hpp) without files."""

from ._core.learn import evaluate, generate, train  # noqa: F401

__all__ = ["evaluate", "generate", "train"]
