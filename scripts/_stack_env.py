"""Run the importing script inside the stack's environment (imported first by every script).

Outside it (no MFI_ROOT: neither `source scripts/env.sh` nor `scripts/shell`), the script is run
again through scripts/env.sh with the venv's python and the same arguments, so that
`python3 scripts/fly.py ...` from a plain shell works as inside one. Without a bootstrap, env.sh
prints its one line ("run scripts/bootstrap first") and the command exits 1: no traceback.
Standard library only: it runs before numpy is importable.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

#: Set by scripts/env.sh: the environment is active.
ACTIVE = 'MFI_ROOT'
ENV_SH = Path(__file__).resolve().parent / 'env.sh'


def ensure() -> None:
    """Return if the environment is active; otherwise replace this process by the script run
    inside it (bash sources env.sh, then execs the venv's python on the same argv)."""
    if os.environ.get(ACTIVE):
        return
    script = os.path.abspath(sys.argv[0])
    os.execvp('bash', ['bash', '-c', 'source "$0" && exec python "$@"', str(ENV_SH), script,
                       *sys.argv[1:]])


ensure()
