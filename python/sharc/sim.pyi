import os
from typing import Any, Dict, List, Optional, Sequence, Union

from . import ConfigLike, Model

def case_study(config: ConfigLike = None, model: Union[Model, str, "os.PathLike[str]", None] = "default", *,
               users: Optional[int] = None, trials: Optional[int] = None, seed: Optional[int] = None,
               first_user: Optional[int] = None,
               plant: str = "mujoco", faults: bool = False, modes: Optional[Sequence[str]] = None,
               prediction: str = "", tank: str = "", threads: int = 0,
               out: Union[str, "os.PathLike[str]", None] = None,
               **kwargs: Any) -> Dict[str, Any]: ...  # kwargs: keys of the case_study section
def check_config(config: ConfigLike) -> None: ...
def modes() -> List[Dict[str, Any]]: ...
def population_id(user: int) -> int: ...
