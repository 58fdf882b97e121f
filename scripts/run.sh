#!/usr/bin/env bash
# make run: the ROS 2 bearing node on the bundled ER16K with an outer-race spall (the paper's
# section 4.1 case: psi = 0.0847 rad, h = 0.13 mm) at 200 rpm and 1600 N, recording a bag
# under bags/ and printing a live status line. Ctrl-C stops it cleanly; then it prints where
# the bag is and how to analyse it.
#
# REB_RUN_DURATION=S (seconds of simulated time, for CI): the node stops by itself after S s
# and the bag is analysed right away. Unset (the default): run until Ctrl-C.
set -e
cd "$(dirname "$0")/.."
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_LOG_DIR="$(pwd)/.roslog"
export NUMBA_CACHE_DIR="$(pwd)/.numba_cache"

mkdir -p bags
bag="bags/er16k_outer_$(date +%Y%m%d_%H%M%S)"
args=(node --bearing er16k --damage outer:width=0.0847,depth=0.13e-3
      --speed-rpm 200 --radial-load 1600 --record "$bag" --status)
if [ -n "${REB_RUN_DURATION:-}" ]; then
  args+=(--duration "$REB_RUN_DURATION")
else
  echo "Starting the bearing node (ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-0}); Ctrl-C stops it." >&2
fi

# Ctrl-C goes to the node, which closes the bag and exits 0; this script then goes on.
trap ':' INT
status=0
.venv/bin/reb "${args[@]}" || status=$?
trap - INT

if [ ! -f "$bag/metadata.yaml" ]; then
  echo "run: no bag was written (the node exited with status $status)." >&2
  exit $(( status == 0 ? 1 : status ))
fi
echo
echo "Bag: $bag"
echo "Analyse it with: .venv/bin/reb analyze $bag"
if [ -n "${REB_RUN_DURATION:-}" ]; then
  .venv/bin/reb analyze "$bag"
fi
exit $status
