"""Helpers of the subprocess tests: start ``sedmag reproduce`` with a marker in its
environment, and find any process it left behind through /proc."""

import json
import os
import subprocess
import sys
import time

from contract import HANG_GUARD_S


def journal_ids(store):
    return [json.loads(line)["task_id"] for line in
            (store / "missions.jsonl").read_text().splitlines()]


def start(args, marker, **kw):
    env = {**os.environ, "SEDMAG_TEST_MARKER": marker}
    return subprocess.Popen([sys.executable, "-m", "sedmag", "reproduce", *args, "--quiet"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **kw)


def marked_processes(marker):
    """Pids of live processes whose environment holds ``marker``."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/environ", "rb") as fh:
                if marker.encode() in fh.read():
                    with open(f"/proc/{pid}/stat") as st:
                        if st.read().split()[2] != "Z":
                            found.append(int(pid))
        except OSError:
            continue
    return found


def wait_gone(marker, seconds):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if not marked_processes(marker):
            return True
        time.sleep(0.1)
    return not marked_processes(marker)


def wait_rows(store, count, seconds=HANG_GUARD_S):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        journal = store / "missions.jsonl"
        if journal.exists() and journal.read_text().count("\n") >= count:
            return
        time.sleep(0.05)
    raise AssertionError(f"fewer than {count} rows after {seconds} s")


