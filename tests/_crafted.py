"""Generator of crafted and damaged curve files (the corpus of test_hardening.py).

Each case is ``name -> build(good_path, out_path)``; add cases here so the corpus grows.
"""

import io
import json
import struct
import zipfile

import numpy as np


def _members(path):
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _write(out, arrays, compress=True):
    with open(out, "wb") as f:
        (np.savez_compressed if compress else np.savez)(f, **arrays)


def _edit(fn):
    def build(good, out):
        a = _members(good)
        man = json.loads(str(a["manifest"]))
        fn(a, man)
        a["manifest"] = np.array(json.dumps(man))
        _write(out, a)
    return build


def _bomb(good, out):
    """A member that declares and inflates to 256 MiB of zeros (a small file)."""
    a = _members(good)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for k, v in a.items():
            b = io.BytesIO()
            np.lib.format.write_array(b, v)
            z.writestr(k + ".npy", b.getvalue())
        with z.open("state/_huge.npy", "w", force_zip64=True) as f:
            np.lib.format.write_array_header_1_0(f, {"descr": "<f8", "fortran_order": False,
                                                      "shape": (1 << 25,)})
            chunk = bytes(1 << 20)
            for _ in range(256):
                f.write(chunk)
    open(out, "wb").write(buf.getvalue())


def _bomb_listed(good, out):
    """The bomb as the curve's `_tv` (listed in the manifest): 256 MiB declared."""
    a = _members(good)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for k, v in a.items():
            if k == "state/_tv":
                continue
            b = io.BytesIO()
            np.lib.format.write_array(b, v)
            z.writestr(k + ".npy", b.getvalue())
        with z.open("state/_tv.npy", "w", force_zip64=True) as f:
            np.lib.format.write_array_header_1_0(f, {"descr": "<f8", "fortran_order": False,
                                                      "shape": (1 << 23, 4)})
            chunk = bytes(1 << 20)
            for _ in range(256):
                f.write(chunk)
    open(out, "wb").write(buf.getvalue())


def _big_tv(good, out):
    a = _members(good)
    a["state/_tv"] = np.zeros((1 << 22, 3))            # 32 MiB of zeros, compresses to little
    _write(out, a)


def _flip(offset):
    def build(good, out):
        b = bytearray(open(good, "rb").read())
        b[offset % len(b)] ^= 0xFF
        open(out, "wb").write(bytes(b))
    return build


def _truncate(n):
    def build(good, out):
        open(out, "wb").write(open(good, "rb").read()[:n])
    return build


def _set(key, fn):
    def edit(a, man):
        a["state/" + key] = fn(a["state/" + key])
    return _edit(edit)


def _nan(a):
    a = a.copy()
    a.flat[0] = np.nan
    return a


def _swap_knots(t):
    t = t.copy()
    t[1], t[2] = t[2], t[1]
    return t


CASES = {
    "zip_bomb": _bomb,
    "zip_bomb_listed": _bomb_listed,
    "oversized_tv": _big_tv,
    "deep_json": lambda good, out: _write(out, {**_members(good), "manifest": np.array(
        "[" * 100000 + "]" * 100000)}),
    "deep_product": _edit(lambda a, m: m.update(manifold="product(" * 5000 + "sphere:2"
                                                + ")" * 5000)),
    "nested_product_20": _edit(lambda a, m: m.update(manifold="product(" * 20 + "sphere:2"
                                                     + ")" * 20)),
    "nan_d": _set("_d", _nan),
    "nan_left": _set("_left", _nan),
    "inf_t": _set("_t", lambda t: np.concatenate([t[:-1], [np.inf]])),
    "unsorted_knots": _set("_t", _swap_knots),
    "bad_spacing": _set("_h", lambda h: h * 1.5),
    "point_off_manifold": _set("_d", lambda d: d * 2.0),
    "not_tangent": _set("_left", lambda v: v + 0.3),
    "wrong_shape_left": _set("_left", lambda v: v[:-1]),
    "int_d": _set("_d", lambda d: d.astype(np.int64)),
    "complex_d": _set("_d", lambda d: d.astype(complex)),
    "bad_tv_ref": _set("_tv_ref", lambda r: r + 100),
    "extra_array": _edit(lambda a, m: (a.update({"state/_evil": np.zeros(3)}),
                                       m["arrays"].append("_evil"))),
    "bad_batch_shape": _edit(lambda a, m: m["scalars"].update(_batch_shape=["tuple", [-1]])),
    "huge_batch_shape": _edit(lambda a, m: m["scalars"].update(
        _batch_shape=["tuple", [1 << 40]])),
    "lam_nan": _edit(lambda a, m: m["scalars"].update(_lam=["float", float("nan")])),
    "scalar_not_pair": _edit(lambda a, m: m["scalars"].update(_lam=3)),
    "arrays_not_list": _edit(lambda a, m: m.update(arrays="_d")),
    "class_not_str": _edit(lambda a, m: m.update({"class": ["x"]})),
    "manifest_list": lambda good, out: _write(out, {**_members(good),
                                                    "manifest": np.array("[1, 2]")}),
    "manifest_bytes": lambda good, out: _write(out, {**_members(good),
                                                     "manifest": np.array(b"{}")}),
    "t_mismatch": lambda good, out: _write(out, {**_members(good),
                                                 "t": _members(good)["t"] + 1}),
    "empty_file": lambda good, out: open(out, "wb").close(),
    "zip_magic_only": lambda good, out: open(out, "wb").write(b"PK\x03\x04" + bytes(40)),
    "stored_uncompressed": lambda good, out: _write(out, _members(good), compress=False),
    "garbage_after_magic": lambda good, out: open(out, "wb").write(
        b"PK\x03\x04" + struct.pack("<I", 0xDEADBEEF) * 64),
}
CASES.update({f"flip_{o}": _flip(o) for o in (10, 30, 100, 300, 1000, -30, -100, -10)})
CASES.update({f"truncate_{n}": _truncate(n) for n in (10, 100, 500, 2000, -22)})

# Cases that stay loadable (the format tolerates them), and cases that may load (a
# flipped byte in a field that zip ignores, such as a time stamp) and then must
# give the same curve.
LOADABLE = {"stored_uncompressed"}
MAYBE = {k for k in CASES if k.startswith("flip_")}
