"""rig: the virtual shaker test rig (MuJoCo twin of the seed's 1/5-scale quarter-car rig).

* `rig.build(config, **options)` composes the MJCF assemblies of ``models/mjcf`` into a test
  configuration and settles it; `rig.configs()` lists the configurations and their options.
* `rig.linear_frf(model, inputs=..., outputs=..., frequency_hz=...)` gives the linearised FRF
  of a friction-free configuration as an `fbs.FRF`.
* `rig.report` holds the output helpers shared by the experiments.
"""

__version__ = "0.1.0"

from .assembly import ConfigError, build, configs, settle, settled_data  # noqa: E402
from .linear import linear_frf, linearize  # noqa: E402

__all__ = ["build", "configs", "settle", "settled_data", "linear_frf", "linearize", "ConfigError", "__version__"]
