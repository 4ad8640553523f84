"""Makes the helpers at the top of tests/ (``netports``) importable from every test folder."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
