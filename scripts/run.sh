#!/usr/bin/env bash
# Simulate the bundled ER16K bearing with an outer-race spall (the paper's section 4.1 case:
# psi = 0.0847 rad, h = 0.13 mm) for 3 simulated s, record a bag under bags/, then analyse it.
set -e
cd "$(dirname "$0")/.."
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_LOG_DIR="$(pwd)/.roslog"
export NUMBA_CACHE_DIR="$(pwd)/.numba_cache"

mkdir -p bags
bag="bags/er16k_outer_$(date +%Y%m%d_%H%M%S)"
.venv/bin/reb simulate er16k --duration 3 --damage outer:width=0.0847,depth=0.13e-3 --out "$bag"
.venv/bin/reb analyze "$bag"
