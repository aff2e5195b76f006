"""A private X server (Xvfb) for running the GUI without a screen: the rostests use it, and so can a headless
machine (`with VirtualDisplay() as d: env["DISPLAY"] = d.display`)."""
import os
import subprocess


class VirtualDisplay:
    """Starts Xvfb on a free display number (Xvfb picks it: -displayfd) and stops it on stop() / exit."""

    def __init__(self, size="1280x1024x24"):
        read_fd, write_fd = os.pipe()
        self.proc = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0", size, "-nolisten", "tcp"],
                                     pass_fds=(write_fd,), stderr=subprocess.DEVNULL)
        os.close(write_fd)
        with os.fdopen(read_fd) as f:
            number = f.readline().strip()
        if not number:
            self.proc.kill()
            raise RuntimeError("Xvfb did not start (is the xvfb package installed?)")
        self.display = ":" + number

    def stop(self):
        self.proc.terminate()
        self.proc.wait(timeout=10)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
