"""The paper's LaTeX source, when the shared folder sits beside the checkout."""
import re
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[1].parent / "shared" / "paper" / "000_4a3264fb9f8f1462.txt"


def paper_labels():
    if not SOURCE.exists():
        pytest.skip(f"paper source not found beside the checkout ({SOURCE.name})")
    return re.findall(r"\\label\{([^}]*)\}", SOURCE.read_text())
