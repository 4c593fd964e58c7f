"""Root conftest: notebooks run in their own kernel process, which must import this checkout's
biomech even when it is not installed (the kernel inherits PYTHONPATH)."""

import os
from pathlib import Path

ROOT = str(Path(__file__).resolve().parent)
os.environ["PYTHONPATH"] = os.pathsep.join([ROOT, *filter(None, [os.environ.get("PYTHONPATH")])])
