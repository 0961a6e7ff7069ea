"""One python-control block per box of the paper's block diagram (Fig. 6)."""

from .actuator import actuator
from .wing import wing

__all__ = ["actuator", "wing"]
