#!/usr/bin/python3
"""PyTorch reference for bench_learning: VIN, HVIN and AVIN-2D written in PyTorch.

The architectures follow reference/paper-spec.md and the structure of our LibTorch modules
(src/learning/networks.h): the same parameter tensors (shapes, names, count), the same K, feature
widths, level sizes and reactive policy. Each network has two forward passes over the same
parameters:

  plain     the layer-by-layer formulation of the spec: Bellman conv over [R, V] every iteration,
            the 150-channel hidden map then the 1x1 reward conv, AVIN's 300-channel fusion stack,
            inter-level padding by slicing / up-sampling. What one would write first in PyTorch.
  mirrored  the same computation as our C++ modules (networks.cpp): the reward half of the Bellman
            conv once per forward, conv -> 1x1 conv chains as one composed conv, thnn (im2col)
            convs for the 1-channel value maps, one block-diagonal conv for all AVIN levels,
            gather-based padding, a float-only max backward, channels-last for batches >= 16.
            Comparing it with C++ isolates the front end (Python vs C++), not the algorithm.

Timed, as bench_learning: the training step (batch 128, zero_grad, forward, cross-entropy weighted
by class weights, backward, RMSprop lr 1e-3 alpha 0.99 eps 1e-6, loss.item()) on
torch.set_num_threads(2), and the batch-1 forward + argmax under inference_mode on 1 thread.
Inputs are synthetic robot-centred windows (random rectangles, a one-hot goal): dense CPU kernels
do not depend on the values.

Install (Debian 12; not part of scripts/install-deps.sh):
  apt-get install -y --no-install-recommends python3-torch
Run:
  /usr/bin/python3 benchmarks/pytorch_reference.py [--sizes 32,64] [--variants plain,mirrored]
      [--steps 12] [--calls 200] [--check] [--profile]
"""
import argparse
import math
import statistics
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

A_Q = 9          # Q channels (8 moves + stay)
ACTIONS = 8
FEATURES = 150


