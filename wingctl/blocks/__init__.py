"""One python-control block per box of the paper's block diagram (Fig. 6).

Each factory returns a ``NonlinearIOSystem`` with named signals, bound to
its :class:`~wingctl.params.WingParams` at construction.
"""

from .actuator import actuator
from .controller import pi_controller
from .eskin import eskin
from .observer import observer
from .reference import lift_inversion
from .wing import wing

__all__ = ["actuator", "eskin", "lift_inversion", "observer", "pi_controller", "wing"]
