#!/usr/bin/env bash
# Simulate an ER-16K bearing with an outer-race defect for 2 s, write a bag, then analyse it.
set -e
cd "$(dirname "$0")/.."
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_LOG_DIR="$(pwd)/.roslog"
export NUMBA_CACHE_DIR="$(pwd)/.numba_cache"

mkdir -p bags
bag="bags/er16k_outer_$(date +%Y%m%d_%H%M%S)"
.venv/bin/reb simulate er16k --duration 2 --damage outer:width=0.0847,depth=0.13e-3 --out "$bag"
.venv/bin/reb analyze "$bag"
