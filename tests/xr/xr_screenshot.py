#!/usr/bin/env python3
"""Writes docs/images/xr_left_eye.png: the left eye of `thinvol xr` on Monado's
remote driver (eyes and field of view sent by this client), the panel 1.1 m
wide, the right controller 0.5 m in front of it with the trigger half
pressed, so the brush feedback (white rim, red portion) shows. With
--miniature it writes docs/images/xr_miniature.png instead: the head turned
to the world-in-miniature on its pedestal right of the panel.

    . .deps/env.sh && tests/xr/xr_screenshot.py build/release/thinvol [--miniature]

Same packets as tests/xr/RemoteClient.hpp (struct r_remote_data, 376 bytes).
"""
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import math
import time


def pose(px, py, pz, q=(0.0, 0.0, 0.0, 1.0)):
    return struct.pack("<7f", *q, px, py, pz)


def controller(p, trigger=0.0, active=True):
    b = pose(*p)
    b += struct.pack("<6f", 0, 0, 0, 0, 0, 0)  # velocities
    b += struct.pack("<5f", 0, 0, 0, 0, 0)  # hand curls
    b += struct.pack("<3f", trigger, 0.0, 0.0)  # trigger, squeeze, squeeze force
    b += struct.pack("<2f", 0, 0) + struct.pack("<f", 0) + struct.pack("<2f", 0, 0)
    bools = [False, active] + [False] * 14
    b += struct.pack("<16?", *bools)
    assert len(b) == 120
    return b


def head_turn(yaw, pitch):
    """Quaternion (x, y, z, w): yaw about +y (left positive), then pitch about x."""
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    return (cy * sp, sy * cp, -sy * sp, cy * cp)


def packet(trigger, head_q=(0.0, 0.0, 0.0, 1.0)):
    head = b""
    for x in (-0.032, 0.032):  # eyes 64 mm apart, a narrow field of view
        head += struct.pack("<4f", -0.45, 0.45, 0.34, -0.34) + pose(x, 0, 0) + b"\0" * 4
    head += pose(0.0, 1.6, 0.0, head_q) + struct.pack("<4?", True, False, False, False)
    assert len(head) == 128
    d = b"mndrmt3\0" + head
    d += controller((-0.2, 1.3, -0.5))
    d += controller((0.05, 1.62, -0.7), trigger)
    assert len(d) == 376
    return d


def main():
    args = [a for a in sys.argv[1:] if a != "--miniature"]
    miniature = "--miniature" in sys.argv[1:]
    binary = args[0] if args else "build/release/thinvol"
    # The miniature stands 0.5 m right of the 1.1 m panel's right edge,
    # 0.35 m below its centre (xr_app/src/XrRoomLayers.cpp).
    head_q = head_turn(-math.atan2(1.05, 1.2), -math.atan2(0.35, 1.6)) if miniature else (0, 0, 0, 1)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    tmp = tempfile.mkdtemp(prefix="thinvol-xr-shot-")
    env = dict(os.environ, P_OVERRIDE_ACTIVE_CONFIG="remote", XRT_COMPOSITOR_NULL="1")
    env.pop("SIMULATED_ENABLE", None)
    app = subprocess.Popen([binary, "-v", "xr", "--demo", "scroll", "--eye-size", "480x360", "--panel-width", "1.1",
                            "--capture", tmp], env=env, stdin=subprocess.DEVNULL,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    focused = threading.Event()

    def drain():  # keep the pipe from filling while the app runs
        for line in app.stderr:
            if "-> XR_SESSION_STATE_FOCUSED" in line:
                focused.set()

    threading.Thread(target=drain, daemon=True).start()
    sock = None
    for _ in range(600):
        try:
            sock = socket.create_connection(("127.0.0.1", 4242))
            break
        except OSError:
            if app.poll() is not None:
                sys.exit("thinvol xr exited with %d (is .deps/env.sh sourced?)" % app.returncode)
            time.sleep(0.05)
    if sock is None:
        sys.exit("could not connect to Monado's remote driver")
    while not focused.is_set():
        sock.sendall(packet(0.0, head_q))
        time.sleep(0.01)
    end = time.time() + 3.0
    while time.time() < end:
        sock.sendall(packet(0.0 if miniature else 0.5, head_q))
        time.sleep(0.01)
    app.send_signal(signal.SIGTERM)
    app.wait(timeout=60)
    out = os.path.join(root, "docs", "images", "xr_miniature.png" if miniature else "xr_left_eye.png")
    shutil.copy(os.path.join(tmp, "left.png"), out)
    shutil.rmtree(tmp)
    print("wrote", out)


if __name__ == "__main__":
    main()
