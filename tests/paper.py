"""The paper's LaTeX source, when the shared folder sits beside the checkout.

Outside CI a clone without it skips the label tests (the reason shows in pytest's summary, which
runs with -rs); in CI (CI set) a missing paper is a failure, never a silent skip.
"""
import os
import re
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[1].parent / "shared" / "paper" / "000_4a3264fb9f8f1462.txt"


def paper_labels(source=SOURCE):
    if not source.exists():
        reason = f"paper source not found beside the checkout ({source.name})"
        if os.environ.get("CI"):
            pytest.fail(f"{reason}: CI needs the shared folder beside the clone")
        pytest.skip(reason)
    return re.findall(r"\\label\{([^}]*)\}", source.read_text())
