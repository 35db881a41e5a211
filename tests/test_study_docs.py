"""docs/studies.md documents the store's schema exactly as the code defines it."""

import pathlib
import re

from sedmag.study.tasks import ROW_SCHEMA

DOC = pathlib.Path(__file__).resolve().parents[1] / "docs" / "studies.md"


def test_the_documented_schema_is_the_stores():
    rows = re.findall(r"^\| `(\w+)` \| (\w+) \| (.+) \|$", DOC.read_text(), flags=re.M)
    assert rows == [(n, k, d) for n, k, d in ROW_SCHEMA]
