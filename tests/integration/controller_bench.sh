#!/bin/sh
# make bench: rcal-controller at 1 kHz for 10 s under 100 calibrations/s
# (tests/integration/controller_bench.py) with LCM kept on this machine
# (tests/integration/local_lcm: a private network namespace, as root or through a user
# namespace, else tcpq over 127.0.0.1; it prints which).
# usage: tests/integration/controller_bench.sh [BUILD_DIR]
exec "$(dirname "$0")/local_lcm" controller_bench /usr/bin/python3 "$(dirname "$0")/controller_bench.py" --build "${1:-build}"
