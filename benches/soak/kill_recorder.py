#!/usr/bin/env python3
"""kill -9 a recorder process of a distributed run at random points; `rosa recover` its
file; compare with a second recorder of the same run that was not killed.

Each trial runs the nodes as processes on loopback (recorder under test, reference
recorder, optimizer, horizon manager, replay paced at --rate), kills the recorder under test
with SIGKILL at a random second, lets the run finish, recovers the killed file and counts the
messages the reference received before the kill that the recovered file lacks. The loss
window is the time from the oldest such message to the kill: at most the flush interval
(`run.flush_ms`, 1 s) plus what was in flight.

    python3 benches/soak/kill_recorder.py --rosa target/release/rosa --trials 6 --seed 1
"""

import argparse
import json
import os
import random
import signal
import socket
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def messages(rosa, path):
    out = subprocess.run([rosa, "export", path, "--format", "jsonl"], capture_output=True, check=True)
    rows = []
    for line in out.stdout.splitlines():
        m = json.loads(line)
        ident = (m["topic"], m["publish_time_ns"], json.dumps(m["message"], sort_keys=True))
        rows.append((m["log_time_ns"], ident))
    return rows


def wait_for(path, needle, timeout):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if os.path.exists(path) and needle in open(path, errors="replace").read():
            return True
        time.sleep(0.05)
    return False


def trial(rosa, out, k, kill_after, rate, until):
    d = os.path.join(out, f"trial{k}")
    os.makedirs(d, exist_ok=True)
    hub = f"tcp/127.0.0.1:{free_port()}"
    own = ["--listen", "tcp/127.0.0.1:0"]
    log = lambda name: open(os.path.join(d, name + ".log"), "w")
    victim_file, ref_file = os.path.join(d, "victim.mcap"), os.path.join(d, "reference.mcap")
    victim = subprocess.Popen([rosa, "node", "recorder", "--listen", hub, "--out", victim_file],
                              stdout=subprocess.DEVNULL, stderr=log("victim"), cwd=ROOT)
    if not wait_for(os.path.join(d, "victim.log"), "recording ", 60):
        sys.exit("the recorder under test did not start")
    ref = subprocess.Popen([rosa, "node", "recorder", "--connect", hub, *own, "--out", ref_file,
                            "--stop-after-last"], stdout=subprocess.DEVNULL, stderr=log("reference"), cwd=ROOT)
    if not wait_for(os.path.join(d, "reference.log"), "recording ", 60):
        sys.exit("the reference recorder did not start")
    others = [
        subprocess.Popen([rosa, "node", "optimizer", "--connect", hub, *own],
                         stdout=subprocess.DEVNULL, stderr=log("optimizer"), cwd=ROOT),
        subprocess.Popen([rosa, "node", "horizon", "--connect", hub, *own],
                         stdout=subprocess.DEVNULL, stderr=log("horizon"), cwd=ROOT),
    ]
    replay = subprocess.Popen([rosa, "node", "replay", "--connect", hub, *own, "--rate", str(rate),
                               "--until", str(until)], stdout=subprocess.DEVNULL, stderr=log("replay"), cwd=ROOT)
    time.sleep(kill_after)
    victim.send_signal(signal.SIGKILL)
    killed_ns = time.time_ns()
    victim.wait()
    for p in [replay, ref, *others]:
        try:
            p.wait(timeout=600)
        except subprocess.TimeoutExpired:
            p.kill()
    recovered = os.path.join(d, "recovered.mcap")
    rec = subprocess.run([rosa, "recover", victim_file, recovered], capture_output=True, text=True)
    got = {ident for _, ident in messages(rosa, recovered)} if os.path.exists(recovered) else set()
    before = [(t, ident) for t, ident in messages(rosa, ref_file) if t <= killed_ns]
    lost = [(t, ident) for t, ident in before if ident not in got]
    window_ms = (killed_ns - min(t for t, _ in lost)) / 1e6 if lost else 0.0
    return {
        "trial": k,
        "kill_after_s": round(kill_after, 2),
        "recover_exit": rec.returncode,
        "before_kill": len(before),
        "recovered": len(got),
        "lost": len(lost),
        "loss_window_ms": round(window_ms, 1),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rosa", default=os.path.join(ROOT, "target/release/rosa"))
    p.add_argument("--trials", type=int, default=6)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--rate", type=float, default=300.0)
    p.add_argument("--until", type=float, default=14400.0, help="bus seconds of the day to replay")
    p.add_argument("--out", default=os.path.join(ROOT, "target/kill-recorder"))
    a = p.parse_args()
    rng = random.Random(a.seed)
    rows = []
    for k in range(a.trials):
        r = trial(a.rosa, a.out, k, rng.uniform(3.0, 0.8 * a.until / a.rate), a.rate, a.until)
        print(json.dumps(r), flush=True)
        rows.append(r)
    worst = max(rows, key=lambda r: r["loss_window_ms"])
    print(json.dumps({"trials": len(rows), "worst_loss_window_ms": worst["loss_window_ms"],
                      "worst_lost_messages": max(r["lost"] for r in rows)}))


if __name__ == "__main__":
    main()
