"""Shared fixtures: the test room written as .3dm (rhino3dm) into a tmp folder, the CLI."""

import os
import pathlib
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[2]
sys.path.insert(0, str(HERE))  # room.py

import room  # noqa: E402


@pytest.fixture
def cli():
    path = os.environ.get("SOLSTICE_CLI", str(REPO / "target" / "release" / "solstice"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"the solstice CLI is not at {path} (set SOLSTICE_CLI)")
    return path


@pytest.fixture
def epw():
    return str(REPO / "samples" / "office" / "weather" / "USA_NC_Greensboro.723170_TMY3.epw")


@pytest.fixture
def room_3dm(tmp_path):
    """(path, ids) of the room in metres."""
    path = tmp_path / "room.3dm"
    ids = room.write_3dm(path)
    return path, ids
