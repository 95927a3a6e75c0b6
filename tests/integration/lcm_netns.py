#!/usr/bin/env python3
"""The LCM link end to end, with real processes and real LCM, run by
tests/integration/lcm_netns.sh through tests/integration/local_lcm, which keeps every
packet on the machine: UDP multicast inside a private network namespace made for it
(only lo, a multicast route on lo, ttl=0; as root, or through a user namespace), or,
where no namespace can be made, LCM's tcpq provider over 127.0.0.1. The test is the
same on each; the first line of its output names the transport.

rcal-controller (1 kHz, --max-correction-rate 0.3 rad/s, a simulated true robot) runs; `rcal publish` sends a
calibration; `rcal status --json` reads the controller's own status. Checks:
  1. the calibration is active within 100 ms of the publish (active_since_utime -
     sequence, the publish time in us) with no missed deadline, and the simulated
     tool-tip error drops from millimetres to nothing; the new correction blends in
     at the given rate limit (0.3 mrad per tick);
  2. forged (wrong key), truncated, bit-flipped, replayed (the same message, an older
     sequence) and wrong-robot messages are each rejected and counted under their own
     reason, one at a time, while the active calibration stays and the loop keeps its
     rate (ticks + missed deadlines = elapsed time * rate);
  3. a newer valid calibration still goes in afterwards;
  4. SIGTERM: exit 0 and a summary that agrees with the status.
Missed deadlines must be zero unless the machine itself stalled (linktest.py: a probe
loop on the same CPU sees every such stall); a miss without a stall of the CPU is the
controller's fault and fails the test. That check needs SCHED_FIFO (root, or an
RLIMIT_RTPRIO); where the controller reports it refused, the count is printed instead.

usage: lcm_netns.py --build BUILD_DIR [--url LCM_URL]   (default: $RCAL_TEST_LCM_URL)
"""
import argparse
import os
import re
import signal
import sys
import time

from linktest import (REASONS, Failure, Monitor, Programs, missed_events, run, run_with_workdir, start_controller,
                      start_probe, stalls_near, stop_probe, unexplained_misses)

RATE = 1000.0
MAX_RATE = 0.3  # --max-correction-rate [rad/s]; the firmware's default is 0.5
ROBOT = "tests/data/robots/puma560.yaml"
OTHER_ROBOT = "tests/data/robots/ur5.yaml"


def check(cond, what):
    if not cond:
        raise Failure(what)
    print(f"lcm_netns: ok   {what}")


def info(what):
    print(f"lcm_netns: info {what}")


