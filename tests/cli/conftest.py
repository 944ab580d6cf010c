"""Fixtures of the command-line tests."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image


@pytest.fixture
def small_map(tmp_path):
    """A 3 x 4 trinary map at 0.5 m: 2 occupied, 2 unknown, 8 free cells."""
    pixels = np.array([[0, 254, 254, 205], [254, 254, 205, 254], [254, 0, 254, 254]], np.uint8)
    Image.fromarray(pixels).save(tmp_path / "small.pgm")
    (tmp_path / "small.yaml").write_text(
        "image: small.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return tmp_path / "small.yaml"
