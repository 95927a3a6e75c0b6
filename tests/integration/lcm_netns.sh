#!/bin/sh
# make test: the LCM link end to end (tests/integration/lcm_netns.py: rcal-controller,
# rcal publish, rcal status, bad messages) with LCM kept on this machine
# (tests/integration/local_lcm: a private network namespace, as root or through a user
# namespace, else tcpq over 127.0.0.1; it prints which).
# usage: tests/integration/lcm_netns.sh [BUILD_DIR]
exec "$(dirname "$0")/local_lcm" lcm_netns /usr/bin/python3 "$(dirname "$0")/lcm_netns.py" --build "${1:-build}"
