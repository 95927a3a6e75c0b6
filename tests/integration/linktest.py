"""What the LCM link's integration test (lcm_netns.py) and the controller benchmark
(controller_bench.py) share: the programs, a status monitor (`rcal status --json` in
the background), and the machine-stall probe that tells the machine's missed deadlines
from the controller's own.

Both run with LCM kept on the machine (tests/integration/local_lcm) and pin the
controller and the probe to one CPU: a stall of that CPU (the hypervisor descheduling
it, say) delays both loops, so every deadline the controller misses must coincide with
a stall the idle probe saw too; one that does not is the controller's own fault.
"""
import json
import os
import sys
import re
import signal
import subprocess
import tempfile
import threading
import time

REASONS = ["format", "version", "auth", "replay", "robot", "invalid", "reserved", "other"]
PROBE_THRESHOLD_US = 300.0


class Failure(Exception):
    pass


class Programs:
    def __init__(self, build):
        self.rcal = os.path.join(build, "bin", "rcal")
        self.controller = os.path.join(build, "bin", "rcal-controller")
        self.tool = os.path.join(build, "tests", "integration", "rcal-test-link")
        self.cpu = str((os.cpu_count() or 1) - 1)


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        raise Failure(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr.strip()}")
    return r.stdout


class Workdir:
    """A temporary directory with a key, another key, and calibration files."""

    def __init__(self):
        self.dir = tempfile.mkdtemp(prefix="rcal-link-")
        for name in ("key", "other.key"):
            with open(self.path(name), "w") as f:
                f.write("# test key\n" + os.urandom(32).hex() + "\n")
            os.chmod(self.path(name), 0o600)

    def path(self, name):
        return os.path.join(self.dir, name)

    def remove(self):
        subprocess.run(["rm", "-rf", self.dir])


class Monitor:
    """A long-running `rcal status --json`, its messages collected in a thread."""

    def __init__(self, programs, url):
        self.proc = subprocess.Popen([programs.rcal, "status", "--lcm-url", url, "--json", "--timeout", "20"],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.statuses = []
        self.lock = threading.Condition()
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self):
        for line in self.proc.stdout:
            s = json.loads(line)
            with self.lock:
                self.statuses.append(s)
                self.lock.notify_all()

    def wait_for(self, pred, timeout, what):
        """The first status received (since the start) that satisfies pred."""
        deadline = time.monotonic() + timeout
        with self.lock:
            seen = 0
            while True:
                for s in self.statuses[seen:]:
                    if pred(s):
                        return s
                seen = len(self.statuses)
                left = deadline - time.monotonic()
                if left <= 0:
                    last = self.statuses[-1] if self.statuses else None
                    raise Failure(f"{what}: not seen within {timeout} s; last status: {json.dumps(last)}")
                self.lock.wait(left)

    def latest(self):
        with self.lock:
            return self.statuses[-1] if self.statuses else None

    def next_after(self, utime, timeout=3.0):
        return self.wait_for(lambda s: s["utime"] > utime, timeout, "a fresh status")


def start_probe(programs, seconds):
    """The idle 10 kHz loop on the controller's CPU (rcal-test-link probe)."""
    return subprocess.Popen(["taskset", "-c", programs.cpu, programs.tool, "probe", "--rate", "10000", "--duration",
                             str(seconds), "--threshold", str(PROBE_THRESHOLD_US)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def start_controller(programs, robot, key, url, out_path, log_path, extra=()):
    """rcal-controller pinned to the probe's CPU; stdout (the summary) and stderr to files."""
    return subprocess.Popen(["taskset", "-c", programs.cpu, programs.controller, robot, "--key", key, "--lcm-url", url]
                            + list(extra), stdout=open(out_path, "w"), stderr=open(log_path, "w"))


def stop_probe(probe):
    """SIGTERM the probe; (its stalls as (utime_us, late_us), its summary line)."""
    probe.send_signal(signal.SIGTERM)
    out, _ = probe.communicate(timeout=10)
    stalls = [(int(u), float(l)) for u, l in re.findall(r"^stall (\d+) ([\d.]+)$", out, re.M)]
    lines = out.strip().splitlines()
    return stalls, (lines[-1] if lines else "probe: no output")


def missed_events(log):
    """The controller's 'missed N deadline(s)' lines: (n, utime_us, late_us)."""
    return [(int(n), int(u), float(l)) for n, u, l in
            re.findall(r"missed (\d+) deadline\(s\) before tick \d+ \(utime (\d+), ([\d.]+) us late\)", log)]


def stalls_near(stalls, utime):
    """The probe's stalls within 20 ms before (2 ms after) a controller miss at utime."""
    return [late for u, late in stalls if utime - 20000 <= u <= utime + 2000]


def unexplained_misses(events, stalls):
    return [e for e in events if not stalls_near(stalls, e[1])]


def kill_all(procs):
    for p in procs:
        if p.poll() is None:
            p.kill()
            p.wait()


def run_with_workdir(name, body, logs=("controller.log", "summary.txt")):
    """body(workdir, procs) in a fresh Workdir; every process appended to procs is
    killed and the workdir removed afterwards. 0 when body returned, 1 (with the
    controller's files on stderr) when it failed."""
    w = Workdir()
    procs = []
    try:
        body(w, procs)
        return 0
    except (Failure, subprocess.TimeoutExpired, OSError, AttributeError) as e:
        print(f"{name}: FAIL {e}", file=sys.stderr)
        for log in logs:
            try:
                print(f"--- {log}:\n" + open(w.path(log)).read(), file=sys.stderr)
            except OSError:
                pass
        return 1
    finally:
        kill_all(procs)
        w.remove()
