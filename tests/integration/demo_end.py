#!/usr/bin/env python3
"""make test: the end of `make demo` (tools/demo) on the real UR10 data set. The demo's
UR10 step must run and print its before/after figures; a demo that skipped it (the
data set missing, say) fails here instead of passing unnoticed.

Runs `tools/demo --steps 3` (the UR10 step alone, a few seconds) into a scratch
directory, or checks the output of a whole demo (--log FILE, as `make demo` does),
and requires: the step's heading, the fit and the two evals on the repository's copy
(tests/data/ur10-leica) or $RCAL_UR10_DIR, the summary line "UR10 (real, laser
tracker): B mm -> A mm mean on the control set" with B and A equal to what `rcal eval
--json` gives for the nominal model and the demo's own calibration on ctl.csv, B
above 1 mm (a real robot's nominal error) and A <= 0.1 B (the chapter's claim for a
calibration). --self-test proves the checks reject a skipped step.

usage: demo_end.py --build BUILD_DIR [--log FILE] | --self-test
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SUMMARY = re.compile(r"^UR10 \(real, laser tracker\): (\d+\.\d{3}) mm -> (\d+\.\d{3}) mm mean on the control set$",
                     re.M)


class Failure(Exception):
    pass


def figures(text):
    """(before, after) of the demo output's UR10 summary line; Failure when the step did
    not run or printed no figures."""
    if "== 3/3 a real robot: UR10" not in text:
        raise Failure("the demo did not run its UR10 step (no '3/3' heading)")
    for what in (r"^\$ \S*rcal fit \S*robot\.yaml \S*cal\.csv -o ", r"^\$ \S*rcal eval \S*robot\.yaml nominal \S*ctl\.csv",
                 r"^\$ \S*rcal eval \S*robot\.yaml \S*ur10\.cal\.yaml \S*ctl\.csv", r"^position \(mm\) +600 "):
        if not re.search(what, text, re.M):
            raise Failure(f"the demo's UR10 step printed no line matching {what!r}")
    found = SUMMARY.findall(text)
    if len(found) != 1:
        raise Failure(f"the demo's summary has {len(found)} UR10 before/after lines, want 1")
    return float(found[0][0]), float(found[0][1])


def eval_mean(build, ur10, calib):
    r = subprocess.run([os.path.join(build, "bin", "rcal"), "eval", os.path.join(ur10, "robot.yaml"), calib,
                        os.path.join(ur10, "ctl.csv"), "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True)
    if r.returncode != 0:
        raise Failure(f"rcal eval {calib}: exit {r.returncode}: {r.stderr.strip()}")
    return json.loads(r.stdout)["position_mm"]["mean"]


def check(build, text, calib):
    before, after = figures(text)
    ur10 = os.environ.get("RCAL_UR10_DIR") or os.path.join(ROOT, "tests", "data", "ur10-leica")
    nominal, calibrated = eval_mean(build, ur10, "nominal"), eval_mean(build, ur10, calib)
    if abs(before - nominal) > 0.0005 or abs(after - calibrated) > 0.0005:
        raise Failure(f"the summary says {before:.3f} -> {after:.3f} mm, rcal eval gives {nominal:.4f} -> "
                      f"{calibrated:.4f} mm")
    if not before > 1.0:
        raise Failure(f"the nominal error on ctl.csv is {before:.3f} mm: not the real robot's")
    if not after <= 0.1 * before:
        raise Failure(f"calibrated {after:.3f} mm is above 0.1 x the nominal {before:.3f} mm")
    print(f"demo_end: ok   the demo's UR10 step ran: {before:.3f} mm -> {after:.3f} mm mean on ctl.csv "
          f"(rcal eval agrees; <= 0.1 x nominal)")


def self_test():
    skipped = ("== 3/3 a real robot: UR10 measured by a Leica laser tracker\n"
               "the data set is absent (looked in $RCAL_UR10_DIR); set RCAL_UR10_DIR\n"
               "== summary (in 20 s; files in build/demo)\nUR10: the data set is absent\n")
    for what, text in (("no UR10 step", "== 1/3 seed5\n== summary\n"), ("a skipped UR10 step", skipped)):
        try:
            figures(text)
        except Failure:
            continue
        print(f"demo_end: self-test FAIL: {what} was accepted", file=sys.stderr)
        return 1
    good = ("== 3/3 a real robot: UR10 measured by a Leica laser tracker\n"
            "$ build/bin/rcal fit tests/data/ur10-leica/robot.yaml tests/data/ur10-leica/cal.csv -o demo/ur10.cal.yaml\n"
            "$ build/bin/rcal eval tests/data/ur10-leica/robot.yaml nominal tests/data/ur10-leica/ctl.csv\n"
            "position (mm)         600     5.253     2.237    12.076     5.711\n"
            "$ build/bin/rcal eval tests/data/ur10-leica/robot.yaml demo/ur10.cal.yaml tests/data/ur10-leica/ctl.csv\n"
            "UR10 (real, laser tracker): 5.253 mm -> 0.435 mm mean on the control set\n")
    if figures(good) != (5.253, 0.435):
        print("demo_end: self-test FAIL: a complete UR10 step was not read", file=sys.stderr)
        return 1
    print("demo_end: rejects a demo whose UR10 step did not run or printed no figures, as it must")
    return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build")
    ap.add_argument("--log", help="the output of a whole `tools/demo` to check (its OUTDIR: --out)")
    ap.add_argument("--out", help="with --log: the demo's OUTDIR (default BUILD_DIR/demo)")
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    if a.self_test:
        return self_test()
    if not a.build:
        ap.error("--build is required")
    build = os.path.abspath(a.build)
    try:
        if a.log:
            with open(a.log) as f:
                text = f.read()
            check(build, text, os.path.join(a.out or os.path.join(build, "demo"), "ur10.cal.yaml"))
            return 0
        with tempfile.TemporaryDirectory(prefix="rcal-demo-") as out:
            r = subprocess.run([os.path.join(ROOT, "tools", "demo"), "--steps", "3", out], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
            if r.returncode != 0:
                raise Failure(f"tools/demo --steps 3 exited {r.returncode}:\n{r.stdout}")
            check(build, r.stdout, os.path.join(out, "ur10.cal.yaml"))
        return 0
    except Failure as e:
        print(f"demo_end: FAIL {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
