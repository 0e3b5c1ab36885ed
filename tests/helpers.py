"""Helpers several test files share (one copy each): a ship-file variant, a PNG's size, a free port,
a record resampled or scaled by Froude."""
import math
import socket
import struct

import numpy as np
import pandas as pd

from maneuverlib.ship import default_ship_path


def ship_variant(tmp_path, old, new):
    """Return the path of a copy of the default ship file with its first `old` replaced by `new`."""
    text = default_ship_path().read_text()
    assert old in text
    path = tmp_path / "variant.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def png_size(data):
    """Return (width, height) in px of PNG bytes."""
    return struct.unpack(">II", data[16:24])


def free_port():
    """Return a TCP port on 127.0.0.1 that is free right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def resampled_record(frame, t):
    """Return a record frame linearly interpolated to the times t, the heading unwrapped first (a
    heading interpolated across its wrap from 359 to 0 deg would sweep through 180)."""
    unwrapped = np.degrees(np.unwrap(np.radians(frame["heading_deg"])))
    columns = {c: np.interp(t, frame.time_s, unwrapped if c == "heading_deg" else frame[c]) for c in frame.columns}
    columns["heading_deg"] = np.mod(columns["heading_deg"], 360.0)
    return pd.DataFrame(columns)


def froude_copy(frame, scale):
    """Return a copy of a record frame at model scale 1:scale (times and speeds / sqrt(scale), positions / scale)."""
    copy = frame.copy()
    copy["time_s"] /= math.sqrt(scale)
    copy[["north_m", "east_m"]] /= scale
    copy["speed_kn"] /= math.sqrt(scale)
    return copy
