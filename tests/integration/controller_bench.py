#!/usr/bin/env python3
"""make bench: rcal-controller at 1 kHz for 10 s while it receives 100 calibrations a
second (two valid ones alternating, each with a newer sequence), with LCM kept on the
machine (controller_bench.sh, tests/integration/local_lcm). Prints missed deadlines, loop jitter p50 / p99
/ max, correction time, the receive path's time (decode + verify + install, measured
in the controller), accepted / rejected counts, and the machine's own stalls on the
controller's CPU (linktest.py's probe) that explain any missed deadline. Never fails on
time; fails only when something does not work (a calibration not taken, a crash).

usage: controller_bench.py --build BUILD_DIR [--url LCM_URL] [--seconds 10] [--rate 100]
"""
import argparse
import os
import re
import signal
import sys
import time

from linktest import (Failure, Monitor, Programs, missed_events, run, run_with_workdir, start_controller,
                      start_probe, stop_probe, unexplained_misses)

ROBOT = "tests/data/robots/puma560.yaml"


def bench(p, url, w, procs, seconds, rate):
    for name, seed in (("a.yaml", 11), ("b.yaml", 12)):
        run([p.tool, "make-calibration", ROBOT, "-o", w.path(name), "--seed", str(seed)])
    probe = start_probe(p, seconds + 30)
    procs.append(probe)
    ctrl = start_controller(p, ROBOT, w.path("key"), url, w.path("summary.txt"), w.path("controller.log"),
                            ["--rate", "1000", "--quiet"])
    procs.append(ctrl)
    mon = Monitor(p, url)
    procs.append(mon.proc)
    start = mon.wait_for(lambda s: s["ticks"] > 300, 10.0, "the controller's status")
    first_sequence = time.time_ns() // 1000
    flood = run([p.tool, "flood", "--lcm-url", url, "--channel", "RCAL_CALIBRATION", "--key", w.path("key"),
                 "--rate", str(rate), "--duration", str(seconds), "--sequence", str(first_sequence),
                 w.path("a.yaml"), w.path("b.yaml")])
    sent = int(re.search(r"sent (\d+)", flood).group(1))
    end = mon.wait_for(lambda s: s["accepted"] + s["rejected_total"] >= sent, 5.0, "every calibration counted")
    ctrl.send_signal(signal.SIGTERM)
    if ctrl.wait(10) != 0:
        raise Failure("rcal-controller did not stop cleanly")
    stalls, probe_line = stop_probe(probe)
    summary = open(w.path("summary.txt")).read()
    log = open(w.path("controller.log")).read()
    during = [s for s in mon.statuses if start["utime"] < s["utime"] <= end["utime"]]
    worst_p99 = max(s["jitter_p99_us"] for s in during)
    window = (end["utime"] - start["utime"]) * 1e-6
    grid = (end["ticks"] + end["missed_deadlines"]) - (start["ticks"] + start["missed_deadlines"])
    events = missed_events(log)
    unexplained = unexplained_misses(events, stalls)

    print(f"controller: 1 kHz for {window:.1f} s on CPU {p.cpu} (SCHED_FIFO, pinned with the stall probe), "
          f"{sent} calibrations at {rate} Hz ({end['accepted']} accepted, {end['rejected_total']} rejected)")
    for line in summary.splitlines():
        print("controller: " + line.strip())
    print(f"controller: during the flood: {grid} ticks + missed deadlines in {window:.2f} s, "
          f"{end['missed_deadlines'] - start['missed_deadlines']} missed, worst 100 ms p99 jitter {worst_p99:.1f} us")
    print(f"controller: machine stalls on CPU {p.cpu}: {probe_line}")
    jitter = re.search(r"loop jitter +p50 ([\d.]+) us, p99 ([\d.]+) us, max ([\d.]+) us", summary)
    receive = re.search(r"decode \+ verify \+ install: mean ([\d.]+) us CPU; wall time mean ([\d.]+) us, "
                        r"max ([\d.]+) us", summary)
    missed = int(re.search(r"missed deadlines (\d+)", summary).group(1))
    if jitter is None or receive is None:
        raise Failure("the controller's summary lacks the jitter or receive figures:\n" + summary)
    explained = sum(e[0] for e in events) - sum(e[0] for e in unexplained)
    print(f"controller: FIGURE missed deadlines {missed} (target 0; {explained} of them during a stall of "
          f"CPU {p.cpu} that the idle probe saw too)")
    print(f"controller: FIGURE loop jitter p99 {jitter.group(2)} us over the run (max {jitter.group(3)} us)")
    print(f"controller: FIGURE decode + verify + install mean {receive.group(1)} us CPU per calibration "
          f"(target <= 20 us); wall time mean {receive.group(2)} us, max {receive.group(3)} us, the link thread "
          f"preempted by the loop and the probe")
    if end["accepted"] != sent:
        raise Failure(f"only {end['accepted']} of {sent} valid calibrations were accepted")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--url", default=os.environ.get("RCAL_TEST_LCM_URL"))
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=100.0)
    a = ap.parse_args()
    if not a.url:
        print("controller_bench: no LCM URL: run it through tests/integration/controller_bench.sh", file=sys.stderr)
        return 1
    return run_with_workdir("controller_bench",
                            lambda w, procs: bench(Programs(a.build), a.url, w, procs, a.seconds, a.rate))


if __name__ == "__main__":
    sys.exit(main())
