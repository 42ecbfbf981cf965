#!/usr/bin/python3
"""Generates the golden test data of fedec's nn engine from the PyTorch peer.

    /usr/bin/python3 tests/data/nn/make_golden.py [--peer /work/shared/peer] [--out DIR]

Run once with Debian's python3-torch; the outputs are committed (CI needs no PyTorch).
For each lite preset (wayfast-lite, badgr-lite) it writes golden_<preset>.safetensors:

  weights   not stored: tensor k of the state_dict (num_batches_tracked excluded) gets
            value i = HashUniform(1000 + k, i) scaled by the rule of golden_weights()
            below, which tests/common/models/golden_weights.cc reproduces exactly.
  inputs    rgb/depth/mu/path (wayfast) or image/actions/label/mask (badgr), batch 2.
  output    the train-mode forward output (batch-norm batch statistics).
  loss      fedec's training loss of MODELS.md on that output ([1]).
  grad_proj sum_i g_k[i] * HashUniform(5000 + k, i) per trainable tensor k, and
  grad_abs  sum_i |g_k[i]|: two numbers that pin down every gradient.
  output_after_step  the eval-mode output after one Adam step (lr 1e-3, weight decay
            1e-5): updated weights and running statistics.
The header's __metadata__ "layout" is the state_dict's [name, shape, dtype] list.

--check-export FILE loads a fedec-exported safetensors into the peer's model with
load_state_dict(strict=True) and prints the forward output's checksum.
"""
import argparse
import json
import os
import struct
import sys

import numpy as np
import torch
import torch.nn.functional as F

M64 = (1 << 64) - 1


def hash_uniform(seed, n):
    """HashUniform(seed, i) for i in [0, n), as float32 (see common/nn/random.h)."""
    with np.errstate(over="ignore"):
        x = np.uint64((seed * 0x9E3779B97F4A7C15) & M64) + np.arange(n, dtype=np.uint64)
        x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        x = x ^ (x >> np.uint64(31))
    u = (x >> np.uint64(40)).astype(np.float32)
    return u * np.float32(1.0 / 8388608.0) - np.float32(1.0)


def golden_weights(state):
    """The deterministic weights of the golden tests, by name and shape."""
    names = [n for n in state if not n.endswith("num_batches_tracked")]
    out = {}
    for k, name in enumerate(names):
        shape = tuple(state[name].shape)
        u = hash_uniform(1000 + k, int(np.prod(shape)) if shape else 1)
        prefix = name.rsplit(".", 1)[0]
        is_bn = (prefix + ".running_mean") in state
        if name.endswith("running_mean"):
            v = np.float32(0.1) * u
        elif name.endswith("running_var"):
            v = np.float32(1.0) + np.float32(0.25) * (u + np.float32(1.0))
        elif is_bn and name.endswith("weight"):
            v = np.float32(1.0) + np.float32(0.1) * u
        elif len(shape) >= 2:
            fan_in = int(np.prod(shape[1:]))
            v = u * np.float32(1.0 / np.sqrt(float(fan_in)))
        else:
            v = np.float32(0.1) * u
        out[name] = torch.from_numpy(v.reshape(shape).copy())
    return out


