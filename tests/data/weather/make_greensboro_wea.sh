#!/bin/sh
# Regenerate greensboro.wea with RADIANCE's own epw2wea (the binary pyradiance
# ships), from the sample EPW; tests/weather.rs compares the two files.
# Run from the repository root.
set -e
.venv/lib/python3.11/site-packages/pyradiance/bin/epw2wea \
    samples/office/weather/USA_NC_Greensboro.723170_TMY3.epw \
    tests/data/weather/greensboro.wea
