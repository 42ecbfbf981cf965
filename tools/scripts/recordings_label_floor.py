#!/usr/bin/env python3
"""Where imported labels and the simulator's disagree on the validation rows, in units of
the validation loss (docs/recordings.md).

For each robot of a recordings study (tools/scripts/recordings_study.sh OUT), on the rows
the experiment validates on (OUT/compare-ID.json: mixed.validation_row_indices),
with WayFAST's loss as common/nn/losses.h computes it (mean over all pixels of
w * |pred * path - mu|, w = w_bin[bin of mu, width 0.2] on the truth's path), with the
weights w_bin the experiments were scored with (OUT/exp-truth-S.json score_loss_weights:
0.1 / density of mu over the truth fleet's training path pixels, as the WayFAST
reference computes its weights):
  obstacle  the loss a model that learnt the imported labels perfectly has on the truth's
            mu = 0 pixels (the obstacle zeros the simulator paints, tools/sim/labels.h):
            it predicts the imported mu there (where the import paints nothing, the mean
            imported mu of the row): a floor no import can lower, since no motion
            estimate sees an obstacle the robot did not push against;
  ground    the same on the truth's other path pixels that the import also paints (its
            estimator's error), and the share of the truth's path it does not paint.
Usage: recordings_label_floor.py OUT   (standard library only)
"""
import glob
import json
import os
import struct
import sys
import zlib


def read_grey_png(path):
    """An 8-bit greyscale, non-interlaced PNG (what DatasetWriter writes): its pixels,
    row-major, as a list of ints."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour == 0 and interlace == 0, (path, depth, colour)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width + 1
    out, prev = [], [0] * width
    for y in range(height):
        f, line = raw[y * stride], raw[y * stride + 1:(y + 1) * stride]
        row = [0] * width
        for x in range(width):
            a = row[x - 1] if x else 0
            b, c = prev[x], (prev[x - 1] if x else 0)
            if f == 0: p = 0
            elif f == 1: p = a
            elif f == 2: p = b
            elif f == 3: p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            row[x] = (line[x] + p) & 255
        out.extend(row)
        prev = row
    return out


def labels(folder, row):
    """(path mask, mu in [0, 1]) of data.csv's row `row` (columns color,depth,path,mu,...)."""
    line = open(os.path.join(folder, "data.csv")).read().split("\n")[1 + row].split(",")
    return ([v > 127 for v in read_grey_png(os.path.join(folder, line[2]))],
            [v / 255.0 for v in read_grey_png(os.path.join(folder, line[3]))])


def robot_floor(robot_dir, val, w_bin):
    truth = [labels(robot_dir + "/truth", r) for r in val]
    imp = [labels(robot_dir + "/imported", r) for r in val]
    total = sum(on for path, _ in truth for on in path)
    obstacle = obstacle_loss = ground_loss = ground = unpainted = pixels = 0
    for (path, mu), (ipath, imu) in zip(truth, imp):
        painted = [m for on, m in zip(ipath, imu) if on]
        row_mean = sum(painted) / len(painted) if painted else 0.0
        pixels += len(path)
        for on, m, ion, im in zip(path, mu, ipath, imu):
            if not on:
                continue
            w = w_bin[min(4, max(0, int(m / 0.2)))]
            if m == 0:
                obstacle += 1
                obstacle_loss += w * (im if ion else row_mean)
            else:
                ground += 1
                if ion:
                    ground_loss += w * abs(im - m)
                else:
                    unpainted += 1
    return {"validation_rows": len(val),
            "obstacle_share_of_path": obstacle / max(1, total),
            "obstacle_floor": obstacle_loss / pixels,
            "ground_error": ground_loss / pixels,
            "ground_unpainted_share": unpainted / max(1, ground)}


def main():
    out = sys.argv[1]
    runs = sorted(glob.glob(os.path.join(out, "exp-truth-*.json")))
    if not runs:
        sys.exit("recordings_label_floor: no %s/exp-truth-*.json to take the loss weights from" % out)
    w_bin = json.load(open(runs[0]))["score_loss_weights"]
    print("w_bin (from %s): %s\n" % (os.path.basename(runs[0]), ", ".join("%.4g" % w for w in w_bin)))
    print("| robot | validation rows | obstacle share of the truth's path | obstacle floor | "
          "ground error (both paint) | ground the import leaves unpainted |")
    print("|---|---|---|---|---|---|")
    floors, grounds = [], []
    for d in sorted(glob.glob(os.path.join(out, "fleet", "raw", "robot-*"))):
        compare = os.path.join(out, "compare-%s.json" % os.path.basename(d))
        f = robot_floor(d, json.load(open(compare))["mixed"]["validation_row_indices"], w_bin)
        floors.append(f["obstacle_floor"]); grounds.append(f["ground_error"])
        print("| %s | %d | %.3f | %.4f | %.4f | %.3f |" % (
            os.path.basename(d), f["validation_rows"], f["obstacle_share_of_path"],
            f["obstacle_floor"], f["ground_error"], f["ground_unpainted_share"]))
    print("| mean (as avg_val_loss averages robots) | | | %.4f | %.4f | |" % (
        sum(floors) / len(floors), sum(grounds) / len(grounds)))


if __name__ == "__main__":
    main()
