from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy.typing as npt

from . import ConfigLike, Model, ModelLike

def train(X: npt.ArrayLike, y: Union[Sequence[str], npt.ArrayLike], *, class_names: Optional[Sequence[str]] = None,
          t: Optional[npt.ArrayLike] = None, user: Optional[npt.ArrayLike] = None, dt: Optional[float] = None,
          arch: str = "memory", hidden: Union[int, Sequence[int], None] = None, activation: str = "tanh",
          epochs: int = 200, batch_size: int = 64, learning_rate: float = 3e-3, weight_decay: float = 1e-5,
          validation_fraction: float = 0.15, patience: int = 20, balanced: bool = False, seed: int = 1,
          memory_impulse: Optional[float] = None, memory_hold: Optional[float] = None) -> Model: ...
def evaluate(model: Model, X: npt.ArrayLike, y: Union[Sequence[str], npt.ArrayLike], *, dt: Optional[float] = None,
             t: Optional[npt.ArrayLike] = None, user: Optional[npt.ArrayLike] = None, config: ConfigLike = None,
             splice: Optional[Tuple[float, float]] = None, splice_seed: int = 1) -> Dict[str, Any]: ...
def generate(*, users: int = 10, seed: int = 1, samples: int = 10000, rate: float = 100.0, first_user: int = 0,
             config: ConfigLike = None, model: ModelLike = None) -> Dict[str, Any]: ...