def defaults(arch, size):
    """NetworkConfig::defaults for the three 2D networks (levels 3 below 128, 4 from 128)."""
    levels = 4 if size >= 128 else 3
    vin_k = lambda side: max(1, 5 * side // 4)
    if arch == "VIN":
        return dict(arch=arch, S=size, K=vin_k(size), levels=1)
    s = size >> (levels - 1)  # the coarsest side (HVIN) = every level's side (AVIN)
    if arch == "HVIN":
        return dict(arch=arch, S=size, K=vin_k(s), levels=levels, refine=2)
    feats = [1, 2, 6, 10][:levels]
    return dict(arch=arch, S=size, K=max(1, 3 * vin_k(s) // 2), levels=levels, s=s, feats=feats)


def bellman_kernel(out, inp):
    w = torch.empty(out, inp, 3, 3)
    nn.init.kaiming_uniform_(w, a=math.sqrt(5))  # the default Conv2d init
    return nn.Parameter(w)


def centre3x3(values, channel=0):
    r, c = values.shape[2] // 2, values.shape[3] // 2
    return values[:, channel, r - 1:r + 2, c - 1:c + 2].reshape(values.shape[0], 9)


def start_q(v, qr, transition):
    """VIN / HVIN policy input: the start cell's Q after one more Bellman update (policy_input=start_q)."""
    r, c = v.shape[2] // 2, v.shape[3] // 2
    return qr[:, :, r, c] + F.conv2d(v[:, :, r - 1:r + 2, c - 1:c + 2], transition).flatten(1)


class MaxOverDim(torch.autograd.Function):
    """amax over dim 2 with amax's gradient but a float-only mask (as networks.cpp)."""

    @staticmethod
    def forward(ctx, q):
        m = q.amax(2, keepdim=True)
        ctx.save_for_backward(q, m)
        return m.squeeze(2)

    @staticmethod
    def backward(ctx, grad):
        q, m = ctx.saved_tensors
        mask = q.eq(m).to(q.dtype)
        return mask * (grad.unsqueeze(2) / mask.sum(2, keepdim=True))


def max_over_actions(q, groups):
    v = q.view(q.shape[0], groups, A_Q, q.shape[2], q.shape[3])
    return MaxOverDim.apply(v) if q.requires_grad else v.amax(2)


def value_conv(v, w, padding):
    return torch._C._nn.thnn_conv2d(v.contiguous(), w.contiguous(), [3, 3], None, [1, 1], [padding, padding])


def composed_conv(x, first, second_weight, second_bias=None):
    """second(first(x)) for a conv followed by a 1x1 conv, as one conv (exact)."""
    w1 = first.weight
    w2 = second_weight.reshape(second_weight.shape[0], second_weight.shape[1])
    kernel = (w2 @ w1.reshape(w1.shape[0], -1)).view(w2.shape[0], w1.shape[1], w1.shape[2], w1.shape[3])
    bias = w2 @ first.bias if first.bias is not None else None
    if second_bias is not None:
        bias = second_bias if bias is None else bias + second_bias
    return F.conv2d(x, kernel, bias, padding=w1.shape[2] // 2)


class Net(nn.Module):
    variant = "plain"

    def forward(self, occ, goal):
        return self.plain(occ, goal) if self.variant == "plain" else self.mirrored(occ, goal)


class VIN(Net):
    def __init__(self, cfg):
        super().__init__()
        self.K = cfg["K"]
        self.hidden = nn.Conv2d(2, FEATURES, 3, padding=1, bias=True)
        self.reward = nn.Conv2d(FEATURES, 1, 1, bias=False)
        self.q_reward = bellman_kernel(A_Q, 1)
        self.transition = nn.Parameter(torch.zeros(A_Q, 1, 3, 3))
        self.policy = nn.Linear(A_Q, ACTIONS, bias=False)

    def plain(self, occ, goal):
        r = self.reward(self.hidden(torch.cat([occ, goal], 1)))
        w = torch.cat([self.q_reward, self.transition], 1)
        v = torch.zeros_like(r)
        for _ in range(self.K):
            v = F.conv2d(torch.cat([r, v], 1), w, padding=1).max(1, keepdim=True)[0]
        q = F.conv2d(torch.cat([r, v], 1), w, padding=1)  # the look-ahead: Q at every cell
        return self.policy(q[:, :, q.shape[2] // 2, q.shape[3] // 2])

    def mirrored(self, occ, goal):
        r = composed_conv(torch.cat([occ, goal], 1), self.hidden, self.reward.weight)
        qr = value_conv(r, self.q_reward, 1)
        v = max_over_actions(qr, 1)
        for _ in range(1, self.K):
            v = max_over_actions(qr + value_conv(v, self.transition, 1), 1)
        return self.policy(start_q(v, qr, self.transition))


class HVIN(Net):
    def __init__(self, cfg):
        super().__init__()
        self.K, self.L, self.refine = cfg["K"], cfg["levels"], cfg["refine"]
        for l in range(1, self.L + 1):
            setattr(self, f"hidden{l}", nn.Conv2d(2, FEATURES, 3, padding=1, bias=True))
            setattr(self, f"reward{l}", nn.Conv2d(FEATURES, 1, 1, bias=False))
            setattr(self, f"q_reward{l}", bellman_kernel(A_Q, 1))
            setattr(self, f"transition{l}", nn.Parameter(torch.zeros(A_Q, 1, 3, 3)))
        self.policy = nn.Linear(A_Q, ACTIONS, bias=False)

    def level(self, name, l):
        return getattr(self, f"{name}{l + 1}")

    def _run(self, occ, goal, plain):
        inputs = [torch.cat([occ, goal], 1)]
        for _ in range(1, self.L):
            inputs.append(F.avg_pool2d(inputs[-1], 2))
        v = None
        for l in range(self.L - 1, -1, -1):
            if plain:
                r = self.level("reward", l)(self.level("hidden", l)(inputs[l]))
                w = torch.cat([self.level("q_reward", l), self.level("transition", l)], 1)
                if v is None:
                    v, updates = torch.zeros_like(r), self.K
                else:
                    v, updates = F.interpolate(v, size=r.shape[2:], mode="nearest"), self.refine
                for _ in range(updates):
                    v = F.conv2d(torch.cat([r, v], 1), w, padding=1).max(1, keepdim=True)[0]
                if l == 0:
                    q = F.conv2d(torch.cat([r, v], 1), w, padding=1)
                    return self.policy(q[:, :, q.shape[2] // 2, q.shape[3] // 2])
            else:
                r = composed_conv(inputs[l], self.level("hidden", l), self.level("reward", l).weight)
                qr = value_conv(r, self.level("q_reward", l), 1)
                if v is None:
                    v, updates = max_over_actions(qr, 1), self.K - 1
                else:
                    v, updates = F.interpolate(v, size=r.shape[2:], mode="nearest"), self.refine
                for _ in range(updates):
                    v = max_over_actions(qr + value_conv(v, self.level("transition", l), 1), 1)
        return self.policy(start_q(v, qr, self.transition1))

    def plain(self, occ, goal):
        return self._run(occ, goal, True)

    def mirrored(self, occ, goal):
        return self._run(occ, goal, False)


class AVIN2D(Net):
    def __init__(self, cfg):
        super().__init__()
        self.K, self.L, self.s, self.feats = cfg["K"], cfg["levels"], cfg["s"], cfg["feats"]
        self.m = self.s // 4
        chans = lambda l: 1 if l == 1 else self.feats[l - 1]  # abstraction-map channels of level l
        for l in range(1, self.L + 1):
            if l >= 2:
                setattr(self, f"abstraction{l}", nn.Conv2d(chans(l - 1), chans(l), 3, padding=1, bias=True))
            setattr(self, f"hidden{l}", nn.Conv2d(chans(l) + 1, FEATURES, 3, padding=1, bias=True))
            if l >= 2:
                setattr(self, f"fuse{l}", nn.Conv2d(2 * FEATURES, FEATURES, 1, bias=True))
            setattr(self, f"reward{l}", nn.Conv2d(FEATURES, self.feats[l - 1], 1, bias=False))
            if l < self.L:
                setattr(self, f"down{l}", nn.Conv2d(FEATURES, FEATURES, 3, padding=1, bias=True))
            setattr(self, f"q_reward{l}", bellman_kernel(A_Q, self.feats[l - 1]))
        self.transition = nn.Parameter(torch.zeros(A_Q, 1, 3, 3))  # shared by all levels
        self.policy = nn.Linear(9, ACTIONS, bias=False)
        # mirrored: gather indices of the padded maps, as LevelPadding builds them.
        s, m, P, L = self.s, self.m, self.s + 2, self.L
        cells = s * s
        interior = lambda p, q: 1 <= p <= s and 1 <= q <= s
        coarse = lambda p, q: (m + (p - 1) // 2) * s + (m + (q - 1) // 2)  # Python // floors
        self.register_buffer("ring_index", torch.tensor(
            [cells if interior(p, q) else coarse(p, q) for p in range(P) for q in range(P)]), persistent=False)
        value = []
        for l in range(L):
            for p in range(P):
                for q in range(P):
                    if interior(p, q):
                        value.append(l * cells + (p - 1) * s + (q - 1))
                    elif l + 1 < L:
                        value.append((l + 1) * cells + coarse(p, q))
                    else:
                        value.append(L * cells)
        self.register_buffer("value_index", torch.tensor(value), persistent=False)
        block = torch.zeros(s, s, dtype=torch.bool)
        block[m:s - m, m:s - m] = True
        self.register_buffer("block", block, persistent=False)
        inner = torch.zeros(P, P, dtype=torch.bool)
        inner[1:s + 1, 1:s + 1] = True
        self.register_buffer("inner", inner, persistent=False)

    def level(self, name, l):
        return getattr(self, f"{name}{l}")

    @staticmethod
    def crop(x, side):
        lo = x.shape[2] // 2 - side // 2
        return x[:, :, lo:lo + side, lo:lo + side]

    def rewards(self, occ, goal, mirrored):
        s, m, L = self.s, self.m, self.L
        cl = mirrored and occ.shape[0] >= 16
        layout = (lambda t: t.contiguous(memory_format=torch.channels_last)) if cl else (lambda t: t)
        out, x, g, pooled = [], occ, goal, None
        for l in range(1, L + 1):
            if l >= 2:
                x = F.max_pool2d(self.level("abstraction", l)(x), 2)
                g = F.max_pool2d(g, 2)
            inp = layout(torch.cat([self.crop(x, s), self.crop(g, s)], 1))
            if l == 1:
                h = self.hidden1(inp)
            elif mirrored:
                fuse = self.level("fuse", l)
                h = (composed_conv(inp, self.level("hidden", l), fuse.weight[:, :FEATURES], fuse.bias) +
                     F.pad(F.conv2d(pooled, fuse.weight[:, FEATURES:]), (m, m, m, m)))
            else:
                h = self.level("fuse", l)(torch.cat([self.level("hidden", l)(inp), F.pad(pooled, (m, m, m, m))], 1))
            out.append(self.level("reward", l)(h))
            if l < L:
                pooled = F.max_pool2d(self.level("down", l)(layout(h)), 2)
        return out

    # plain: the inter-level maps by slicing and nearest up-sampling
    def ring(self, coarse):
        """[B, C, s, s] of level l+1 -> [B, C, s+2, s+2]: padded index p reads coarse row m + floor((p-1)/2)."""
        s, m = self.s, self.m
        window = coarse[:, :, m - 1:s - m + 1, m - 1:s - m + 1]          # rows m-1 .. s-m
        up = F.interpolate(window, scale_factor=2, mode="nearest")        # index u -> row m-1 + u//2
        return up[:, :, 1:s + 3, 1:s + 3]                                 # p = u - 1

    def plain(self, occ, goal):
        s, m, L, B = self.s, self.m, self.L, occ.shape[0]
        R = self.rewards(occ, goal, False)
        padded_r = []
        for l in range(L):
            framed = F.pad(R[l], (1, 1, 1, 1))
            if l + 1 < L:
                framed = torch.where(self.inner, framed, self.ring(R[l + 1].mean(1, keepdim=True)))
            padded_r.append(framed)
        v = [torch.zeros(B, 1, s, s) for _ in range(L)]
        for k in range(self.K):
            if k:
                for l in range(1, L):  # fine -> coarse, from Level-1 up
                    v[l] = torch.where(self.block, F.pad(F.max_pool2d(v[l - 1], 2), (m, m, m, m)), v[l])
            new = []
            for l in range(L):
                pv = F.pad(v[l], (1, 1, 1, 1))
                if l + 1 < L:
                    pv = torch.where(self.inner, pv, self.ring(v[l + 1]))
                w = torch.cat([self.level("q_reward", l + 1), self.transition], 1)
                new.append(F.conv2d(torch.cat([padded_r[l], pv], 1), w).max(1, keepdim=True)[0])
            v = new
        return self.policy(centre3x3(v[0]))

    def mirrored(self, occ, goal):
        s, m, L, B, P = self.s, self.m, self.L, occ.shape[0], self.s + 2
        R = self.rewards(occ, goal, True)
        qr = []
        for l in range(L):
            framed = F.pad(R[l], (1, 1, 1, 1))
            if l + 1 < L:
                mean = F.pad(R[l + 1].mean(1).reshape(B, s * s), (0, 1))
                framed = framed + mean.index_select(1, self.ring_index).view(B, 1, P, P)
            qr.append(value_conv(framed, self.level("q_reward", l + 1), 0))
        qr = torch.cat(qr, 1)
        v = max_over_actions(qr, L)
        eye = torch.eye(L).view(L, 1, L, 1, 1)
        transition = (self.transition.view(1, A_Q, 1, 3, 3) * eye).view(L * A_Q, L, 3, 3)
        zero = torch.zeros(B, 1)
        for _ in range(1, self.K):
            levels = [v[:, 0:1]]
            for l in range(1, L):
                pooled = F.pad(F.max_pool2d(levels[-1], 2), (m, m, m, m))
                levels.append(torch.where(self.block, pooled, v[:, l:l + 1]))
            flat = torch.cat([t.reshape(B, -1) for t in levels] + [zero], 1)
            pv = flat.index_select(1, self.value_index).view(B, L, P, P)
            v = max_over_actions(qr + value_conv(pv, transition, 0), L)
        return self.policy(centre3x3(v, 0))


def make(arch, size):
    cfg = defaults(arch, size)
    return {"VIN": VIN, "HVIN": HVIN, "AVIN2D": AVIN2D}[arch](cfg), cfg


def windows(batch, size, gen):
    """Synthetic robot-centred windows: random rectangles, free centre, a one-hot goal."""
    occ = torch.zeros(batch, 1, size, size)
    for b in range(batch):
        for _ in range(size // 4):
            x, y = torch.randint(0, size - 2, (2,), generator=gen).tolist()
            w, h = torch.randint(1, max(2, size // 6), (2,), generator=gen).tolist()
            occ[b, 0, y:y + h, x:x + w] = 1
        occ[b, 0, size // 2, size // 2] = 0
    goal = torch.zeros(batch, 1, size, size)
    idx = torch.randint(0, size * size, (batch,), generator=gen)
    goal.view(batch, -1)[torch.arange(batch), idx] = 1
    labels = torch.randint(0, ACTIONS, (batch,), generator=gen)
    return occ, goal, labels


def time_training(net, size, steps, batch=128, threads=2):
    torch.set_num_threads(threads)
    gen = torch.Generator().manual_seed(20190)
    data = [windows(batch, size, gen) for _ in range(4)]
    weights = torch.rand(ACTIONS, generator=gen) + 0.5
    net.train()
    opt = torch.optim.RMSprop(net.parameters(), lr=1e-3, alpha=0.99, eps=1e-6)

    def step(i):
        occ, goal, y = data[i % len(data)]
        opt.zero_grad()
        loss = F.cross_entropy(net(occ, goal), y, weight=weights)
        loss.backward()
        opt.step()
        return loss.item()

    for i in range(3):
        step(i)
    ms = []
    for i in range(steps):
        t0 = time.perf_counter()
        step(i)
        ms.append(1e3 * (time.perf_counter() - t0))
    return statistics.median(ms)


def time_forward(net, size, calls):
    torch.set_num_threads(1)
    gen = torch.Generator().manual_seed(20191)
    occ, goal, _ = windows(1, size, gen)
    net.eval()
    with torch.inference_mode():
        for _ in range(20):
            net(occ, goal).argmax(1).tolist()
        ms = []
        for _ in range(calls):
            t0 = time.perf_counter()
            net(occ, goal).argmax(1).tolist()
            ms.append(1e3 * (time.perf_counter() - t0))
    return statistics.median(ms)


def check(net, size):
    """plain and mirrored agree (transition randomised: zero-init would hide value-path bugs)."""
    gen = torch.Generator().manual_seed(7)
    occ, goal, _ = windows(3, size, gen)
    with torch.no_grad():
        for name, p in net.named_parameters():
            if "transition" in name:
                p.copy_(0.3 * torch.randn(p.shape, generator=gen))
    net.eval()
    out = {}
    with torch.no_grad():
        for v in ("plain", "mirrored"):
            net.variant = v
            out[v] = net(occ, goal)
    diff = (out["plain"] - out["mirrored"]).abs().max().item()
    scale = out["plain"].abs().max().item()
    return diff, scale


def golden(net, arch, size, directory):
    """Our C++ modules' logits (bench_learning --avin_golden=DIR) against this file's, same weights."""
    import struct
    base = f"{directory}/{arch}_{size}"
    state = {k[len("network."):]: v for k, v in torch.jit.load(base + ".pt").state_dict().items()}
    net.load_state_dict(state, strict=True)
    raw = open(base + ".bin", "rb").read()
    B, S = struct.unpack("<ii", raw[:8])
    data = torch.frombuffer(bytearray(raw[8:]), dtype=torch.float32)
    n = B * S * S
    occ, goal = data[:n].view(B, 1, S, S), data[n:2 * n].view(B, 1, S, S)
    cpp = data[2 * n:].view(B, ACTIONS)
    net.eval()
    result = {}
    with torch.no_grad():
        for v in ("plain", "mirrored"):
            net.variant = v
            result[v] = (net(occ, goal) - cpp).abs().max().item()
    return result, cpp.abs().max().item()


def profile(net, size, variant):
    from torch.profiler import profile as prof, ProfilerActivity
    net.variant = variant
    gen = torch.Generator().manual_seed(20191)
    occ, goal, _ = windows(1, size, gen)
    torch.set_num_threads(1)
    net.eval()
    with torch.inference_mode():
        for _ in range(10):
            net(occ, goal)
        with prof(activities=[ProfilerActivity.CPU]) as p:
            for _ in range(20):
                net(occ, goal).argmax(1).tolist()
    print(f"\n{type(net).__name__}/{size} {variant} batch-1 forward x20 (1 thread):")
    print(p.key_averages().table(sort_by="self_cpu_time_total", row_limit=12))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="32")
    ap.add_argument("--archs", default="VIN,HVIN,AVIN2D")
    ap.add_argument("--variants", default="plain,mirrored")
    ap.add_argument("--steps", type=int, default=12, help="timed training steps (after 3 warm-up steps)")
    ap.add_argument("--calls", type=int, default=200, help="timed batch-1 calls (after 20 warm-up calls)")
    ap.add_argument("--no-train", action="store_true")
    ap.add_argument("--no-forward", action="store_true")
    ap.add_argument("--check", action="store_true", help="check that plain and mirrored compute the same logits")
    ap.add_argument("--golden", metavar="DIR", help="compare with the C++ logits of bench_learning --avin_golden=DIR")
    ap.add_argument("--profile", action="store_true", help="torch.profiler table of the batch-1 forward")
    a = ap.parse_args()
    sizes = [int(x) for x in a.sizes.split(",") if x]
    archs = [x for x in a.archs.split(",") if x]
    variants = [x for x in a.variants.split(",") if x]
    print(f"torch {torch.__version__}, {torch.__config__.parallel_info().splitlines()[-1].strip()}")
    rows = []
    for size in sizes:
        for arch in archs:
            torch.manual_seed(1)
            net, cfg = make(arch, size)
            params = sum(p.numel() for p in net.parameters())
            print(f"{arch}/{size}: K={cfg['K']} levels={cfg['levels']} parameters={params}", flush=True)
            if a.check:
                diff, scale = check(net, size)
                print(f"  check plain vs mirrored: max |diff| {diff:.3g} (logits up to {scale:.3g})", flush=True)
                torch.manual_seed(1)
                net, cfg = make(arch, size)
            if a.golden:
                diffs, scale = golden(net, arch, size, a.golden)
                print("  vs C++ (same weights): max |diff| " +
                      ", ".join(f"{k} {d:.3g}" for k, d in diffs.items()) + f" (logits up to {scale:.3g})", flush=True)
                torch.manual_seed(1)
                net, cfg = make(arch, size)
            for v in (variants if not (a.no_train and a.no_forward) else []):
                net.variant = v
                train_ms = time_training(net, size, a.steps) if not a.no_train else float("nan")
                fwd_ms = time_forward(net, size, a.calls) if not a.no_forward else float("nan")
                rows.append((arch, size, params, v, train_ms, 128e3 / train_ms, fwd_ms))
                print(f"  {v:9s} train {train_ms:8.1f} ms/step {128e3 / train_ms:8.0f} samples/s   "
                      f"forward1 {fwd_ms:7.3f} ms", flush=True)
                if a.profile:
                    profile(net, size, v)
    print("\n== pytorch_reference summary (medians; batch 128 training on 2 threads, batch-1 on 1 thread) ==")
    print(f"{'network':10s} {'S':>4s} {'params':>8s} {'variant':9s} {'train ms':>9s} {'samples/s':>10s} {'fwd1 ms':>8s}")
    for r in rows:
        print(f"{r[0]:10s} {r[1]:4d} {r[2]:8d} {r[3]:9s} {r[4]:9.1f} {r[5]:10.0f} {r[6]:8.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
