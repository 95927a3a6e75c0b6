#!/bin/sh
# make test: the LCM link end to end (tests/integration/lcm_netns.py: rcal-controller,
# rcal publish, rcal status, bad messages) in a private network namespace of its own.
# usage: tests/integration/lcm_netns.sh [BUILD_DIR]
exec "$(dirname "$0")/in_netns" lcm_netns /usr/bin/python3 "$(dirname "$0")/lcm_netns.py" --build "${1:-build}"
