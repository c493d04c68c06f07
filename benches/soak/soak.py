#!/usr/bin/env python3
"""Soak benchmark: `rosa run` on a live-paced JSON-lines feed over TCP that disconnects,
sends garbage and over-long lines now and then, for a given wall time.

The feed is the synthetic scene of tests/data/iad-scene.jsonl played as many overlapping
passes (a new pass every --pass-every bus seconds, each with its own ICAO addresses and
callsigns), paced at --rate bus seconds per wall second. rosa runs with the same --rate and
records everything. Reported, from the recording itself and from /proc:

- lines sent, lines rosa read, raw lines recorded (feed/raw), lost = sent - recorded;
- garbage and long lines injected vs. rejected lines rosa reported;
- disconnects made vs. reconnections rosa counted;
- resident memory of the rosa process, sampled every second (peak; first vs. last quarter);
- decisions, and the advice check (../shared/tools/advice_check.py style): every slot
  planned after its recommendation, at least the minimum lead ahead.

    python3 benches/soak/soak.py --rosa target/release/rosa --minutes 12 --rate 4 --seed 1
"""

import argparse
import json
import os
import random
import socket
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def scene(path):
    with open(path) as f:
        rows = [json.loads(line) for line in f if line.strip()]
    t0 = rows[0]["time"]
    return [(r["time"] - t0, r) for r in rows]


def feed_lines(rows, passes, pass_every, t_start):
    """The passes merged in time order: (bus time s, line)."""
    out = []
    for k in range(passes):
        shift = k * pass_every
        for dt, r in rows:
            r = dict(r)
            r["time"] = round(t_start + shift + dt, 3)
            r["icao24"] = "%06x" % ((int(r["icao24"], 16) + 0x100 * k) & 0xFFFFFF)
            if r.get("callsign"):
                r["callsign"] = (r["callsign"][:4] + "%03d" % k)[:8]
            out.append((r["time"], json.dumps(r, separators=(",", ":"))))
    out.sort(key=lambda x: x[0])
    return out


class Feeder(threading.Thread):
    """Serves the lines paced by their times; disrupts the link now and then."""

    def __init__(self, lines, rate, wall_s, rng, disconnect_every_s, garbage_every, long_every):
        super().__init__(daemon=True)
        self.lines, self.rate, self.wall_s, self.rng = lines, rate, wall_s, rng
        self.disconnect_every_s = disconnect_every_s
        self.garbage_every, self.long_every = garbage_every, long_every
        self.server = socket.socket()
        self.server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.server.bind(("127.0.0.1", 0))
        self.server.listen(1)
        self.port = self.server.getsockname()[1]
        self.sent = self.good = self.garbage = self.long = self.disconnects = 0
        self.done = threading.Event()

    def run(self):
        conn, _ = self.server.accept()
        start = time.monotonic()
        t0 = self.lines[0][0]
        next_cut = start + self.rng.uniform(0.5, 1.5) * self.disconnect_every_s
        for i, (t, line) in enumerate(self.lines):
            due = start + (t - t0) / self.rate
            now = time.monotonic()
            if due - start > self.wall_s:
                break
            if due > now:
                time.sleep(due - now)
            if time.monotonic() >= next_cut:
                conn.close()
                self.disconnects += 1
                conn, _ = self.server.accept()
                next_cut = time.monotonic() + self.rng.uniform(0.5, 1.5) * self.disconnect_every_s
            extra = []
            if self.rng.random() < 1.0 / self.garbage_every:
                junk = bytes(self.rng.randrange(32, 127) for _ in range(self.rng.randrange(1, 200)))
                extra.append(junk)
                self.garbage += 1
            if self.rng.random() < 1.0 / self.long_every:
                extra.append(b"{" + b"x" * (2 * 1024 * 1024) + b"}")
                self.long += 1
            payload = b"".join(e + b"\n" for e in extra) + line.encode() + b"\n"
            conn.sendall(payload)
            self.sent += 1 + len(extra)
            self.good += 1
        conn.close()
        self.server.close()
        self.done.set()


