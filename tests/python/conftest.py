import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

ROOT = Path(__file__).resolve().parents[2]
MOCAP = ROOT.parent / "shared" / "mocap"
FIXTURES = ROOT / "tests" / "fixtures"

needs_mocap = pytest.mark.skipif(not (MOCAP / "MANIFEST.tsv").exists(), reason="../shared/mocap is not here")
