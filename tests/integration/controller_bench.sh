#!/bin/sh
# make bench: rcal-controller at 1 kHz for 10 s under 100 calibrations/s
# (tests/integration/controller_bench.py) in a private network namespace of its own.
# usage: tests/integration/controller_bench.sh [BUILD_DIR]
exec "$(dirname "$0")/in_netns" controller_bench /usr/bin/python3 "$(dirname "$0")/controller_bench.py" --build "${1:-build}"
