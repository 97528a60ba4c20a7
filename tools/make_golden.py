#!/usr/bin/env python3
"""Golden fixtures for the engine's cnn4-lstm network (tests/engine/nn/golden_test.cpp).

  make_golden.py write DIR    builds shared/bench/torch_ref.py's Policy (reduced
                              feature/hidden = 32 to keep the fixture small) with a
                              fixed seed and writes DIR/golden_policy.safetensors
                              (its state_dict plus bc.* metadata) and
                              DIR/golden_io.safetensors ("frames" uint8 [B, H, 64, 64, 3]
                              HWC, "output" float32 [B, 6] = Policy(frames / 255)).
  make_golden.py check MODEL IO
                              loads MODEL with Policy.load_state_dict(strict=True),
                              runs IO's frames and prints one JSON line with the
                              largest difference from IO's "output"; exit 1 above 1e-4.

Run with Debian's /usr/bin/python3 (python3-torch). No safetensors package is needed:
the format (8-byte little-endian header length, JSON header, raw data) is written here.
"""
import json, os, struct, sys

import torch

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "shared", "bench"))
sys.path.insert(0, "/work/shared/bench")
from torch_ref import Policy  # noqa: E402

DTYPES = {torch.float32: "F32", torch.uint8: "U8"}
TORCH_DTYPES = {"F32": torch.float32, "U8": torch.uint8}


def write_safetensors(path, tensors, metadata=None):
    header, blobs, offset = {}, [], 0
    if metadata:
        header["__metadata__"] = metadata
    for name, t in tensors.items():
        t = t.detach().contiguous()
        data = t.numpy().tobytes()
        header[name] = {"dtype": DTYPES[t.dtype], "shape": list(t.shape),
                        "data_offsets": [offset, offset + len(data)]}
        blobs.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * ((8 - len(text) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for b in blobs:
            f.write(b)


def read_safetensors(path):
    with open(path, "rb") as f:
        raw = f.read()
    (n,) = struct.unpack("<Q", raw[:8])
    header = json.loads(raw[8:8 + n])
    meta = header.pop("__metadata__", {})
    out = {}
    for name, h in header.items():
        b, e = h["data_offsets"]
        buf = bytearray(raw[8 + n + b:8 + n + e])
        out[name] = torch.frombuffer(buf, dtype=TORCH_DTYPES[h["dtype"]]).reshape(h["shape"]) \
            if e > b else torch.zeros(h["shape"], dtype=TORCH_DTYPES[h["dtype"]])
    return out, meta


def run(model, frames):
    x = frames.permute(0, 1, 4, 2, 3).float() / 255.0  # (B, H, 3, 64, 64)
    with torch.no_grad():
        return model(x)


def write(folder):
    torch.manual_seed(20240601)
    feat = hidden = 32
    model = Policy(feat=feat, hidden=hidden).eval()
    g = torch.Generator().manual_seed(7)
    # Each frame a different brightness, so windows and steps give distinct outputs.
    scale = torch.linspace(0.1, 1.0, 8).reshape(2, 4, 1, 1, 1)
    frames = (torch.rand(2, 4, 64, 64, 3, generator=g) * scale * 255).to(torch.uint8)
    out = run(model, frames)
    meta = {"format": "pt", "bc.arch": "cnn4-lstm", "bc.rep": "delta", "bc.history": "4",
            "bc.lr": "0.001", "bc.batch": "32", "bc.epochs": "30", "bc.seed": "20240601",
            "bc.norm_mean": "0,0,0,0,0,0", "bc.norm_std": "1,1,1,1,1,1"}
    write_safetensors(os.path.join(folder, "golden_policy.safetensors"), model.state_dict(), meta)
    write_safetensors(os.path.join(folder, "golden_io.safetensors"),
                      {"frames": frames, "output": out})
    print(json.dumps({"torch": torch.__version__, "output": out.tolist()}))


def check(model_path, io_path):
    state, _ = read_safetensors(model_path)
    model = Policy(feat=state["encoder.9.weight"].shape[0],
                   hidden=state["lstm.weight_hh_l0"].shape[1]).eval()
    model.load_state_dict(state, strict=True)
    io, _ = read_safetensors(io_path)
    out = run(model, io["frames"])
    diff = (out - io["output"]).abs().max().item()
    print(json.dumps({"max_abs_diff": diff, "output": out.tolist()}))
    return 0 if diff <= 1e-4 else 1


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "write":
        write(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "check":
        sys.exit(check(sys.argv[2], sys.argv[3]))
    else:
        sys.exit(__doc__)
