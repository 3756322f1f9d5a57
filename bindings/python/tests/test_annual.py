"""Annual daylight through the Python package: the same numbers as `solstice annual` for the
same seed, DA consistent with the hourly matrix, progress and cancellation, and weather errors
that name the line."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

import solstice
from conftest import OFFICE, cli_path

EPW = OFFICE / "weather" / "USA_NC_Greensboro.723170_TMY3.epw"
SAMPLES = 256  # a fast run: these tests check plumbing and parity, not accuracy
SEED = 3


def grid() -> np.ndarray:
    return np.loadtxt(OFFICE / "grid.pts")


@pytest.fixture(scope="module")
def office():
    with solstice.Scene(OFFICE / "materials.rad") as scene:
        scene.load(OFFICE / "office.rad")
        yield scene


@pytest.fixture(scope="module")
def weather():
    with solstice.Weather(EPW) as w:
        yield w


@pytest.fixture(scope="module")
def year(office, weather):
    return office.annual(grid(), weather, samples=SAMPLES, seed=SEED, hourly=True)


def test_matches_the_command_line(year, tmp_path):
    exe = cli_path()
    if exe is None:
        pytest.skip("no solstice command line beside the library or above it")
    subprocess.run(
        [str(exe), "annual", str(OFFICE / "materials.rad"), str(OFFICE / "office.rad"),
         "--points", str(OFFICE / "grid.pts"), "--weather", str(EPW), "--out", str(tmp_path),
         "--samples", str(SAMPLES), "--seed", str(SEED), "--quiet"],
        check=True, capture_output=True,
    )
    cli = json.loads((tmp_path / "metrics.json").read_text())
    assert year.sda == pytest.approx(cli["sda"], abs=1e-9)
    assert year.ase == pytest.approx(cli["ase"], abs=1e-9)
    assert year.da_mean == pytest.approx(cli["da_mean"], abs=1e-9)
    assert year.udi == pytest.approx(tuple(cli["udi"][k] for k in ("low", "mid", "up")), abs=1e-9)
    rows = np.genfromtxt(tmp_path / "sensors.csv", delimiter=",", names=True)
    assert np.allclose(year.da, rows["da"], atol=1e-3)
    assert np.array_equal(year.ase_hours, rows["ase_hours"].astype(np.uint32))


def test_da_from_the_hourly_matrix(year):
    assert year.occupied_hours == 3650
    assert year.hourly.shape == (160, 8760)
    occupied = (np.arange(8760) % 24 >= 8) & (np.arange(8760) % 24 < 18)
    da = 100.0 * (year.hourly[:, occupied] >= 300.0).sum(axis=1) / occupied.sum()
    assert np.allclose(year.da, da, atol=1e-9)
    assert year.ase_hours.dtype == np.uint32 and year.ase_hours.max() > 250
    # Front sensors (near the window) get more daylight than the back row.
    assert year.da[:8].mean() > year.da[-8:].mean() + 30


def test_progress_and_cancel(office, weather):
    seen = []
    office.annual(grid()[:16], weather, samples=32, progress=seen.append)
    assert seen and seen == sorted(seen) and seen[-1] == pytest.approx(1.0)
    with pytest.raises(solstice.CancelledError):
        office.annual(grid()[:16], weather, samples=32, progress=lambda f: f > 0.2)

    def broken(_fraction):
        raise KeyError("from the progress callback")

    with pytest.raises(KeyError):
        office.annual(grid()[:16], weather, samples=32, progress=broken)


def test_bad_weather_names_the_line(tmp_path):
    lines = EPW.read_text(errors="replace").splitlines()
    bad = tmp_path / "bad.epw"
    fields = lines[20].split(",")
    bad.write_text("\n".join(lines[:20] + [",".join(fields[:10])] + lines[21:30]) + "\n")
    with pytest.raises(solstice.SolsticeError) as e:
        solstice.Weather(bad)
    assert "bad.epw:21" in str(e.value)
    with pytest.raises(solstice.SolsticeIOError):
        solstice.Weather(tmp_path / "missing.epw")


def test_bad_arguments(office, weather):
    with pytest.raises(solstice.InvalidArgumentError):
        office.annual(grid()[:, :5], weather)
    with pytest.raises(solstice.InvalidArgumentError):
        office.annual(grid()[:4], weather, samples=0)
    w = solstice.Weather(EPW)
    w.close()
    with pytest.raises(solstice.ClosedError):
        office.annual(grid()[:4], w)


def test_engine(office, weather):
    """``engine`` reaches SolAnnualOptions (ABI 1.8): the CPU engine by name is the default's
    year exactly; unknown names and numbers are refused naming the field."""
    a = office.annual(grid()[:4], weather, samples=32, seed=5)
    b = office.annual(grid()[:4], weather, samples=32, seed=5, engine="cpu")
    assert a.sda == b.sda and list(a.da) == list(b.da)
    with pytest.raises(solstice.InvalidArgumentError, match="engine is 'cuda'"):
        office.annual(grid()[:4], weather, samples=32, engine="cuda")
    with pytest.raises(solstice.InvalidArgumentError, match="options->engine is 7"):
        office.annual(grid()[:4], weather, samples=32, engine=7)
