"""Kernel launcher for nbval: ask the fork server (../../server.py) for a kernel, then
stand for it towards jupyter_client: forward interrupts and exit with its exit code.

Without a server (none configured, or it died, e.g. because the package failed to
import) this process becomes an ordinary cold kernel, so the chapter shows the error
it would show anyway."""

import json
import os
import signal
import socket
import sys
import time


def cold_kernel():
    os.execv(sys.executable, [sys.executable, "-m", "ipykernel_launcher", *sys.argv[1:]])


def server_alive(pid):
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except (OSError, ValueError):
        return False
    return True


def connect():
    path = os.environ.get("ADAPTIVE_SERVO_KERNEL_SERVER")
    pid = int(os.environ.get("ADAPTIVE_SERVO_KERNEL_SERVER_PID") or 0)
    while path and not os.path.exists(path):   # it imports for about 2 s at start
        if not server_alive(pid):
            return None
        time.sleep(0.05)
    server = socket.socket(socket.AF_UNIX)
    try:
        server.connect(path)
    except (OSError, TypeError):
        return None
    return server


server = connect()
if server is None:
    cold_kernel()
request = {"argv": sys.argv[1:], "cwd": os.getcwd(), "env": dict(os.environ)}
socket.send_fds(server, [json.dumps(request).encode()], [0, 1, 2])
replies = server.makefile()
pid = int(replies.readline())
for sig in (signal.SIGINT, signal.SIGTERM):
    signal.signal(sig, lambda number, _: os.kill(pid, number))
code = replies.readline().strip()
sys.exit(int(code) if code else 1)
