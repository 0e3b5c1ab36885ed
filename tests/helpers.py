"""Helpers several test files share (one copy each): a ship-file variant, a PNG's size, a free port."""
import socket
import struct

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