def test(p, url, w, procs):
    run([p.tool, "make-calibration", ROBOT, "-o", w.path("truth.yaml"), "--seed", "7"])
    run([p.tool, "make-calibration", OTHER_ROBOT, "-o", w.path("ur5.yaml"), "--seed", "8"])
    probe = start_probe(p, 60)
    procs.append(probe)
    ctrl = start_controller(p, ROBOT, w.path("key"), url, w.path("summary.txt"), w.path("controller.log"),
                            ["--rate", str(int(RATE)), "--max-correction-rate", str(MAX_RATE), "--truth",
                             w.path("truth.yaml")])
    procs.append(ctrl)
    mon = Monitor(p, url)
    procs.append(mon.proc)
    info(f"rcal-controller (pid {ctrl.pid}) and the stall probe pinned to CPU {p.cpu}")

    first = mon.wait_for(lambda s: s["ticks"] > 200, 10.0, "the controller's status")
    check(first["active_sequence"] == 0 and first["accepted"] == 0 and first["rejected_total"] == 0,
          "the controller starts on the nominal chain, nothing received")
    before = mon.next_after(first["utime"])
    err_before = before["tool_error_mm"]["mean"]
    check(err_before > 0.5, f"the simulated true robot is off by {err_before:.3f} mm without a calibration")

    # 1. a valid calibration, published as a user would
    out = run([p.rcal, "publish", w.path("truth.yaml"), "--key", w.path("key"), "--lcm-url", url])
    seq = int(re.search(r"as sequence (\d+)", out).group(1))
    active = mon.wait_for(lambda s: s["active_sequence"] == seq, 3.0, "the published calibration active")
    latency_ms = (active["active_since_utime"] - seq) / 1000.0
    check(0 <= latency_ms <= 100.0, f"the calibration is active {latency_ms:.1f} ms after the publish (<= 100)")
    check(active["accepted"] == 1 and active["last_error"] == 0, "accepted once, nothing rejected")
    limit = active["correction_change_limit"]
    check(abs(limit - MAX_RATE / RATE) < 1e-12 and 0.5 * limit < active["correction_change_max"] <= limit * (1 + 1e-9),
          f"the new correction blends in at the rate limit: largest per-tick change "
          f"{active['correction_change_max'] * 1e3:.3f} mrad (limit {limit * 1e3:.3f} mrad)")
    after = mon.wait_for(lambda s: s["utime"] > active["active_since_utime"] + 200000, 3.0, "a later status")
    err_after = after["tool_error_mm"]["max"]
    check(err_after < 1e-3 * err_before,
          f"the tool error drops from {err_before:.3f} mm to {err_after:.2e} mm when it takes over")

    # what a person reads: one line per status
    line = run([p.rcal, "status", "--lcm-url", url, "--count", "1"]).strip()
    print("    " + line)
    check(f"seq {seq} accepted 1 rejected 0" in line and "ms after the publish)" in line and "tool error" in line
          and "missed" in line and "jitter p99" in line, "rcal status prints the active calibration and the take-over")

    # 2. bad messages, one at a time, each under its own reason
    def encode(name, cal, key, sequence, extra=()):
        run([p.tool, "encode", cal, "--key", key, "--sequence", str(sequence), "-o", w.path(name)] + list(extra))
        with open(w.path(name), "rb") as f:
            return f.read()

    truth, key = w.path("truth.yaml"), w.path("key")
    valid = encode("next.bin", truth, key, seq + 1000)
    flipped = bytearray(valid)
    flipped[700] ^= 0x10
    auth, fmt, replay, robot = ("message authentication failed", "bad message format",
                                "not newer than the active calibration (replay)", "made for another robot")
    bad = [
        ("forged (wrong key)", encode("forged.bin", truth, w.path("other.key"), seq + 1001), "auth", auth),
        ("truncated by one byte", valid[:-1], "format", fmt),
        ("truncated to 100 bytes", valid[:100], "format", fmt),
        ("bit-flipped", bytes(flipped), "auth", auth),
        ("replayed (the published message again)", encode("replay.bin", truth, key, seq), "replay", replay),
        ("replayed (an older sequence)", encode("old.bin", truth, key, seq - 1), "replay", replay),
        ("for another robot (ur5, correctly signed)", encode("ur5.bin", w.path("ur5.yaml"), key, seq + 1002),
         "robot", robot),
        ("claiming another model hash (correctly signed)",
         encode("hash.bin", truth, key, seq + 1003, ["--model-hash", "0x0123456789abcdef"]), "robot", robot),
    ]
    expected = {r: 0 for r in REASONS}
    last = mon.latest()
    for what, data, reason, text in bad:
        with open(w.path("bad.bin"), "wb") as f:
            f.write(data)
        run([p.tool, "send", "--lcm-url", url, "--channel", "RCAL_CALIBRATION", w.path("bad.bin")])
        expected[reason] += 1
        last = mon.wait_for(lambda s, e=dict(expected): s["rejected"] == e, 3.0, f"{what} counted as {reason}")
        check(last["active_sequence"] == seq and last["accepted"] == 1 and last["last_error_text"] == text,
              f"{what}: rejected as {reason} ({text}); sequence {seq} stays active")
    check(last["tool_error_mm"]["max"] < 1e-3 * err_before, "the old calibration still corrects the robot")

    # 3. a newer valid one still goes in
    run([p.tool, "send", "--lcm-url", url, "--channel", "RCAL_CALIBRATION", w.path("next.bin")])
    newer = mon.wait_for(lambda s: s["active_sequence"] == seq + 1000, 3.0, "the newer calibration")
    check(newer["accepted"] == 2 and newer["rejected"] == expected, "a newer valid calibration is accepted")

    # the rate: ticks + missed deadlines = elapsed * rate, over the whole run
    end = mon.next_after(newer["utime"])
    elapsed = (end["utime"] - first["utime"]) * 1e-6
    grid = (end["ticks"] + end["missed_deadlines"]) - (first["ticks"] + first["missed_deadlines"])
    check(abs(grid - elapsed * RATE) <= 0.01 * elapsed * RATE + 30,
          f"the loop kept its rate: {grid} ticks + missed deadlines in {elapsed:.2f} s at {RATE:.0f} Hz")
    info(f"{end['ticks']} ticks, {end['missed_deadlines']} missed deadlines, jitter p99 of the last interval "
         f"{end['jitter_p99_us']:.1f} us, max {end['jitter_max_us']:.1f} us, correction mean "
         f"{end['correction_mean_us']:.2f} us, max {end['correction_max_us']:.2f} us")

    # 4. SIGTERM and the summary
    ctrl.send_signal(signal.SIGTERM)
    check(ctrl.wait(10) == 0, "rcal-controller exits 0 on SIGTERM")
    summary = open(w.path("summary.txt")).read()
    log = open(w.path("controller.log")).read()
    print("\n".join("    " + line for line in summary.splitlines()))
    m = re.search(r"received (\d+): accepted (\d+), rejected (\d+) \(format (\d+), version (\d+), auth (\d+), "
                  r"replay (\d+), robot (\d+), invalid (\d+), other (\d+)\)", summary)
    check(m is not None and [int(x) for x in m.groups()] ==
          [len(bad) + 2, 2, len(bad), expected["format"], 0, expected["auth"], expected["replay"], expected["robot"],
           0, 0], "the summary counts every message by reason")
    check(f"active sequence   {seq + 1000}" in summary, "the summary names the active sequence")
    ticks = re.search(r"ticks +(\d+), missed deadlines (\d+)", summary)
    check(ticks is not None and int(ticks.group(1)) >= end["ticks"], "the summary counts the ticks")
    check(not re.search(r"error", log), "no error on the controller's stderr")
    worst = max(s["correction_change_max"] for s in mon.statuses)
    check(worst <= limit * (1 + 1e-9), f"no status reports a per-tick change above the limit (largest "
                                       f"{worst * 1e3:.3f} mrad)")
    check("correction change largest" in summary, "the summary reports the largest per-tick change")

    # missed deadlines: none, or each one a stall of the CPU the probe saw as well. That
    # needs a real-time loop: without SCHED_FIFO (an ordinary user without an RLIMIT_RTPRIO,
    # a user namespace) the scheduler may delay the loop at will, so the count is
    # reported, not judged; everything above was checked the same.
    missed = int(ticks.group(2))
    stalls, probe_line = stop_probe(probe)
    info(probe_line)
    events = missed_events(log)
    if "SCHED_FIFO refused" in summary:
        info(f"no real-time scheduling here (SCHED_FIFO refused): {missed} missed deadlines under normal scheduling "
             f"are not judged; the deadline check runs where SCHED_FIFO is permitted (root, or RLIMIT_RTPRIO)")
    elif missed == 0:
        check(True, "zero missed deadlines")
    else:
        for n, u, _ in events:
            info(f"the controller missed {n} deadline(s) at utime {u}; the probe's stalls within 20 ms [us]: "
                 f"{[round(late) for late in stalls_near(stalls, u)]}")
        unexplained = unexplained_misses(events, stalls)
        check(sum(e[0] for e in events) == missed and not unexplained,
              f"each of the {missed} missed deadlines coincides with a stall of the CPU that the idle probe saw "
              f"too (the machine, not the controller); unexplained: {unexplained}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--url", default=os.environ.get("RCAL_TEST_LCM_URL"))
    a = ap.parse_args()
    if not a.url:
        print("lcm_netns: FAIL no LCM URL: run it through tests/integration/lcm_netns.sh",
              file=sys.stderr)
        return 1
    started = time.monotonic()

    def body(w, procs):
        test(Programs(a.build), a.url, w, procs)
        print(f"lcm_netns: all checks passed in {time.monotonic() - started:.1f} s")

    return run_with_workdir("lcm_netns", body)


if __name__ == "__main__":
    sys.exit(main())
