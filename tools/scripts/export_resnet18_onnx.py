#!/usr/bin/python3
"""Exports a torchvision ResNet-18 without its classifier to ONNX in a form OpenCV 4.6 loads.

The embedder of fedec (`--embedder onnx:PATH`, common/embed/onnx_embedder.h) runs this file
with OpenCV's dnn module: input "input" float32 [1,3,224,224] (RGB, ImageNet-normalised per
channel), output "embedding" float32 [1,512] (the global-average-pooled trunk).

Export recipe (see MODELS.md):
  * eval mode, fixed shape 1x3x224x224, opset 11, no dynamic axes;
  * `fc` replaced by nn.Identity, then every Identity node rewritten away with the onnx
    package, since OpenCV 4.6's importer rejects them ("Node [Identity@ai.onnx] parse
    error ... inputs.size()").

The ImageNet-trained network (what the paper uses):
  1. on a machine with internet access, let torchvision fetch the weights once:
       /usr/bin/python3 -c "import torchvision; torchvision.models.resnet18(weights='IMAGENET1K_V1')"
     (they land in ~/.cache/torch/hub/checkpoints/resnet18-f37072fd.pth);
  2. copy that .pth file to the robot and run
       /usr/bin/python3 tools/scripts/export_resnet18_onnx.py \
           --weights resnet18-f37072fd.pth --out resnet18.onnx
  3. start every robot with --embedder onnx:resnet18.onnx (all robots must use the same file).

Random weights for tests (`--weights random`): every tensor is drawn from a coarse grid of
signed powers of two (and zero) scaled per tensor, so that the file is a valid, well-scaled
network whose bytes compress ~8x under git's zlib. `--golden DIR` also writes committed test
vectors: inputs_f32.bin (N x 3 x 224 x 224 float32 little-endian) and outputs_f32.bin
(N x 512 float32 little-endian, PyTorch's output for each input).
"""
import argparse
import os
import sys

import numpy as np
import onnx
import torch
import torchvision


def grid_random_(model, seed):
    """Fills every parameter and buffer with values on a coarse power-of-two grid."""
    gen = np.random.default_rng(seed)
    levels = np.array([-2.0, -1.0, -0.5, 0.0, 0.0, 0.5, 1.0, 2.0], dtype=np.float32)
    with torch.no_grad():
        for name, tensor in list(model.named_parameters()) + list(model.named_buffers()):
            if tensor.dtype != torch.float32:
                continue
            shape = tuple(tensor.shape)
            if name.endswith("running_var"):
                values = np.ones(shape, np.float32)
            elif name.endswith("running_mean") or name.endswith("bias"):
                values = 0.125 * gen.choice(levels, size=shape)
            elif tensor.dim() == 1:  # BatchNorm scale.
                values = gen.choice(np.array([0.25, 0.5], np.float32), size=shape)
            else:
                fan_in = int(np.prod(shape[1:]))
                # He scaling rounded to a power of two keeps the mantissa bits zero.
                scale = 2.0 ** np.round(np.log2(np.sqrt(2.0 / fan_in)))
                values = scale * gen.choice(levels, size=shape)
            tensor.copy_(torch.from_numpy(values.astype(np.float32)))


def build_model(weights, seed):
    model = torchvision.models.resnet18(weights=None)
    if weights == "random":
        grid_random_(model, seed)
    else:
        state = torch.load(weights, map_location="cpu")
        model.load_state_dict(state)
    model.fc = torch.nn.Identity()
    model.eval()
    return model


def remove_identity_nodes(graph):
    """Rewires every consumer of an Identity node's output to the node's input."""
    identities = [n for n in graph.node if n.op_type == "Identity"]
    graph_outputs = {o.name for o in graph.output}
    for node in identities:
        src, dst = node.input[0], node.output[0]
        if dst in graph_outputs:
            # Keep the graph output name: rename the producer's output instead.
            for other in graph.node:
                for i, name in enumerate(other.output):
                    if name == src:
                        other.output[i] = dst
                for i, name in enumerate(other.input):
                    if name == src:
                        other.input[i] = dst
        else:
            for other in graph.node:
                for i, name in enumerate(other.input):
                    if name == dst:
                        other.input[i] = src
        graph.node.remove(node)


def export(model, out_path):
    dummy = torch.zeros(1, 3, 224, 224)
    tmp_path = out_path + ".tmp"
    torch.onnx.export(model, dummy, tmp_path, opset_version=11, input_names=["input"],
                      output_names=["embedding"], do_constant_folding=True)
    proto = onnx.load(tmp_path)
    remove_identity_nodes(proto.graph)
    onnx.checker.check_model(proto)
    onnx.save(proto, out_path)
    os.remove(tmp_path)
    remaining = [n.op_type for n in proto.graph.node if n.op_type == "Identity"]
    assert not remaining, remaining


def write_golden(model, out_dir, seed, count):
    gen = np.random.default_rng(seed + 1)
    # Inputs look like normalised images: smooth colour fields plus noise, in [-2.2, 2.7].
    yy, xx = np.meshgrid(np.linspace(0, 1, 224), np.linspace(0, 1, 224), indexing="ij")
    inputs = []
    for k in range(count):
        channels = []
        for c in range(3):
            a, b, p = gen.uniform(-1, 1, 3)
            field = a * np.sin(6.0 * xx + p) + b * np.cos(5.0 * yy - p)
            channels.append(field + 0.5 * gen.standard_normal((224, 224)))
        inputs.append(np.clip(np.stack(channels), -2.1, 2.6))
    inputs = np.stack(inputs).astype(np.float32)
    with torch.no_grad():
        outputs = model(torch.from_numpy(inputs)).numpy().astype(np.float32)
    inputs.astype("<f4").tofile(os.path.join(out_dir, "inputs_f32.bin"))
    outputs.astype("<f4").tofile(os.path.join(out_dir, "outputs_f32.bin"))
    print(f"golden: {count} inputs, outputs in [{outputs.min():.4f}, {outputs.max():.4f}], "
          f"mean |y| {np.abs(outputs).mean():.4f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--weights", default="random",
                        help="'random' (grid weights for tests) or a torchvision .pth file")
    parser.add_argument("--seed", type=int, default=7, help="seed of the random weights")
    parser.add_argument("--out", required=True, help="the .onnx file to write")
    parser.add_argument("--golden", help="also write inputs/outputs test vectors here")
    parser.add_argument("--golden-count", type=int, default=2)
    args = parser.parse_args()
    torch.manual_seed(args.seed)
    model = build_model(args.weights, args.seed)
    export(model, args.out)
    print(f"wrote {args.out} ({os.path.getsize(args.out)} bytes)")
    if args.golden:
        write_golden(model, args.golden, args.seed, args.golden_count)
    return 0


if __name__ == "__main__":
    sys.exit(main())
