#!/usr/bin/env python3
"""Writes the seed corpus of the mcap_reader harness (tests/fuzz/corpus/mcap_reader): small MCAP files
in the layout of the MCAP specification (https://mcap.dev/spec) with an OMG IDL schema and CDR messages,
closed, zstd-compressed (the zstd command), cut short, and with a chunk whose declared size lies.
Run from the repository root: python3 tests/fuzz/make_mcap_seeds.py"""
import struct, subprocess, tempfile, zlib, os

OUT = "tests/fuzz/corpus/mcap_reader"
MAGIC = b"\x89MCAP0\r\n"
IDL = b"module m {\n  enum E { E_A, E_B };\n  typedef string<8> Id;\n  struct S {\n    @key Id name;\n    E e;\n    sequence<double> x;\n    unsigned long long t;\n    boolean ok;\n  };\n};\n"

def s(b): return struct.pack("<I", len(b)) + b
def rec(op, content): return struct.pack("<BQ", op, len(content)) + content

def cdr(name, e, xs, t, ok):
    body = bytearray()
    def align(n):
        while len(body) % n: body.append(0)
    body += struct.pack("<I", len(name) + 1) + name + b"\0"
    align(4); body += struct.pack("<I", e)
    align(4); body += struct.pack("<I", len(xs))
    for x in xs:
        align(8); body += struct.pack("<d", x)
    align(8); body += struct.pack("<Q", t)
    body += struct.pack("<B", ok)
    return b"\x00\x01\x00\x00" + bytes(body)

def messages():
    out = b""
    for i in range(3):
        out += rec(0x05, struct.pack("<HIQQ", 0, i, 1000 + i, 999 + i) + cdr(b"n%d" % i, i % 2, [0.5 * i] * i, 10**18 + i, i % 2))
    return out

def log(compression):
    head = MAGIC + rec(0x01, s(b"") + s(b"seed"))
    head += rec(0x03, struct.pack("<H", 1) + s(b"m::S") + s(b"omgidl") + s(IDL))
    head += rec(0x04, struct.pack("<HH", 0, 1) + s(b"t") + s(b"cdr") + s(s(b"qos.durability") + s(b"VOLATILE")))
    records = messages()
    data = records
    if compression == b"zstd":
        with tempfile.NamedTemporaryFile(suffix=".bin") as f:  # a file: zstd then records the content size
            f.write(records)
            f.flush()
            data = subprocess.run(["zstd", "-q", "-c", f.name], check=True, capture_output=True).stdout
    chunk = struct.pack("<QQQI", 1000, 1002, len(records), zlib.crc32(records)) + s(compression) + struct.pack("<Q", len(data)) + data
    body = head + rec(0x06, chunk)
    body += rec(0x0F, struct.pack("<I", zlib.crc32(body)))
    footer = struct.pack("<BQQQ", 0x02, 20, 0, 0)
    return body + footer + struct.pack("<I", 0) + MAGIC

os.makedirs(OUT, exist_ok=True)
plain, packed = log(b""), log(b"zstd")
seeds = {"closed_plain.mcap": plain, "closed_zstd.mcap": packed, "cut_in_chunk.mcap": plain[: len(plain) * 2 // 3],
         "cut_in_header.mcap": plain[:20], "lying_size_zstd.mcap": packed.replace(struct.pack("<Q", len(messages())), struct.pack("<Q", 7), 1)}
for name, data in seeds.items():
    with open(os.path.join(OUT, name), "wb") as f: f.write(data)
