"""Shared fixtures: every Warp device found here (CPU always, CUDA when present)."""
import os
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

from aerowarp.device import available_devices  # noqa: E402

DEVICES = available_devices()
ROOT = Path(__file__).resolve().parents[1]


def pytest_report_header(config):
    return f"aerowarp test devices: {', '.join(DEVICES)}"


@pytest.fixture(params=DEVICES)
def device(request):
    return request.param
