"""MFI plant core: rigid body, thorax, wing kinematics and quasi-steady aerodynamics (ROS-free).

Import the modules you need (``mfi_sim.plant``, ``mfi_sim.trim`` ...); this package file stays
light so that importing ``mfi_sim`` neither compiles numba kernels nor reads data files.
"""

__all__ = [
    'aero',
    'dynamics',
    'errors',
    'kinematics',
    'maps',
    'params',
    'plant',
    'thorax',
]
