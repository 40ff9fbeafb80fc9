"""sharc from Python: the C++ shared admittance controller, its classifier, learning and simulation.

The objects are the C++ library's own (sharc._core, built by CMake with pybind11); nothing here
re-implements them. See docs/PYTHON.md.

    import sharc
    controller = sharc.Controller(sharc.Config.load("config/default.yaml"), sharc.Model.default())
    out = controller.replay(sharc.read_stream(sharc.data_path("data/sample_stream.csv")), pose="command")
    out["position"], out["status"] == sharc.Status.OK
"""

import os as _os

from ._core import (  # noqa: F401  (the public API)
    FEATURE_NAMES,
    MAX_CANDIDATES,
    Behaviour,
    Config,
    ConfigError,
    Controller,
    InputError,
    Latch,
    Mode,
    Model,
    Output,
    Status,
    __version__,
    data_dir,
    features,
    read_stream,
)
from . import learn, sim  # noqa: F401


def data_path(relative: str) -> str:
    """The path of a bundled file ('config/default.yaml', 'models/default.json', 'data/sample_stream.csv')."""
    return _os.path.join(data_dir(), relative)


__all__ = [
    "Behaviour",
    "Config",
    "ConfigError",
    "Controller",
    "FEATURE_NAMES",
    "InputError",
    "Latch",
    "MAX_CANDIDATES",
    "Mode",
    "Model",
    "Output",
    "Status",
    "data_dir",
    "data_path",
    "features",
    "learn",
    "read_stream",
    "sim",
]