def write_safetensors(path, tensors, metadata):
    header, blobs, offset = {}, [], 0
    for name, t in tensors.items():
        t = t.detach().contiguous()
        dtype = {torch.float32: "F32", torch.int64: "I64"}[t.dtype]
        data = t.numpy().tobytes()
        header[name] = {"dtype": dtype, "shape": list(t.shape),
                        "data_offsets": [offset, offset + len(data)]}
        blobs.append(data)
        offset += len(data)
    header["__metadata__"] = metadata
    text = json.dumps(header, separators=(",", ":"))
    text += " " * ((8 - len(text) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text.encode())
        for b in blobs:
            f.write(b)


def read_safetensors(path):
    with open(path, "rb") as f:
        raw = f.read()
    (n,) = struct.unpack("<Q", raw[:8])
    header = json.loads(raw[8:8 + n])
    data = raw[8 + n:]
    out = {}
    for name, e in header.items():
        if name == "__metadata__":
            continue
        b, end = e["data_offsets"]
        dt = {"F32": np.float32, "I64": np.int64}[e["dtype"]]
        out[name] = torch.from_numpy(np.frombuffer(data[b:end], dtype=dt).reshape(e["shape"]).copy())
    return out


def wayfast_loss(pred, mu, path):
    """MODELS.md: mean(w * |pred * path - mu|), w = w_bin[bin(mu)] * path."""
    bins = torch.clamp((mu / 0.2).floor().long(), 0, 4)
    on = path > 0.5
    total = on.sum().item()
    w_bin = torch.ones(5)
    for b in range(5):
        if total > 0:
            w_bin[b] = 1.0 - ((bins == b) & on).sum().item() / total
    w = w_bin[bins] * path
    return (w * torch.abs(pred * path - mu)).mean()


def make_inputs(preset, hw):
    g = torch.Generator().manual_seed(1234)
    if preset.startswith("wayfast"):
        rgb = torch.randn(2, 3, *hw, generator=g)
        depth = torch.randn(2, 1, *hw, generator=g)
        path = (torch.rand(2, 1, *hw, generator=g) < 0.3).float()
        mu = torch.rand(2, 1, *hw, generator=g) * path
        return {"rgb": rgb, "depth": depth, "mu": mu, "path": path}
    image = torch.rand(2, 3, *hw, generator=g) * 2 - 1
    actions = torch.rand(2, 8, 2, generator=g) * 2 - 1
    label = (torch.rand(2, 8, generator=g) < 0.2).float().cummax(1).values
    mask = torch.ones(2, 8)
    mask[1, 6:] = 0.0  # Episode 1 ends after step 5.
    return {"image": image, "actions": actions, "label": label, "mask": mask}


def forward_loss(preset, model, x):
    if preset.startswith("wayfast"):
        out = model(x["rgb"], x["depth"])
        return out, wayfast_loss(out, x["mu"], x["path"])
    out = model(x["image"], x["actions"])
    per = F.binary_cross_entropy_with_logits(out, x["label"], reduction="none")
    return out, (per * x["mask"]).sum() / x["mask"].sum()


def golden(tm, preset, out_dir):
    torch.manual_seed(0)
    model, hw = tm.PRESETS[preset]()
    state = model.state_dict()
    layout = [[n, list(t.shape), "I64" if t.dtype == torch.int64 else "F32"]
              for n, t in state.items()]
    model.load_state_dict(golden_weights(state), strict=False)
    x = make_inputs(preset, hw)
    model.train()
    out, loss = forward_loss(preset, model, x)
    loss.backward()
    params = dict(model.named_parameters())
    names = [n for n in state if not n.endswith("num_batches_tracked")]
    proj, absum = [], []
    for k, name in enumerate(names):
        if name not in params:
            continue
        g = params[name].grad.detach().double().flatten()
        r = torch.from_numpy(hash_uniform(5000 + k, g.numel())).double()
        proj.append((g * r).sum().item())
        absum.append(g.abs().sum().item())
    opt = torch.optim.Adam(model.parameters(), lr=1e-3, weight_decay=1e-5)
    opt.step()
    model.eval()
    with torch.no_grad():
        after, _ = forward_loss(preset, model, x)
    tensors = dict(x)
    tensors["output"] = out
    tensors["loss"] = loss.detach().reshape(1)
    tensors["grad_proj"] = torch.tensor(proj, dtype=torch.float32)
    tensors["grad_abs"] = torch.tensor(absum, dtype=torch.float32)
    tensors["output_after_step"] = after
    path = os.path.join(out_dir, f"golden_{preset.replace('-', '_')}.safetensors")
    write_safetensors(path, tensors, {"preset": preset, "layout": json.dumps(layout),
                                      "torch": torch.__version__})
    print(f"{path}: loss {loss.item():.6f}, {len(proj)} parameter tensors")


def check_export(tm, preset, path):
    model, hw = tm.PRESETS[preset]()
    model.load_state_dict(read_safetensors(path), strict=True)
    model.eval()
    x = make_inputs(preset, hw)
    with torch.no_grad():
        out, _ = forward_loss(preset, model, x)
    print(f"{path}: loaded strictly into {preset}; eval output sum {out.double().sum().item():.6f}")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--peer", default="/work/shared/peer")
    ap.add_argument("--out", default=here)
    ap.add_argument("--check-export")
    ap.add_argument("--preset", default="wayfast-lite")
    a = ap.parse_args()
    sys.path.insert(0, a.peer)
    import torch_models as tm  # noqa: E402
    torch.set_num_threads(1)
    if a.check_export:
        check_export(tm, a.preset, a.check_export)
        return
    for preset in ("wayfast-lite", "badgr-lite"):
        golden(tm, preset, a.out)


if __name__ == "__main__":
    sys.exit(main())
