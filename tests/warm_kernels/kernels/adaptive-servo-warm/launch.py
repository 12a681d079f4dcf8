"""Kernel launcher for nbval: ask the fork server (../../server.py) for a kernel, then
stand for it towards jupyter_client: forward interrupts and exit with its exit code."""

import json
import os
import signal
import socket
import sys
import time

path = os.environ["ADAPTIVE_SERVO_KERNEL_SERVER"]
for _ in range(600):                       # the server imports for about 2 s at start
    if os.path.exists(path):
        break
    time.sleep(0.05)
server = socket.socket(socket.AF_UNIX)
server.connect(path)
request = {"argv": sys.argv[1:], "cwd": os.getcwd(), "env": dict(os.environ)}
socket.send_fds(server, [json.dumps(request).encode()], [0, 1, 2])
replies = server.makefile()
pid = int(replies.readline())
for sig in (signal.SIGINT, signal.SIGTERM):
    signal.signal(sig, lambda number, _: os.kill(pid, number))
code = replies.readline().strip()
sys.exit(int(code) if code else 1)
