import json
import subprocess
import sys

import vibrobed


def test_module_entry_point_reports_versions():
    out = subprocess.run([sys.executable, "-m", "vibrobed", "info"], capture_output=True, text=True, check=True)
    data = json.loads(out.stdout)
    assert data["vibrobed"] == vibrobed.__version__
    assert data["engine"] == vibrobed.__version__
