"""Headless test environment, set before anything imports robosuite or pygame."""

import os

# robosuite forces EGL on Linux unless osmesa/glx is set; Mesa's EGL renders on the CPU.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
# robosuite.devices imports pynput, which needs an X display unless told otherwise.
os.environ.setdefault("PYNPUT_BACKEND", "dummy")

# The render tests share tests/frame_reference.py (reference frames from a fresh process).
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

# A shell starts background jobs with SIGINT ignored, and Python then installs no
# KeyboardInterrupt handler, in this process or in the apps it starts: the Ctrl-C tests would
# test the shell, not the apps. Restore Python's default (an exec'd child gets SIG_DFL back).
import signal

if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
