"""rig: the virtual shaker test rig (MuJoCo twin of the seed's 1/5-scale quarter-car rig).

This release holds the reporting helpers shared by the experiments (`rig.report`); the MJCF
corner model, shaker tests and CLI arrive with issues 3 and 4. Importing `rig` does not import
mujoco.
"""

__version__ = "0.1.0"
