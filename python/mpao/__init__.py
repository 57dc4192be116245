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
    demo,
    eval,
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
    "demo",
    "eval",
    "label",
    "search",
    "seqik",
    "train",
]
__version__ = "0.1.0"

from . import _mpao

# The constructors a pickled mpao object may be rebuilt with (what ``__reduce__`` names).
_REBUILDERS = {
    ("Robot", "_from_urdf_text"),
    ("TaskPath", "line"),
    ("TaskPath", "arc"),
    ("World", "generate"),
    ("World", "_load_verified"),
    ("Model", "_load_verified"),
}


def _rebuild(cls: str, method: str, args: tuple):
    """Unpickles an mpao object: calls ``cls.method(*args)``, one of ``_REBUILDERS``."""
    if (cls, method) not in _REBUILDERS:
        raise Error(f"cannot unpickle {cls}.{method}: not an mpao constructor")
    return getattr(getattr(_mpao, cls), method)(*args)