def rss_kib(pid, field="VmRSS"):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rosa", default=os.path.join(ROOT, "target/release/rosa"))
    p.add_argument("--minutes", type=float, default=12.0)
    p.add_argument("--rate", type=float, default=4.0)
    p.add_argument("--pass-every", type=float, default=150.0, help="bus seconds between passes")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--disconnect-every", type=float, default=60.0, help="wall seconds, on average")
    p.add_argument("--garbage-every", type=int, default=400, help="lines, on average")
    p.add_argument("--long-every", type=int, default=3000, help="lines, on average")
    p.add_argument("--out", default=os.path.join(ROOT, "target/soak"))
    a = p.parse_args()
    rng = random.Random(a.seed)
    os.makedirs(a.out, exist_ok=True)
    rows = scene(os.path.join(ROOT, "tests/data/iad-scene.jsonl"))
    wall_s = a.minutes * 60
    passes = int(wall_s * a.rate / a.pass_every) + 1
    lines = feed_lines(rows, passes, a.pass_every, 1_797_267_000.0)
    feeder = Feeder(lines, a.rate, wall_s, rng, a.disconnect_every, a.garbage_every, a.long_every)
    feeder.start()
    record = os.path.join(a.out, "soak.mcap")
    cmd = [a.rosa, "run", "--jsonl", f"tcp://127.0.0.1:{feeder.port}", "--rate", str(a.rate),
           "--give-up-after", "3", "--record", record, "--json"]
    print("$", " ".join(cmd), file=sys.stderr)
    started = time.monotonic()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=open(os.path.join(a.out, "rosa.log"), "w"))
    samples = []
    while proc.poll() is None:
        r = rss_kib(proc.pid)
        if r is not None:
            samples.append((time.monotonic() - started, r))
        time.sleep(1.0)
    out = proc.stdout.read()
    wall = time.monotonic() - started
    if proc.returncode != 0:
        sys.exit(f"rosa run exited {proc.returncode}; see {a.out}/rosa.log")
    summary = json.loads(out)
    # What the recording holds.
    export = subprocess.run([a.rosa, "export", record, "--format", "jsonl"], capture_output=True, check=True)
    raw_lines = 0
    messages = 0
    recommended = []
    for line in export.stdout.splitlines():
        m = json.loads(line)
        messages += 1
        if m["topic"].endswith("/feed/raw"):
            raw_lines += len(m["message"]["lines"])
        elif m["topic"].endswith("/schedule/recommended"):
            recommended.append(m["message"])
    check = subprocess.run([sys.executable, os.path.join(ROOT, "..", "shared", "tools", "advice_check.py")],
                           input=export.stdout, capture_output=True)
    rss = [r for _, r in samples]
    q = max(1, len(rss) // 4)
    ad = summary["adapter"]
    report = {
        "command": " ".join(cmd),
        "wall_s": round(wall, 1),
        "rate": a.rate,
        "bus_s": (summary["bus_end_ms"] - summary["bus_start_ms"]) / 1000,
        "lines_sent": feeder.sent,
        "good_lines_sent": feeder.good,
        "garbage_lines_sent": feeder.garbage,
        "long_lines_sent": feeder.long,
        "disconnects_made": feeder.disconnects,
        "lines_read": ad["source"]["lines"],
        "raw_lines_recorded": raw_lines,
        "lost_lines": feeder.sent - raw_lines,
        "malformed_lines": ad["malformed_lines"],
        "reconnections": ad["source"]["connections"] - 1,
        "observations": ad["tracker"]["observations"],
        "flights": summary["horizon"]["flights"],
        "windows": summary["windows"],
        "decisions": summary["schedules_published"],
        "deadlines_missed": summary["deadlines_missed"],
        "recorded_messages": summary["recorded_messages"],
        "messages_in_recording": messages,
        "planned_before_decision": summary["advice"]["planned_before_decision"],
        "below_min_lead": summary["advice"]["below_min_lead"],
        "frozen_changes": summary["advice"]["frozen_changes"],
        "rss_peak_mib": round(max(rss) / 1024, 1) if rss else None,
        "rss_first_quarter_mean_mib": round(sum(rss[:q]) / q / 1024, 1) if rss else None,
        "rss_last_quarter_mean_mib": round(sum(rss[-q:]) / q / 1024, 1) if rss else None,
        "advice_check": check.stdout.decode().strip().splitlines()[-3:],
    }
    with open(os.path.join(a.out, "rss.csv"), "w") as f:
        f.write("wall_s,rss_kib\n")
        for t, r in samples:
            f.write(f"{t:.1f},{r}\n")
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
