"""The paper's numbers and the shipped model's path, as the tests' independent expectation.

Written here once, from the paper (its LQR design: Q = diag(10, 20, 20, 1, 1, 1),
R = diag(1, 2, 5)), not imported from mfi_control.lqr: a test that compares the package's
defaults with these checks the package against the paper.
"""

from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
#: The attitude model the controller node loads by default (identified at 150 Hz).
SHIPPED_MODEL = ROOT / 'ros2_ws' / 'src' / 'mfi_control' / 'config' / 'identified_model.yaml'
#: The paper's LQR weights (diagonals, and as matrices).
PAPER_Q_DIAG = np.array([10.0, 20.0, 20.0, 1.0, 1.0, 1.0])
PAPER_R_DIAG = np.array([1.0, 2.0, 5.0])
PAPER_Q = np.diag(PAPER_Q_DIAG)
PAPER_R = np.diag(PAPER_R_DIAG)
