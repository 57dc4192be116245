"""mpao from Python: motion plans to articulate everyday objects (SeqIK+θ0, ArtObjSim, MPAO).

numpy arrays in and out (float64 unless said otherwise); poses are 4 × 4 homogeneous matrices,
metres and radians. Every error is an ``mpao.Error`` (or a ``ValueError`` for a bad array, naming
the argument and the expected shape). Long calls release the GIL.
"""

from ._mpao import (
    Error,
    Model,
    ModelError,
    QueryError,
    Robot,
    RobotError,
    TaskPath,
    World,
    WorldError,
    check,
    label,
    search,
    seqik,
    train,
)

__all__ = [
    "Error",
    "Model",
    "ModelError",
    "QueryError",
    "Robot",
    "RobotError",
    "TaskPath",
    "World",
    "WorldError",
    "check",
    "label",
    "search",
    "seqik",
    "train",
]
__version__ = "0.1.0"
