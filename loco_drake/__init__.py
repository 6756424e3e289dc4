"""loco-drake: DCM walking, BID running and whole-body QP control as Drake systems.

The mathematics lives in pure-numpy cores (:mod:`loco_drake.tools`,
:mod:`loco_drake.walking`, :mod:`loco_drake.running`, :mod:`loco_drake.wbc`);
:mod:`loco_drake.systems` wraps them as Drake ``LeafSystem`` s and
:mod:`loco_drake.experiments` wires them into diagrams around a ``MultibodyPlant``, runs
them and writes their results (:func:`loco_drake.experiments.run_experiment`).
"""

from loco_drake.errors import ConfigError, InfeasibleError, LocoDrakeError

__version__ = "0.1.0"
__all__ = ["ConfigError", "InfeasibleError", "LocoDrakeError", "__version__"]
