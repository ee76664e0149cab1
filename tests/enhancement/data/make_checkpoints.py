#!/usr/bin/env python3
"""Writes tiny denoiser checkpoints the way torch.save does, without torch, for the converter tests.

Python's own pickler (protocol 2, as torch.save uses) serialises stand-ins registered under torch's
module names (torch.FloatStorage, torch._utils._rebuild_tensor_v2, denoiser.demucs.Demucs), so the
opcode stream is CPython's, not ours. Each checkpoint comes with NAME.ref.safetensors holding the
tensors it must convert to. Run from this folder:  python3 make_checkpoints.py
"""
import collections
import io
import json
import math
import pickle
import struct
import sys
import types
import zipfile

torch = types.ModuleType("torch")
torch_utils = types.ModuleType("torch._utils")
sys.modules["torch"] = torch
sys.modules["torch._utils"] = torch_utils
torch._utils = torch_utils


class FloatStorage:
    pass


FloatStorage.__module__ = "torch"
torch.FloatStorage = FloatStorage


def _rebuild_tensor_v2(*args):
    raise RuntimeError("stand-in")


_rebuild_tensor_v2.__module__ = "torch._utils"
torch_utils._rebuild_tensor_v2 = _rebuild_tensor_v2

denoiser = types.ModuleType("denoiser")
denoiser_demucs = types.ModuleType("denoiser.demucs")
sys.modules["denoiser"] = denoiser
sys.modules["denoiser.demucs"] = denoiser_demucs


class Demucs:
    pass


Demucs.__module__ = "denoiser.demucs"
denoiser_demucs.Demucs = Demucs

omegaconf = types.ModuleType("omegaconf")
sys.modules["omegaconf"] = omegaconf


class DictConfig:  # stands for the hydra config a training checkpoint carries
    def __init__(self):
        self.content = {"lr": 3e-4, "epochs": 10}


DictConfig.__module__ = "omegaconf"
omegaconf.DictConfig = DictConfig


class Storage:
    def __init__(self, key, values):
        self.key, self.values = key, values


class Tensor:
    def __init__(self, storage, offset, size, stride):
        self.storage, self.offset, self.size, self.stride = storage, offset, size, stride

    def __reduce_ex__(self, proto):
        return (_rebuild_tensor_v2, (self.storage, self.offset, tuple(self.size), tuple(self.stride), False,
                                     collections.OrderedDict()))


class TorchPickler(pickle.Pickler):
    def persistent_id(self, obj):
        if isinstance(obj, Storage):
            return ("storage", FloatStorage, obj.key, "cpu", len(obj.values))
        return None


def numel(shape):
    n = 1
    for d in shape:
        n *= d
    return n


def shapes(cfg, arch):
    """The official keys and shapes (docs/models.md §4.5, §5.1)."""
    h = []
    c = cfg["hidden"]
    for _ in range(cfg["depth"]):
        h.append(c)
        c = min(int(cfg["growth"] * c), cfg["max_hidden"])
    L, K = cfg["depth"], cfg["kernel_size"]
    out = collections.OrderedDict()

    def stack(enc, dec):
        for i in range(L):
            ci = cfg["chin"] if i == 0 else h[i - 1]
            oi = cfg["chout"] if i == 0 else h[i - 1]
            out[f"{enc}.{i}.0.weight"] = (h[i], ci, K)
            out[f"{enc}.{i}.0.bias"] = (h[i],)
            out[f"{enc}.{i}.2.weight"] = (2 * h[i], h[i], 1)
            out[f"{enc}.{i}.2.bias"] = (2 * h[i],)
        for i in reversed(range(L)):
            oi = cfg["chout"] if i == 0 else h[i - 1]
            j = L - 1 - i
            out[f"{dec}.{j}.0.weight"] = (2 * h[i], h[i], 1)
            out[f"{dec}.{j}.0.bias"] = (2 * h[i],)
            out[f"{dec}.{j}.2.weight"] = (h[i], oi, K)
            out[f"{dec}.{j}.2.bias"] = (oi,)

    def lstm(prefix, dim, layers):
        for n in range(layers):
            out[f"{prefix}.lstm.weight_ih_l{n}"] = (4 * dim, dim)
            out[f"{prefix}.lstm.weight_hh_l{n}"] = (4 * dim, dim)
            out[f"{prefix}.lstm.bias_ih_l{n}"] = (4 * dim,)
            out[f"{prefix}.lstm.bias_hh_l{n}"] = (4 * dim,)

    stack("encoder", "decoder")
    if arch == "demucs":
        lstm("lstm", h[-1], cfg["lstm_layers"])
    else:
        stack("encoder_int", "decoder_int")
        lstm("lstm_can", 2 * h[-1], cfg["lstm_layers"])
    return out


