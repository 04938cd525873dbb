#!/usr/bin/env python3
"""Trains groundseg's integer CNN: floor or obstacle for each 4x4 cell of a
front image, from the grids `groundseg cnn-data` writes.

    python3 tools/train_cnn.py --data DIR[,DIR2,...] --out MODEL.json \
        [--test DIR] [--epochs N] [--seed S] [--threads T] [--augment LIST]
    python3 tools/train_cnn.py --check MODEL.json --data DIR [--dump-logits FILE]

The network (ARCH below) has int8 weights, i32 biases and accumulators and
0..255 activations; the Rust engine (CPU twin and WGSL kernel) runs exactly
the integer arithmetic of `int_forward`. Training has two phases:

1. float: the same topology with batch norm, ReLU, inputs scaled by 1/255;
2. quantisation-aware: batch norm folded, per-channel activation scales
   and one power-of-two shift a layer chosen by calibration, then the
   float weights fine-tuned through a forward that computes the integer
   network exactly (rounded weights and biases, the rounding shift and the
   0..255 clamp, gradients passed straight through the roundings).

The float32 forward of phase 2 *is* the integer forward: every weight,
bias, activation and partial sum is an integer below 2^24 in magnitude
(the bias is clamped so that |b| + 255·Σ|w| < 2^24), so float32 adds no
rounding, and the division by 2^shift and the floor are exact. The trainer
checks this against the numpy int64 forward before writing the file.

--check loads a model file, verifies its bounds and runs the numpy int64
forward (the reference the Rust side is compared with) over a data set.
"""
import argparse
import json
import math
import os
import shlex
import sys
import time

import numpy as np

# OpenMP threads that spin while they wait make a run many times slower
# when another process holds a core (the development machine's 2 cores are
# shared); waiting passively costs little when they are free.
os.environ.setdefault('OMP_WAIT_POLICY', 'PASSIVE')

# The fixed architecture: (inputs as [(from, upsampled)], out, kernel,
# stride, relu). `from` 0 is the input grid, l the output of layer l.
ARCH = [
    ([(0, False)], 16, 3, 1, True),             # c1: grid G
    ([(1, False)], 24, 3, 2, True),             # c2: ceil(G/2)
    ([(2, False)], 32, 3, 2, True),             # c3: ceil(G/4)
    ([(3, False)], 32, 3, 1, True),             # c4
    ([(4, True), (2, False)], 16, 3, 1, True),  # c5: size of c2
    ([(5, True), (1, False)], 16, 3, 1, True),  # c6: size of c1
    ([(6, False)], 1, 1, 1, False),             # c7: the logit
]
CHANNELS = 6        # R, G, B cell means; the same relative to the bottom camera
CELL = 4
ACC_LIMIT = 1 << 29     # a sanity bound on |b| + 255·Σ|w| (the engine's limits keep it below 2^26)
EXACT_LIMIT = 1 << 24   # this trainer's tighter bound: float32 stays exact
BIAS_LIMIT = 1 << 24    # |b| < 2^24
THRESHOLD_LIMIT = 1 << 29  # |threshold| < 2^29 (the engine's mask counts 2^30 − logit)
MAX_LAYERS, MAX_OUT, MAX_LEVEL = 16, 64, 8  # the engine's limits
CALIB_PERCENTILE = 99.9  # of a channel's activations, mapped to 255
CALIB_FRAMES = 24
BATCH = 4
DEFAULT_EPOCHS = 100
QAT_SHARE = 1 / 3        # of the epochs, the last ones, are quantisation-aware
FLOAT_LR = 3e-3
QAT_LR = 5e-4


# --------------------------------------------------------------------------
# Data

class Frame:
    """One frame: its input grid and, per cell, the counts of labelled
    floor and obstacle pixels (the full-resolution label folded to cells)."""

    def __init__(self, name, x, floor, obstacle):
        self.name = name
        self.x = x                  # uint8 (6, gh, gw)
        self.floor = floor          # float64 (gh, gw): pixels labelled 255
        self.obstacle = obstacle    # float64 (gh, gw): pixels labelled 0


def cell_counts(label, gh, gw, cell=4):
    """Labelled floor (255) and obstacle (0) pixels of each cell; cells at
    the right and bottom edges may be partial (pixels outside count as
    neither)."""
    h, w = label.shape
    full = np.ones((gh * cell, gw * cell), np.uint8)  # 1: ignored
    full[:h, :w] = label
    cells = full.reshape(gh, cell, gw, cell)
    return ((cells == 255).sum((1, 3)).astype(np.float64),
            (cells == 0).sum((1, 3)).astype(np.float64))


