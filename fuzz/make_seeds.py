#!/usr/bin/env python3
"""Writes the small synthetic seed corpora of the fuzz targets into fuzz/seeds/<target>/.

Synthetic on purpose: no real flight log is copied into the repository. Run from anywhere:
    python3 fuzz/make_seeds.py
The Parquet and model seeds are written by aerofdi itself (`aerofdi convert`, `aerofdi fit`):
see README.md.
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def put(target, name, data):
    d = os.path.join(HERE, "seeds", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def rows(n, gap_at=None):
    out = ["time_s,a,b,c,extra"]
    for k in range(n):
        t = k * 0.1 + (5.0 if gap_at is not None and k >= gap_at else 0.0)
        a = math.sin(k / 7)
        c = math.cos(k / 5)
        out.append(f"{t:.1f},{a:.6f},{a - c:.6f},{c:.6f},x")
    return "\n".join(out) + "\n"


def csv_seeds():
    put("csv_flight", "clean.csv", rows(30))
    put("csv_flight", "gap.csv", rows(30, gap_at=15))
    put("csv_flight", "missing.csv", "time_s,a,b,c\n0,1,,3\n0.1,nan,2,3\n0.2,1,2,inf\n")
    put("csv_flight", "unsorted.csv", "time_s,a,b,c\n0.2,1,2,3\n0.1,1,2,3\n0.1,1,2,3\n")
    put("csv_flight", "semicolon.csv", "time_s;a;b;c\n0;1;2;3\n")
    put("csv_flight", "quoted.csv", '"time_s","a","b","c"\n0,"1e308",-1e308,3\n0.1,1,2,3\n')
    put("csv_row", "clean.csv", rows(10))
    put("csv_row", "ragged.csv", "time_s,a,b,c\n0,1\n0.1,1,2,3,4,5\n,,,\n")


def ulog(times_us):
    """A minimal ULog: header, flag bits, a format `t` (timestamp, a, b, c), one subscription,
    data messages at `times_us`."""
    out = bytearray(b"ULog\x01\x12\x35" + bytes([1]) + struct.pack("<Q", 0))

    def msg(kind, payload):
        out.extend(struct.pack("<HB", len(payload), ord(kind)) + payload)

    msg("B", bytes(16) + bytes(24))
    msg("F", b"t:uint64_t timestamp;float a;float b;float c;")
    msg("I", bytes([len("char[3] sys_name")]) + b"char[3] sys_name" + b"fuz")
    msg("A", struct.pack("<BH", 0, 1) + b"t")
    for k, t in enumerate(times_us):
        a = math.sin(k / 7)
        c = math.cos(k / 5)
        msg("D", struct.pack("<HQfff", 1, t, a, a - c, c))
    return bytes(out)


def ulog_seeds():
    put("ulog", "clean.ulg", ulog([1_000_000 + 100_000 * k for k in range(20)]))
    # A corrupt timestamp: one sample 2^44 µs late (the grid guard must refuse it).
    times = [1_000_000 + 100_000 * k for k in range(20)]
    times[10] += 1 << 44
    put("ulog", "corrupt_timestamp.ulg", ulog(times))


def dataflash(times_us):
    head = bytes([0xA3, 0x95])

    def text(s, n):
        return s.encode().ljust(n, b"\0")

    def fmt(type_id, name, letters, labels, length):
        return head + bytes([128, type_id, length]) + text(name, 4) + text(letters, 16) + text(labels, 64)

    out = bytearray(fmt(128, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns", 89))
    # T: TimeUS Q, I B, A f, B f, C f -> 3 + 8 + 1 + 12 = 24 bytes.
    out += fmt(129, "T", "QBfff", "TimeUS,I,A,B,C", 24)
    for k, t in enumerate(times_us):
        a = math.sin(k / 7)
        c = math.cos(k / 5)
        out += head + bytes([129]) + struct.pack("<QBfff", t, k % 2, a, a - c, c)
    return bytes(out)


def dataflash_seeds():
    put("dataflash", "clean.bin", dataflash([1_000_000 + 50_000 * k for k in range(20)]))
    times = [1_000_000 + 50_000 * k for k in range(20)]
    times[7] += 1 << 44
    put("dataflash", "corrupt_timestamp.bin", dataflash(times))


CONFIG = """name = "fuzz"
[data]
time_column = "time_s"
sample_time = 0.1
use_when = "c > -1 and a <= 2"
min_duration_s = 0.5
bridge_gaps_s = 0.2
segment_gap_s = 1.5

[[sensors]]
name = "a"
unit = "deg"
max_fault = 2
source = "t.a"
scale = 2.0
offset = -1
resample = "hold"
max_gap_s = 0.3

[[sensors]]
name = "b"

[[inputs]]
name = "c"

[[signals]]
name = "extra"

[stepwise]
p_enter = 0.05
p_remove = 0.1
"""


def config_seeds():
    put("config", "full.toml", CONFIG)
    put("config", "minimal.toml", '[data]\ntime_column = "t"\nsample_time = 0.1\n[[sensors]]\nname = "a"\n[[sensors]]\nname = "b"\n')


if __name__ == "__main__":
    csv_seeds()
    ulog_seeds()
    dataflash_seeds()
    config_seeds()
