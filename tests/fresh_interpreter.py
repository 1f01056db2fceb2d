"""What a fresh interpreter loads: start-up costs are imports, so a test that guards one runs the
code in a new process and lists the modules it pulled in."""

from __future__ import annotations

import json
import subprocess
import sys


def packages_loaded(code: str, package: str) -> list[str]:
    """The modules of top-level `package` in sys.modules after running `code` in a fresh
    interpreter (this one's, with this environment); CalledProcessError if the code fails."""
    probe = (f'{code}\nimport json, sys\n'
             f'print(json.dumps(sorted(m for m in sys.modules\n'
             f'                        if m.split(".")[0] == {package!r})))\n')
    out = subprocess.run([sys.executable, '-c', probe], capture_output=True, text=True,
                         check=True).stdout.strip().splitlines()
    return json.loads(out[-1])