def load_dir(d):
    with open(os.path.join(d, 'index.json')) as f:
        index = json.load(f)
    if index.get('format') != 'groundseg-cnn-data' or index.get('version') != 1:
        sys.exit(f'{d}: not a groundseg-cnn-data version 1 index')
    if index.get('cell') != CELL or index.get('channels') != CHANNELS:
        sys.exit(f'{d}: cell {index.get("cell")}, channels {index.get("channels")}; '
                 f'this trainer wants {CELL} and {CHANNELS}')
    frames = []
    for fr in index['frames']:
        w, h, gw, gh = fr['width'], fr['height'], fr['grid_width'], fr['grid_height']
        # The engine's cell side: 4 at 640 wide, max(1, w // 160) elsewhere.
        cell = fr.get('cell', CELL)
        if cell != max(1, w // 160) or gw != -(-w // cell) or gh != -(-h // cell):
            sys.exit(f'{d}: {fr["name"]}: grid {gw}x{gh} for a {w}x{h} frame')
        x = np.fromfile(os.path.join(d, fr['input']), np.uint8)
        label = np.fromfile(os.path.join(d, fr['label']), np.uint8)
        if x.size != CHANNELS * gh * gw or label.size != h * w:
            sys.exit(f'{d}: {fr["name"]}: input or label of the wrong size')
        floor, obstacle = cell_counts(label.reshape(h, w), gh, gw, cell)
        frames.append(Frame(fr['name'], x.reshape(CHANNELS, gh, gw), floor, obstacle))
    if not frames:
        sys.exit(f'{d}: no frames')
    return frames


def load_dirs(spec):
    dirs = [d for d in spec.split(',') if d]
    per_dir = [load_dir(d) for d in dirs]
    return dirs, per_dir, [f for fs in per_dir for f in fs]


# --------------------------------------------------------------------------
# Metrics over labelled full-resolution pixels: a cell's verdict holds for
# all its pixels, so the per-cell counts are enough.

def scores(frames, logits, threshold):
    tp = fn = fp = tn = 0.0
    for fr, z in zip(frames, logits):
        floor = z >= threshold
        tp += fr.floor[floor].sum()
        fn += fr.floor[~floor].sum()
        fp += fr.obstacle[floor].sum()
        tn += fr.obstacle[~floor].sum()
    return confusion_scores(tp, fn, fp, tn)


def confusion_scores(tp, fn, fp, tn):
    f, o = tp + fn, fp + tn
    return {'pixel': (tp + tn) / max(1.0, f + o),
            'balanced': 0.5 * (tp / max(1.0, f) + tn / max(1.0, o)),
            'floor_iou': tp / max(1.0, tp + fp + fn),
            'floor_pixels': int(f), 'obstacle_pixels': int(o)}


def best_threshold(frames, logits):
    """The integer threshold (floor iff logit >= threshold) with the best
    balanced accuracy; of the interval of equally good thresholds between
    two neighbouring logit values, its middle."""
    z = np.concatenate([l.ravel() for l in logits]).astype(np.int64)
    f = np.concatenate([fr.floor.ravel() for fr in frames])
    o = np.concatenate([fr.obstacle.ravel() for fr in frames])
    keep = f + o > 0
    values, inv = np.unique(z[keep], return_inverse=True)
    fv = np.bincount(inv, f[keep], len(values))
    ov = np.bincount(inv, o[keep], len(values))
    # threshold values[i]: floor pixels at or above it, obstacles below it
    tp = fv[::-1].cumsum()[::-1]
    tn = ov.cumsum() - ov
    bal = 0.5 * (tp / max(1.0, fv.sum()) + tn / max(1.0, ov.sum()))
    i = int(np.argmax(bal))
    if i == 0:
        return int(values[0])
    return int((values[i - 1] + values[i]) // 2 + 1)  # in (values[i-1], values[i]]


# --------------------------------------------------------------------------
# The integer forward in numpy (int64), the reference for the Rust engine.

def layer_input_np(acts, inputs):
    """The concatenation of a layer's sources, upsampled ones x2 nearest and
    cropped to the layer's input size."""
    plain = [acts[s['from']] for s in inputs if not s['up']]
    if plain:
        hi, wi = plain[0].shape[1:]
    else:
        hi, wi = (2 * n for n in acts[inputs[0]['from']].shape[1:])
    parts = []
    for s in inputs:
        a = acts[s['from']]
        if s['up']:
            if a.shape[1:] != (-(-hi // 2), -(-wi // 2)):
                raise ValueError(f'upsampled source {s["from"]} is {a.shape[1:]}, not half of {(hi, wi)}')
            a = a.repeat(2, axis=1).repeat(2, axis=2)[:, :hi, :wi]
        elif a.shape[1:] != (hi, wi):
            raise ValueError(f'source {s["from"]} is {a.shape[1:]}, not {(hi, wi)}')
        parts.append(a)
    return np.concatenate(parts, 0)


def int_forward(model, x):
    """The logits (int64 (gh, gw)) of one input grid (6, gh, gw)."""
    acts = [x.astype(np.int64)]
    for layer in model['layers']:
        inp = layer_input_np(acts, layer['inputs'])
        k, s = layer['kernel'], layer['stride']
        pad = (k - 1) // 2
        cin, hi, wi = inp.shape
        ho, wo = -(-hi // s), -(-wi // s)
        padded = np.zeros((cin, hi + 2 * pad, wi + 2 * pad), np.int64)
        padded[:, pad:pad + hi, pad:pad + wi] = inp
        # cols[c, ky, kx, y, x] = in_c(s·x + kx − pad, s·y + ky − pad)
        cols = np.empty((cin, k, k, ho, wo), np.int64)
        for ky in range(k):
            for kx in range(k):
                cols[:, ky, kx] = padded[:, ky:ky + s * (ho - 1) + 1:s, kx:kx + s * (wo - 1) + 1:s]
        w = np.asarray(layer['w'], np.int64).reshape(layer['out'], cin * k * k)
        b = np.asarray(layer['b'], np.int64)
        acc = w @ cols.reshape(cin * k * k, ho * wo) + b[:, None]
        assert np.abs(acc).max(initial=0) < 1 << 31, 'accumulator overflows i32'
        acc = acc.reshape(layer['out'], ho, wo)
        if layer['relu']:
            sh = layer['shift']
            if sh > 0:
                acc = (acc + (1 << (sh - 1))) >> sh
            acc = np.clip(acc, 0, 255)
        acts.append(acc)
    return acts[-1][0]


def is_int(v):
    return isinstance(v, int) and not isinstance(v, bool)


def validate(model):
    """Refuses (ValueError) a model file the engine would refuse: the bounds
    of the trainer's brief and the engine's own limits (src/learn/cnn.rs:
    1..=16 layers, 1 or 2 sources, out 1..=64, kernel 1 or 3, |threshold| <
    2^29, and the geometry by levels: a layer's plain sources share its
    input level L, its upsampled ones are at L + 1, stride 2 outputs at
    L + 1, the logit at level 0)."""
    def need(ok, what):
        if not ok:
            raise ValueError(what)
    need(isinstance(model, dict) and model.get('format') == 'groundseg-cnn' and model.get('version') == 1,
         'not a groundseg-cnn version 1 model')
    need(model.get('cell') == CELL, f'cell must be {CELL}')
    need(model.get('input') == 'rgb+bottom-relative', 'input must be "rgb+bottom-relative"')
    need(is_int(model.get('threshold')) and abs(model['threshold']) < THRESHOLD_LIMIT,
         'threshold must be an int with |threshold| < 2^29')
    layers = model.get('layers')
    need(isinstance(layers, list) and 1 <= len(layers) <= MAX_LAYERS, f'layers: 1..={MAX_LAYERS} expected')
    outputs = [(0, CHANNELS)]  # (level, channels) of the input and each layer
    for l, layer in enumerate(layers, 1):
        where = f'layer {l}: '
        need(isinstance(layer, dict), where + 'not an object')
        inputs = layer.get('inputs')
        need(isinstance(inputs, list) and 1 <= len(inputs) <= 2, where + '1 or 2 inputs expected')
        for s in inputs:
            need(isinstance(s, dict) and is_int(s.get('from')) and 0 <= s['from'] < l
                 and isinstance(s.get('up'), bool),
                 where + 'an input must be {"from": 0 or an earlier layer, "up": bool}')
        plain = [outputs[s['from']][0] for s in inputs if not s['up']]
        need(plain, where + 'no input without "up"')
        level = plain[0]
        for s in inputs:
            lv = outputs[s['from']][0]
            need(lv == level + s['up'], where + f'input from {s["from"]} (level {lv}'
                 + (', upsampled' if s['up'] else '') + f') does not meet the input level {level}')
        out, k, stride, relu, shift = (layer.get(n) for n in ('out', 'kernel', 'stride', 'relu', 'shift'))
        need(is_int(out) and 1 <= out <= MAX_OUT, where + f'out must be 1..={MAX_OUT}')
        need(is_int(k) and k in (1, 3), where + 'kernel must be 1 or 3')
        need(is_int(stride) and stride in (1, 2), where + 'stride must be 1 or 2')
        need(isinstance(relu, bool), where + 'relu must be a bool')
        out_level = level + (stride == 2)
        need(out_level <= MAX_LEVEL, where + f'level {out_level} is past {MAX_LEVEL}')
        last = l == len(layers)
        need(relu != last, where + ('the last layer is the logit (relu false)' if last
                                    else 'only the last layer may have relu false'))
        need(is_int(shift) and (0 <= shift <= 24 if relu else shift == 0),
             where + 'shift must be 0..=24 (0 without relu)')
        if last:
            need(out == 1 and out_level == 0, where + 'the logit layer must have one output at the grid\'s level')
        cin = sum(outputs[s['from']][1] for s in inputs)
        w, b = layer.get('w'), layer.get('b')
        need(isinstance(w, list) and len(w) == out * cin * k * k, where + f'w must have {out * cin * k * k} ints')
        need(isinstance(b, list) and len(b) == out, where + f'b must have {out} ints')
        need(all(is_int(v) and -127 <= v <= 127 for v in w), where + 'weights must be ints in -127..=127')
        need(all(is_int(v) and abs(v) < BIAS_LIMIT for v in b), where + 'biases must be ints with |b| < 2^24')
        wa = np.abs(np.asarray(w, np.int64)).reshape(out, -1).sum(1)
        bound = np.abs(np.asarray(b, np.int64)) + 255 * wa
        need(bound.max() < ACC_LIMIT, where + f'|b| + 255·Σ|w| = {bound.max()} >= 2^29')
        outputs.append((out_level, out))


def check(args):
    with open(args.check) as f:
        model = json.load(f)
    try:
        validate(model)
    except ValueError as e:
        sys.exit(f'{args.check}: {e}')
    dirs, per_dir, frames = load_dirs(args.data)
    t0 = time.time()
    logits = [int_forward(model, fr.x) for fr in frames]
    if args.dump_logits:
        logits[0].astype('<i4').tofile(args.dump_logits)
        print(f'logits of {frames[0].name} ({logits[0].shape[1]}x{logits[0].shape[0]}) '
              f'written to {args.dump_logits}')
    th = model['threshold']
    if len(dirs) > 1:
        n0 = 0
        for d, fs in zip(dirs, per_dir):
            report(d, scores(fs, logits[n0:n0 + len(fs)], th), len(fs))
            n0 += len(fs)
    report(f'{args.data}', scores(frames, logits, th), len(frames))
    print(f'({time.time() - t0:.1f} s, threshold {th})')


def report(what, m, n):
    print(f'{what}: {n} frames, pixel accuracy {m["pixel"]:.4f}, balanced accuracy {m["balanced"]:.4f}, '
          f'floor IoU {m["floor_iou"]:.4f} ({m["floor_pixels"]} floor, {m["obstacle_pixels"]} obstacle pixels)')


# --------------------------------------------------------------------------
# The network in PyTorch

def torch_modules():
    import torch
    import torch.nn.functional as F
    return torch, F


def upsample2(t):
    """x2 nearest by views (deterministic backward): (N, C, H, W) -> (N, C, 2H, 2W)."""
    n, c, h, w = t.shape
    return t[:, :, :, None, :, None].expand(n, c, h, 2, w, 2).reshape(n, c, 2 * h, 2 * w)


def layer_input(acts, inputs):
    """layer_input_np for batches of tensors."""
    torch, _ = torch_modules()
    plain = [acts[f] for f, up in inputs if not up]
    hi, wi = plain[0].shape[2:] if plain else (2 * n for n in acts[inputs[0][0]].shape[2:])
    parts = []
    for f, up in inputs:
        a = acts[f]
        if up:
            assert a.shape[2:] == (-(-hi // 2), -(-wi // 2))
            a = upsample2(a)[:, :, :hi, :wi]
        parts.append(a)
    return torch.cat(parts, 1)


def in_channels(arch):
    outs = [CHANNELS] + [a[1] for a in arch]
    return [sum(outs[f] for f, _ in a[0]) for a in arch]


def make_float_net(arch):
    """Phase 1: conv (no bias) + batch norm + ReLU, and a conv with bias
    for the logit; input scaled by 1/255."""
    torch, F = torch_modules()
    nn = torch.nn

    class FloatNet(nn.Module):
        def __init__(self):
            super().__init__()
            self.convs = nn.ModuleList()
            self.norms = nn.ModuleList()
            for (inputs, out, k, stride, relu), cin in zip(arch, in_channels(arch)):
                self.convs.append(nn.Conv2d(cin, out, k, stride, k // 2, bias=not relu))
                self.norms.append(nn.BatchNorm2d(out) if relu else nn.Identity())

        def forward(self, x, keep=False):
            acts = [x / 255.0]
            for (inputs, _, _, _, relu), conv, norm in zip(arch, self.convs, self.norms):
                y = conv(layer_input(acts, inputs))
                acts.append(F.relu(norm(y)) if relu else y)
            return acts if keep else acts[-1][:, 0]

        def folded(self):
            """(weight, bias) a layer with batch norm (eval) folded in."""
            out = []
            for conv, norm in zip(self.convs, self.norms):
                w = conv.weight.detach().double()
                if isinstance(norm, nn.BatchNorm2d):
                    g = norm.weight.detach().double() / torch.sqrt(norm.running_var.double() + norm.eps)
                    b = norm.bias.detach().double() - norm.running_mean.double() * g
                    w = w * g[:, None, None, None]
                else:
                    b = conv.bias.detach().double()
                out.append((w, b))
            return out

    return FloatNet()


def ste(v, q):
    """The value q with the gradient of v (straight-through)."""
    return q.detach() + (v - v.detach())


def make_qat_net(arch, folded, w_scale, b_scale, shifts, logit_scale):
    """Phase 2. The parameters are the folded float weights V and biases B;
    the integer weights are round(V·w_scale) in -127..=127 and the integer
    biases round(B·b_scale), |b| + 255·Σ|w| < 2^24. w_scale[o, c] =
    α_o·2^shift/α_c, α being each channel's activation scale (integer =
    α·float); for the logit layer α is logit_scale and the shift 0."""
    torch, F = torch_modules()
    nn = torch.nn

    class QatNet(nn.Module):
        def __init__(self):
            super().__init__()
            self.v = nn.ParameterList([nn.Parameter(w.float()) for w, _ in folded])
            self.bias = nn.ParameterList([nn.Parameter(b.float()) for _, b in folded])
            for l in range(len(arch)):
                self.register_buffer(f'ws{l}', w_scale[l].float())
                self.register_buffer(f'bs{l}', b_scale[l].float())
            self.clamp_()

        def scales(self, l):
            return getattr(self, f'ws{l}'), getattr(self, f'bs{l}')

        @torch.no_grad()
        def clamp_(self):
            """Keeps every weight within -127..=127 after rounding (so its
            gradient never vanishes in a clamp)."""
            for l, v in enumerate(self.v):
                lim = 127.0 / self.scales(l)[0]
                v.copy_(torch.minimum(torch.maximum(v, -lim), lim))

        def quantised(self, l):
            """The integer weights and biases of layer l, as float tensors
            with straight-through gradients: what the forward uses and the
            file holds."""
            ws, bs = self.scales(l)
            wf = self.v[l] * ws
            wq = ste(wf, torch.floor(wf + 0.5).clamp(-127, 127))
            bf = self.bias[l] * bs
            lim = (EXACT_LIMIT - 1) - 255 * wq.detach().abs().sum((1, 2, 3))
            bq = ste(bf, torch.minimum(torch.maximum(torch.floor(bf + 0.5), -lim), lim))
            return wq, bq

        def forward(self, x, keep=False):
            acts = [x]
            for l, (inputs, _, k, stride, relu) in enumerate(arch):
                wq, bq = self.quantised(l)
                acc = F.conv2d(layer_input(acts, inputs), wq, bq, stride, k // 2)
                if relu:
                    s = shifts[l]
                    if s > 0:
                        v = (acc + float(1 << (s - 1))) * (1.0 / (1 << s))
                        acc = ste(v, torch.floor(v))
                    acc = acc.clamp(0, 255)
                acts.append(acc)
            if keep:
                return acts
            return acts[-1][:, 0] / logit_scale  # in float-logit units, for the loss

        def logits(self, x):
            """The integer logits (exact, as float)."""
            return self.forward(x, keep=True)[-1][:, 0]

        def export(self, threshold, provenance):
            layers = []
            for l, (inputs, out, k, stride, relu) in enumerate(arch):
                wq, bq = (t.detach().double().numpy() for t in self.quantised(l))
                layers.append({'inputs': [{'from': f, 'up': up} for f, up in inputs],
                               'out': out, 'kernel': k, 'stride': stride, 'relu': relu,
                               'shift': shifts[l] if relu else 0,
                               'w': [int(v) for v in wq.ravel()], 'b': [int(v) for v in bq]})
            return {'format': 'groundseg-cnn', 'version': 1, 'cell': CELL,
                    'input': 'rgb+bottom-relative', 'threshold': threshold,
                    'layers': layers, 'provenance': provenance}

    return QatNet()


# --------------------------------------------------------------------------
# Calibration: from the float network to the integer one

def calibrate(net, frames, arch):
    """Per-channel activation scales α (integer = α·float, input α = 255)
    putting each channel's CALIB_PERCENTILE at 255, and per layer the
    largest shift at which the integer weights V·α_o·2^shift/α_c fit in
    int8. A channel whose weights would not fit at shift 0 gets a smaller
    α; a nearly dead one is measured as 1/8 of its layer's widest."""
    torch, _ = torch_modules()
    net.eval()
    pick = np.linspace(0, len(frames) - 1, min(CALIB_FRAMES, len(frames))).round().astype(int)
    values = [[] for _ in arch]
    with torch.no_grad():
        for i in sorted(set(pick)):
            acts = net(torch.from_numpy(frames[i].x[None].astype(np.float32)), keep=True)
            for l in range(len(arch)):
                a = acts[l + 1][0]
                values[l].append(a.reshape(a.shape[0], -1).double().numpy())
    folded = net.folded()
    alphas = [np.full(CHANNELS, 255.0)]
    w_scale, b_scale, shifts = [], [], []
    logit_scale = 1.0
    for l, (inputs, out, k, stride, relu) in enumerate(arch):
        v = folded[l][0].numpy()
        a_in = np.concatenate([alphas[f] for f, _ in inputs])
        if relu:
            p = np.percentile(np.concatenate(values[l], 1), CALIB_PERCENTILE, axis=1)
            p = np.maximum(p, max(p.max(), 1e-6) / 8)
            alpha = 255.0 / p
            g = np.abs(v).max((2, 3)) * alpha[:, None] / a_in[None, :]  # |gain| (o, c)
            shift = int(np.clip(math.floor(math.log2(127.0 / max(g.max(), 1e-30))), 0, 24))
            over = g.max(1) * 2 ** shift
            alpha = alpha * np.minimum(1.0, 127.0 / over)  # only where shift 0 is too large
        else:
            g = np.abs(v).max((0, 2, 3)) / a_in
            logit_scale = 127.0 / max(g.max(), 1e-30)
            alpha, shift = np.array([logit_scale]), 0
        alphas.append(alpha)
        shifts.append(shift)
        w_scale.append(torch.from_numpy(alpha[:, None, None, None] * 2.0 ** shift / a_in[None, :, None, None]))
        b_scale.append(torch.from_numpy(alpha * 2.0 ** shift))
    return folded, w_scale, b_scale, shifts, logit_scale


# --------------------------------------------------------------------------
# Training

def by_size(frames):
    groups = {}
    for i, fr in enumerate(frames):
        groups.setdefault(fr.x.shape, []).append(i)
    return groups


def batches(frames, rng):
    """Batches of up to BATCH frames of one grid size, in random order."""
    groups = by_size(frames)
    out = []
    for shape in sorted(groups):
        idx = rng.permutation(groups[shape])
        out += [idx[j:j + BATCH] for j in range(0, len(idx), BATCH)]
    return [out[j] for j in rng.permutation(len(out))]


AUGMENTS = ('wb', 'exposure', 'noise', 'blur', 'vignette', 'pitch', 'roll')


def bottom_centre(x):
    """The bottom frames' centre per channel, recovered from a grid: the
    relative channels are clamp(128 + mean − centre), so centre = mean −
    (rel − 128) on every cell not clamped (its median; the median of the
    means where every cell is clamped, which no real frame is)."""
    out = np.empty(3)
    for c in range(3):
        d = x[c] - (x[3 + c] - 128)
        ok = (x[3 + c] > 0) & (x[3 + c] < 255)
        out[c] = np.median(d[ok]) if ok.any() else np.median(x[c])
    return out


def warp(x, f, o, rng, pitch, roll):
    """A vertical shift of up to 10 % of the grid's height (the camera
    pitched) and a roll of up to 5 degrees, by nearest cells about the
    grid's centre. Cells brought in from outside the frame repeat the edge
    in the input and carry no label (they weigh nothing in the loss)."""
    _, gh, gw = x.shape
    dy = rng.uniform(-0.1, 0.1) * gh if pitch else 0.0
    a = math.radians(rng.uniform(-5.0, 5.0)) if roll else 0.0
    yy, xx = np.mgrid[0:gh, 0:gw].astype(np.float64)
    cy, cx = (gh - 1) / 2, (gw - 1) / 2
    u, v = xx - cx, yy - cy
    sx = np.cos(a) * u + np.sin(a) * v + cx
    sy = -np.sin(a) * u + np.cos(a) * v + cy - dy
    ix, iy = np.floor(sx + 0.5).astype(np.int64), np.floor(sy + 0.5).astype(np.int64)
    inside = (ix >= 0) & (ix < gw) & (iy >= 0) & (iy < gh)
    ix, iy = ix.clip(0, gw - 1), iy.clip(0, gh - 1)
    return x[:, iy, ix], np.where(inside, f[iy, ix], 0.0), np.where(inside, o[iy, ix], 0.0)


def augment_one(x, f, o, rng, extra):
    """One frame of a batch: a horizontal flip, an exposure gain g in
    [0.7, 1.3] on both cameras and the extras named in `extra` (AUGMENTS),
    the relative channels re-derived from the changed front means and
    bottom centre as the engine derives them."""
    if rng.random() < 0.5:
        x, f, o = x[:, :, ::-1], f[:, ::-1], o[:, ::-1]
    g = rng.uniform(0.7, 1.3)
    if not extra:
        x = np.concatenate([np.floor(g * x[:3] + 0.5), np.floor(128 + g * (x[3:] - 128) + 0.5)])
        return np.clip(x, 0, 255), f, o
    if 'pitch' in extra or 'roll' in extra:
        x, f, o = warp(x, f, o, rng, 'pitch' in extra, 'roll' in extra)
    bc = bottom_centre(x)
    rgb = x[:3].copy()
    _, gh, gw = x.shape
    front, bottom = np.full(3, g), np.full(3, g)
    if 'wb' in extra:  # white balance: a gain a channel, both cameras
        wb = np.exp(rng.uniform(-0.15, 0.15, 3))
        front, bottom = front * wb, bottom * wb
    if 'exposure' in extra:  # the bottom camera's own white balance and exposure
        bottom = bottom * np.exp(rng.uniform(-0.05, 0.05, 3))
        bottom = bottom * np.exp(rng.uniform(-0.2, 0.2))
    if 'blur' in extra and rng.random() < 0.3:  # a 3x3 binomial blur of the cell means
        pad = np.pad(rgb, ((0, 0), (1, 1), (1, 1)), mode='edge')
        k = np.array([1.0, 2.0, 1.0]) / 4
        rows = k[0] * pad[:, :-2] + k[1] * pad[:, 1:-1] + k[2] * pad[:, 2:]
        rgb = k[0] * rows[:, :, :-2] + k[1] * rows[:, :, 1:-1] + k[2] * rows[:, :, 2:]
    rgb = rgb * front[:, None, None]
    if 'vignette' in extra:  # 1 − v·r², r = 1 at the corners
        yy, xx = np.mgrid[0:gh, 0:gw]
        r2 = (((xx - (gw - 1) / 2) / (gw / 2)) ** 2 + ((yy - (gh - 1) / 2) / (gh / 2)) ** 2) / 2
        rgb = rgb * (1 - rng.uniform(0, 0.35) * r2)[None]
    if 'noise' in extra:
        rgb = rgb + rng.normal(0, rng.uniform(0, 4.0), rgb.shape)
    rgb = np.clip(np.floor(rgb + 0.5), 0, 255)
    bc = np.floor(bc * bottom + 0.5)
    rel = np.clip(128 + rgb - bc[:, None, None], 0, 255)
    return np.concatenate([rgb, rel]), f, o


def augment(frames, idx, rng, extra=()):
    """A batch of augmented frames (augment_one)."""
    xs, fs, obs = [], [], []
    for i in idx:
        fr = frames[i]
        x, f, o = augment_one(fr.x.astype(np.float64), fr.floor, fr.obstacle, rng, extra)
        xs.append(x)
        fs.append(f)
        obs.append(o)
    torch, _ = torch_modules()
    t = lambda a: torch.from_numpy(np.ascontiguousarray(np.stack(a), np.float32))
    return t(xs), t(fs), t(obs)


def run_phase(name, net, frames, epochs, lr, pos_weight, rng, first_epoch, total_epochs, after_step=None,
              extra=()):
    """Adam (cosine-decayed learning rate) on the class-balanced soft BCE:
    per cell, pos_weight·floor·softplus(−z) + obstacle·softplus(z), over
    the batch's weight pos_weight·floor + obstacle."""
    torch, F = torch_modules()
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    steps = epochs * sum(math.ceil(len(g) / BATCH) for g in by_size(frames).values())
    step = 0
    for e in range(epochs):
        net.train()
        t0 = time.time()
        loss_sum = weight_sum = 0.0
        conf = np.zeros(4)  # tp, fn, fp, tn
        for idx in batches(frames, rng):
            x, f, o = augment(frames, idx, rng, extra)
            for group in opt.param_groups:
                group['lr'] = lr * 0.5 * (1 + math.cos(math.pi * step / steps))
            z = net(x)
            w = pos_weight * f + o
            loss = (pos_weight * f * F.softplus(-z) + o * F.softplus(z)).sum() / w.sum()
            opt.zero_grad()
            loss.backward()
            opt.step()
            if after_step:
                after_step()
            step += 1
            with torch.no_grad():
                floor = z >= 0
                conf += [f[floor].sum(), f[~floor].sum(), o[floor].sum(), o[~floor].sum()]
                loss_sum += loss.item() * w.sum().item()
                weight_sum += w.sum().item()
        m = confusion_scores(*conf)
        print(f'epoch {first_epoch + e}/{total_epochs} {name}: loss {loss_sum / weight_sum:.4f}, '
              f'train balanced accuracy {m["balanced"]:.4f} (augmented, logit >= 0), '
              f'{time.time() - t0:.1f} s', flush=True)


def train(args):
    torch, _ = torch_modules()
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    torch.use_deterministic_algorithms(True)
    # Filling fresh tensors with NaN (a debugging aid of deterministic mode)
    # costs a fifth of the time and changes no result.
    torch.utils.deterministic.fill_uninitialized_memory = False
    rng = np.random.default_rng(args.seed)
    t_start = time.time()

    extra = tuple(a for a in (args.augment or '').split(',') if a)
    for a in extra:
        if a not in AUGMENTS:
            sys.exit(f'--augment: {a!r} is none of {",".join(AUGMENTS)}')
    dirs, per_dir, frames = load_dirs(args.data)
    floor = sum(fr.floor.sum() for fr in frames)
    obstacle = sum(fr.obstacle.sum() for fr in frames)
    if floor == 0 or obstacle == 0:
        sys.exit('the training data need both floor and obstacle pixels')
    pos_weight = obstacle / floor
    print(f'{len(frames)} frames from {", ".join(f"{d} ({len(fs)})" for d, fs in zip(dirs, per_dir))}; '
          f'{int(floor)} floor, {int(obstacle)} obstacle pixels; pos_weight {pos_weight:.3f}', flush=True)

    qat_epochs = max(1, round(args.epochs * QAT_SHARE)) if args.epochs > 1 else 0
    float_epochs = args.epochs - qat_epochs
    if float_epochs < 1:
        sys.exit('--epochs must be at least 1')

    fnet = make_float_net(ARCH)
    run_phase('float', fnet, frames, float_epochs, FLOAT_LR, pos_weight, rng, 1, args.epochs, extra=extra)

    folded, w_scale, b_scale, shifts, logit_scale = calibrate(fnet, frames, ARCH)
    print(f'calibrated: shifts {shifts}, logit scale {logit_scale:.1f} per float logit unit', flush=True)
    qnet = make_qat_net(ARCH, folded, w_scale, b_scale, shifts, logit_scale)
    run_phase('quantised', qnet, frames, qat_epochs, QAT_LR, pos_weight, rng,
              float_epochs + 1, args.epochs, after_step=qnet.clamp_, extra=extra)

    # The integer logits of the (unaugmented) training frames by the numpy
    # forward, which the float32 forward of training must equal exactly.
    model = qnet.export(0, {})
    validate(model)
    qnet.eval()
    logits = []
    with torch.no_grad():
        for fr in frames:
            z = int_forward(model, fr.x)
            zt = qnet.logits(torch.from_numpy(fr.x[None].astype(np.float32)))[0].numpy()
            if not np.array_equal(z, zt):
                sys.exit(f'the training forward differs from the integer forward on {fr.name} '
                         f'({int((z != zt).sum())} cells); no model written')
            logits.append(z)
    threshold = best_threshold(frames, logits)
    m = scores(frames, logits, threshold)
    provenance = {
        'data': dirs, 'frames': len(frames), 'frames_per_dir': [len(fs) for fs in per_dir],
        'epochs': args.epochs, 'float_epochs': float_epochs, 'qat_epochs': qat_epochs,
        'seed': args.seed, 'threads': args.threads,
        'command': 'python3 ' + shlex.join(sys.argv), 'trainer': 'tools/train_cnn.py',
        'torch': torch.__version__, 'pos_weight': round(float(pos_weight), 6),
        'train': {k: round(v, 6) if isinstance(v, float) else v for k, v in m.items()},
    }
    if extra:
        provenance['augment'] = ['flip', 'gain'] + list(extra)
    model = qnet.export(threshold, provenance)
    validate(model)
    write_model(model, args.out)
    report('train (integer network)', m, len(frames))
    print(f'threshold {threshold}; {time.time() - t_start:.0f} s; written to {args.out}')
    if args.test:
        _, _, tframes = load_dirs(args.test)
        tl = [int_forward(model, fr.x) for fr in tframes]
        report(f'test {args.test}', scores(tframes, tl, threshold), len(tframes))


def write_model(model, path):
    """JSON, one layer a line, no spaces inside the lists."""
    compact = lambda v: json.dumps(v, separators=(',', ':'))
    head = [f'"{k}":{compact(v)}' for k, v in model.items() if k not in ('layers', 'provenance')]
    layers = ',\n'.join(' ' + compact(layer) for layer in model['layers'])
    text = ('{' + ','.join(head) + ',\n"layers":[\n' + layers + '\n],\n"provenance":'
            + json.dumps(model['provenance'], separators=(',', ':')) + '}\n')
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, 'w') as f:
        f.write(text)


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--data', required=True, help='cnn-data directories, comma-separated')
    p.add_argument('--out', help='model file to write')
    p.add_argument('--test', help='cnn-data directories to report accuracy on after training')
    p.add_argument('--epochs', type=int, default=DEFAULT_EPOCHS,
                   help=f'epochs in all, the last third quantisation-aware (default {DEFAULT_EPOCHS})')
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--threads', type=int, default=2)
    p.add_argument('--augment', default='',
                   help='augmentations beyond flips and the exposure gain, comma-separated: '
                        + ','.join(AUGMENTS) + ' (default none)')
    p.add_argument('--check', metavar='MODEL', help='verify MODEL and report its accuracy on --data')
    p.add_argument('--dump-logits', metavar='FILE',
                   help='with --check: the first frame\'s logits, little-endian i32, row by row')
    args = p.parse_args()
    if args.check:
        check(args)
    elif args.out:
        train(args)
    else:
        p.error('give --out (train) or --check')


if __name__ == '__main__':
    main()
