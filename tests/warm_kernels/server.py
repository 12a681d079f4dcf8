"""Fork server for nbval's chapter kernels: import the heavy modules once, fork a kernel
per chapter.

Every chapter's first cell imports numpy, scipy, python-control, matplotlib, numba and
adaptive_servo, and its first calls load numba's cached kernels: about 1.5 s of CPU per
kernel, paid 22 times by `make test`.  This server does both once; each kernel is a fork of it, so a chapter's imports find their modules
already loaded.  Every cell still runs, in a new process with a fresh namespace, the
launcher's environment and working directory, so no check is skipped; `make book` and the
determinism test keep starting cold kernels.

Protocol (a Unix socket): the launcher (``kernels/adaptive-servo-warm/launch.py``) sends
its arguments, working directory and environment as JSON with its stdin, stdout and
stderr attached; the server answers the kernel's pid, then its exit code.  A kernel whose
launcher goes away is killed; the server exits when the process that started it does.

Run: ``python server.py SOCKET_PATH`` (the root ``conftest.py`` does it).
"""

import importlib
import importlib.util
import json
import os
import pkgutil
import selectors
import signal
import socket
import sys


def preload():
    # matplotlib reads MPLBACKEND when imported; ipykernel sets this same value when it
    # starts, which here is after the import
    os.environ.setdefault("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    import control  # noqa: F401  (imports scipy.signal, the largest part)
    import ipykernel.kernelapp  # noqa: F401
    import matplotlib.pyplot  # noqa: F401
    import numba  # noqa: F401
    import scipy.optimize  # noqa: F401

    import adaptive_servo
    for module in pkgutil.walk_packages(adaptive_servo.__path__, "adaptive_servo."):
        importlib.import_module(module.name)      # (scale imports dask only when asked)
    load_compiled_kernels()


def load_compiled_kernels():
    """Load every overload numba has cached for the package's kernels (0.4 s in all), so
    a chapter's first call of a kernel finds it loaded.  Uses numba's cache index, an
    internal of numba 0.68: if that changes, chapters simply load their kernels as
    before."""
    from numba.core.registry import CPUDispatcher
    kernels = {id(v): v for name, module in list(sys.modules.items())
               if name.startswith("adaptive_servo") for v in vars(module).values()
               if isinstance(v, CPUDispatcher)}
    for kernel in kernels.values():
        try:
            for key in kernel._cache._cache_file._load_index():
                kernel.compile(key[0])             # key: (signature, target, ...)
        except Exception:                          # noqa: BLE001 - an optimisation only
            continue


def become_kernel(request, fds, inherited):
    """In the forked child: take the launcher's streams, directory and environment, then
    run ipykernel as ``python -m ipykernel_launcher`` would."""
    for fd in inherited:
        os.close(fd)
    for target, fd in enumerate(fds):
        os.dup2(fd, target)
        os.close(fd)
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    # ipykernel read JPY_PARENT_PID when the server imported it; the kernel's parent is
    # this server, so that is the process whose death must end the kernel
    sys.argv = [importlib.util.find_spec("ipykernel_launcher").origin, *request["argv"],
                f"--IPKernelApp.parent_handle={os.getppid()}"]
    from ipykernel import kernelapp
    try:
        kernelapp.launch_new_instance()
    finally:
        os._exit(0)


def serve(path, parent_pid):
    """Fork a kernel per connection until the process that started the server ends."""
    listener = socket.socket(socket.AF_UNIX)
    listener.bind(path + ".tmp")
    listener.listen(16)
    os.rename(path + ".tmp", path)        # launchers wait for the name: ready when seen
    sel = selectors.DefaultSelector()
    sel.register(listener, selectors.EVENT_READ, ("accept", None))
    kernels = {}                          # launcher connection's fd -> (pid, pidfd, conn)
    while os.getppid() == parent_pid:
        for key, _ in sel.select(timeout=1.0):
            kind, fd = key.data
            if kind == "accept":
                start_kernel(listener, sel, kernels)
            elif kind == "launcher":      # the launcher closed before its kernel ended
                os.kill(kernels[fd][0], signal.SIGKILL)
                sel.unregister(kernels[fd][2])
            else:                         # the kernel ended: tell its launcher the code
                pid, pidfd, conn = kernels.pop(fd)
                _, status = os.waitpid(pid, 0)
                sel.unregister(pidfd)
                os.close(pidfd)
                if conn.fileno() in sel.get_map():
                    sel.unregister(conn)
                try:
                    conn.sendall(f"{os.waitstatus_to_exitcode(status)}\n".encode())
                except OSError:
                    pass
                conn.close()
    for pid, _, _ in kernels.values():
        os.kill(pid, signal.SIGKILL)
    os.unlink(path)


def start_kernel(listener, sel, kernels):
    conn, _ = listener.accept()
    message, fds, _, _ = socket.recv_fds(conn, 1 << 22, 3)
    inherited = [listener.fileno(), sel.fileno(), conn.fileno()]
    for _, pidfd, other in kernels.values():
        inherited += [pidfd, other.fileno()]
    pid = os.fork()
    if pid == 0:
        become_kernel(json.loads(message), fds, inherited)
    for fd in fds:
        os.close(fd)
    conn.sendall(f"{pid}\n".encode())
    pidfd = os.pidfd_open(pid)
    kernels[conn.fileno()] = (pid, pidfd, conn)
    sel.register(pidfd, selectors.EVENT_READ, ("exited", conn.fileno()))
    sel.register(conn, selectors.EVENT_READ, ("launcher", conn.fileno()))


def main():
    parent_pid = os.getppid()
    os.setsid()                  # a Ctrl-C in the terminal goes to pytest, not to kernels
    del sys.path[0]              # this script's folder, which a kernel must not see
    preload()
    serve(sys.argv[1], parent_pid)


if __name__ == "__main__":
    main()