def build_state(cfg, arch):
    """Tensors with deterministic values; a few share a storage or are stored transposed, as real
    state_dicts can be. Returns (OrderedDict name -> Tensor, {name: row-major values})."""
    state = collections.OrderedDict()
    expected = {}
    key = 0
    pending_shared = None
    for t, (name, shape) in enumerate(shapes(cfg, arch).items()):
        n = numel(shape)
        vals = [round(math.sin(0.37 * i + 1.3 * t), 5) for i in range(n)]
        expected[name] = (shape, vals)
        if name.endswith("bias_ih_l0"):  # shares one storage with bias_hh_l0 (offset view)
            pending_shared = (name, shape, vals)
            continue
        if name.endswith("bias_hh_l0") and pending_shared:
            sname, sshape, svals = pending_shared
            st = Storage(str(key), svals + vals)
            key += 1
            state[sname] = Tensor(st, 0, sshape, (1,))
            state[name] = Tensor(st, len(svals), shape, (1,))
            pending_shared = None
            continue
        if name == "encoder.1.2.weight":  # stored transposed: element (o, i, 0) at i*O + o
            O, I, _ = shape
            storage_vals = [0.0] * n
            for o in range(O):
                for i in range(I):
                    storage_vals[i * O + o] = vals[o * I + i]
            st = Storage(str(key), storage_vals)
            key += 1
            state[name] = Tensor(st, 0, shape, (1, O, 1))
            continue
        st = Storage(str(key), vals)
        key += 1
        strides, s = [], 1
        for d in reversed(shape):
            strides.insert(0, s)
            s *= d
        state[name] = Tensor(st, 0, shape, tuple(strides))
    state._metadata = collections.OrderedDict([("", {"version": 1})])
    return state, expected


def storages_of(state):
    seen = collections.OrderedDict()
    for t in state.values():
        seen[t.storage.key] = t.storage
    return seen


def floats(values):
    return struct.pack("<%df" % len(values), *values)


def save_legacy(path, obj, storages):
    with open(path, "wb") as f:
        f.write(pickle.dumps(0x1950A86A20F9469CFC6C, protocol=2))
        f.write(pickle.dumps(1001, protocol=2))
        f.write(pickle.dumps({"protocol_version": 1001, "little_endian": True,
                              "type_sizes": {"short": 2, "int": 4, "long": 4}}, protocol=2))
        TorchPickler(f, protocol=2).dump(obj)
        keys = sorted(storages)
        f.write(pickle.dumps(keys, protocol=2))
        for k in keys:
            f.write(struct.pack("<q", len(storages[k].values)))
            f.write(floats(storages[k].values))


def save_zip(path, obj, storages, root="archive"):
    buf = io.BytesIO()
    TorchPickler(buf, protocol=2).dump(obj)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as z:
        z.writestr(f"{root}/data.pkl", buf.getvalue())
        for k, s in storages.items():
            z.writestr(f"{root}/data/{k}", floats(s.values))
        z.writestr(f"{root}/version", "3\n")
        z.writestr(f"{root}/byteorder", "little")


def save_reference(path, expected, meta):
    header, blob, off = {"__metadata__": meta}, b"", 0
    for name in sorted(expected):
        shape, vals = expected[name]
        data = floats(vals)
        header[name] = {"dtype": "F32", "shape": list(shape), "data_offsets": [off, off + len(data)]}
        blob += data
        off += len(data)
    h = json.dumps(header).encode()
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(h)))
        f.write(h)
        f.write(blob)


BASE = dict(chin=1, chout=1, hidden=4, depth=2, kernel_size=8, stride=4, resample=4, growth=2.0, max_hidden=10000,
            lstm_layers=2)


def meta_of(cfg):
    return {k: str(v) for k, v in cfg.items() if k in ("hidden", "depth", "stride", "resample", "lstm_layers")}


def main():
    # 1. a hub-style bare state_dict in the legacy format (as dns48/dns64/master64 most likely are)
    cfg = dict(BASE)
    state, expected = build_state(cfg, "demucs")
    save_legacy("tiny_dns_legacy.th", state, storages_of(state))
    save_reference("tiny_dns_legacy.ref.safetensors", expected, meta_of(cfg))
    # 2. a best.th package (class + kwargs + state) in the zip format, with non-default resample
    cfg = dict(BASE, resample=2)
    state, expected = build_state(cfg, "demucs")
    kwargs = {"chin": 1, "chout": 1, "hidden": 4, "max_hidden": 10000, "causal": True, "glu": True, "depth": 2,
              "kernel_size": 8, "stride": 4, "normalize": True, "resample": 2, "growth": 2, "rescale": 0.1,
              "sample_rate": 16000, "floor": 0.001}
    package = {"class": Demucs, "args": (), "kwargs": kwargs, "state": state}
    save_zip("tiny_demucs_package_zip.th", package, storages_of(state), root="tiny_demucs_package_zip")
    save_reference("tiny_demucs_package_zip.ref.safetensors", expected, meta_of(cfg))
    # 3. a MASA demucsmix training checkpoint (legacy format) with lstm_depth 1 and resample 1
    cfg = dict(BASE, resample=1, lstm_layers=1)
    state, expected = build_state(cfg, "demucsmix")
    kwargs = {"chin": 1, "chout": 1, "hidden": 4, "depth": 2, "kernel_size": 8, "stride": 4, "resample": 1,
              "growth": 2, "causal": True, "glu": True, "normalize": True, "lstm_depth": 1, "sample_rate": 16000}
    package = {"class": Demucs, "args": (), "kwargs": kwargs, "state": state}
    checkpoint = {"model": package, "optimizer": {"state": {}, "param_groups": [{"lr": 3e-4}]},
                  "history": [{"train": 0.25, "valid": 0.3}], "best_state": state, "args": DictConfig()}
    save_legacy("tiny_demucsmix_checkpoint_legacy.th", checkpoint, storages_of(state))
    save_reference("tiny_demucsmix_checkpoint_legacy.ref.safetensors", expected, meta_of(cfg))


if __name__ == "__main__":
    main()
