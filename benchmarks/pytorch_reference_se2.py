#!/usr/bin/python3
"""PyTorch reference for AVIN-SE2: the same architecture and computation as src/learning/avin_se2.cpp.

The network of the paper's SE(2) ("3D") variant with this project's choices (reference/
paper-spec.md, "SE(2) variant"): levels with 16 / 8 / 4 orientations and 1 / 5 / 10 reward features,
the authors' reward-convolution widths (Level-1 10 (5x5), 30, 60; Level-2 90 (5x5), 120; Level-3
150), a fixed footprint transform per level, cyclic orientation padding, 3D Bellman kernels over 8
translations + 2 turns, K = 15, and a reactive policy over the start's 10 neighbour states chosen by
the start heading. The computation mirrors the C++ module (the fast formulation, not the authors'
many small Conv3d calls): the orientation axis folded into the batch so that each Bellman update of
all levels is one 2D convolution over orientation-rolled maps, the inter-level exchange and cyclic
padding as one gather with a precomputed index, the reward half of the update once per forward,
the footprint transform as a fixed depthwise convolution. Parameter tensors have the C++ module's
names and shapes (the count is printed; models/avinse2_se2_32.pt.json has 386,920). The footprint
kernels hold 4 cells per orientation in kernels of the C++ radii (3 / 1 / 1 cells at 0.2 / 0.4 /
0.8 m for Centauro); their content does not change the timing.

Timed, as the C++ speed test (tests/learning/test_avin_se2.cpp, AvinSe2Speed): the training step
(batch 128, zero_grad, forward, cross-entropy weighted by class weights, backward, RMSprop lr 1e-3
alpha 0.99 eps 1e-6, loss.item()) on 2 threads, and the batch-1 forward + argmax under
inference_mode on 1 thread.

Install (Debian 12; not part of scripts/install-deps.sh):
  apt-get install -y --no-install-recommends python3-torch
Run:
  /usr/bin/python3 benchmarks/pytorch_reference_se2.py [--steps 8] [--calls 100] [--threads 2]
Cross-check with the C++ module (same weights and footprint kernels, logits compared):
  build/benchmarks/bench_learning --avin_golden=/tmp/golden
  /usr/bin/python3 benchmarks/pytorch_reference_se2.py --golden /tmp/golden
"""
import argparse
import math
import statistics
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

MOVE_DX = [1, 1, 0, -1, -1, -1, 0, 1]
MOVE_DY = [0, 1, 1, 1, 0, -1, -1, -1]
ACTIONS = 10  # 8 moves + 2 turns


def conv(cin, cout, kernel, bias=True):
    return nn.Conv2d(cin, cout, kernel, padding=kernel // 2, bias=bias)


class AvinSe2(nn.Module):
    def __init__(self, S=32, levels=3, feats=(1, 5, 10), orients=(16, 8, 4), K=15, A=10, width=150,
                 radii=(3, 1, 1), context=True):
        super().__init__()
        self.L, self.K, self.A = levels, K, A
        self.s = s = S >> (levels - 1)
        self.m = m = s // 4
        self.feats, self.orients, self.radii = feats, orients, radii
        # Footprint context (C++ footprint_context): each level's reward module runs on its block
        # widened by the footprint's reach, as far as the level's map extends.
        self.margins = [min(radii[l], ((S >> l) - s) // 2) if context else 0 for l in range(levels)]
        hidden_layers = {1: [(10, 5), (30, 3), (60, 3)], 2: [(90, 5), (120, 3)], 3: [(width, 3)]}
        map_channels = lambda l: 1 if l == 1 else feats[l - 1]
        prev = 0
        for l in range(1, levels + 1):
            Fl, O = feats[l - 1], orients[l - 1]
            if l >= 2:
                setattr(self, f"abstraction{l}", conv(map_channels(l - 1), map_channels(l), 3))
            cin = map_channels(l) + 1
            for k, (w, ker) in enumerate(hidden_layers[min(l, 3)]):
                setattr(self, f"hidden{l}_{k}", conv(cin, w, ker))
                cin = w
            if l >= 2:
                setattr(self, f"fuse{l}", conv(cin + prev, cin, 1))
            setattr(self, f"reward{l}", conv(cin, Fl * O, 1, bias=False))
            if l < levels:
                setattr(self, f"down{l}", conv(cin, cin, 3))
            w = torch.empty(A, Fl, 3, 3, 3)
            nn.init.kaiming_uniform_(w, a=math.sqrt(5))
            setattr(self, f"q_reward{l}", nn.Parameter(w))
            prev = cin
            r = radii[l - 1]
            side = 2 * r + 1
            kern = torch.zeros(O, side, side)
            for o in range(O):  # four "wheel" cells per orientation
                for dx, dy in ((r, r), (-r, r), (-r, -r), (r, -r)):
                    kern[o, (dy + r) % side, (dx + r) % side] = 1
            self.register_buffer(f"footprint{l}", kern.unsqueeze(0).expand(Fl, O, side, side)
                                 .reshape(Fl * O, 1, side, side).contiguous())
        self.transition = nn.Parameter(torch.zeros(A, 1, 3, 3, 3))
        self.policy = nn.Linear(10, ACTIONS, bias=False)

        # The gather indices of the C++ OrientedLevelPadding (same construction).
        P, cells = s + 2, s * s
        coarse = lambda p, q: (m + (p - 1) // 2) * s + (m + (q - 1) // 2)
        interior = lambda p, q: 1 <= p <= s and 1 <= q <= s
        self.value_offset, off = [], 0
        for O in orients:
            self.value_offset.append(off)
            off += O * cells
        self.total_orients = sum(orients)
        zero_slot = off
        value = []
        for l in range(levels):
            O = orients[l]
            for o in range(O):
                for d in range(3):
                    oo = (o + d - 1) % O
                    for p in range(P):
                        for q in range(P):
                            src = zero_slot
                            if interior(p, q):
                                src = self.value_offset[l] + oo * cells + (p - 1) * s + (q - 1)
                            elif l + 1 < levels:
                                src = self.value_offset[l + 1] + (oo // 2) * cells + coarse(p, q)
                            value.append(src)
        self.register_buffer("value_index", torch.tensor(value, dtype=torch.long))
        for l in range(levels):
            O, idx = orients[l], []
            for o in range(O):
                for d in range(3):
                    oo = (o + d - 1) % O
                    for p in range(P):
                        for q in range(P):
                            if interior(p, q):
                                idx.append(oo * cells + (p - 1) * s + (q - 1))
                            elif l + 1 < levels:
                                idx.append(-1 - ((oo // 2) * cells + coarse(p, q)))
                            else:
                                idx.append(-1)
            self.register_buffer(f"reward_index{l}", torch.tensor(idx, dtype=torch.long))
        mask = torch.zeros(s, s, dtype=torch.bool)
        mask[m:s - m, m:s - m] = True
        self.register_buffer("block", mask)
        O1, c, nb = orients[0], s // 2, []
        for h in range(O1):
            nb.append([h * cells + (c + MOVE_DY[a]) * s + (c + MOVE_DX[a]) for a in range(8)] +
                      [((h - 1) % O1) * cells + c * s + c, ((h + 1) % O1) * cells + c * s + c])
        self.register_buffer("neighbours", torch.tensor(nb, dtype=torch.long))

    def crop(self, t, margin=0):
        side = self.s + 2 * margin
        lo = t.size(2) // 2 - side // 2
        return t[:, :, lo:lo + side, lo:lo + side]

    def roll_rewards(self, rewards):
        s, P, cells, out = self.s, self.s + 2, self.s * self.s, []
        for l in range(self.L):
            r = rewards[l]
            B, Fl, O = r.size(0), r.size(1), self.orients[l]
            own = Fl * O * cells
            parts = [r.reshape(B, own)]
            if l + 1 < self.L:
                parts.append(rewards[l + 1].mean(1).reshape(B, -1))
            parts.append(torch.zeros(B, 1))
            source = torch.cat(parts, 1)
            base = getattr(self, f"reward_index{l}").view(O, 3, 1, P * P)
            feature = torch.arange(Fl).view(1, 1, Fl, 1) * (O * cells)
            index = torch.where(base >= 0, base + feature, own - 1 - base).reshape(-1)
            out.append(source.index_select(1, index).view(B * O, 3 * Fl, P, P))
        return out

    def exchange_and_roll(self, values):
        B, s, m, P = values.size(0), self.s, self.m, self.s + 2
        levels = []
        for l in range(self.L):
            O = self.orients[l]
            own = values.narrow(1, self.value_offset[l], O * s * s).view(B, O, s, s)
            if l == 0:
                levels.append(own)
                continue
            pooled = F.max_pool3d(levels[-1].unsqueeze(1), 2).squeeze(1)
            levels.append(torch.where(self.block, F.pad(pooled, (m, m, m, m)), own))
        flat = torch.cat([v.reshape(B, -1) for v in levels] + [torch.zeros(B, 1)], 1)
        return flat.index_select(1, self.value_index).view(B * self.total_orients, 3, P, P)

    def forward(self, occ, goal, heading):
        B, s, m, A = occ.size(0), self.s, self.m, self.A
        rewards, mp, gm, pooled = [], occ, goal, None
        for l in range(1, self.L + 1):
            Fl, O = self.feats[l - 1], self.orients[l - 1]
            if l >= 2:
                mp = F.max_pool2d(getattr(self, f"abstraction{l}")(mp), 2)
                gm = F.max_pool2d(gm, 2)
            c = self.margins[l - 1]
            hidden = torch.cat([self.crop(mp, c), self.crop(gm, c)], 1)
            k = 0
            while hasattr(self, f"hidden{l}_{k}"):
                hidden = getattr(self, f"hidden{l}_{k}")(hidden)
                k += 1
            if l >= 2:
                fuse = getattr(self, f"fuse{l}")
                W, Wp = hidden.size(1), pooled.size(1)
                hidden = (F.conv2d(hidden, fuse.weight[:, :W], fuse.bias) +
                          F.pad(F.conv2d(pooled, fuse.weight[:, W:W + Wp]), (m + c,) * 4))
            raw = getattr(self, f"reward{l}")(hidden)
            kern = getattr(self, f"footprint{l}")
            r = self.radii[l - 1]
            rewards.append(F.conv2d(raw, kern, padding=r - c, groups=kern.size(0)).view(B, Fl, O, s, s))
            if l < self.L:
                pooled = F.max_pool2d(getattr(self, f"down{l}")(hidden[:, :, c:c + s, c:c + s]), 2)
        rolled_rewards = self.roll_rewards(rewards)
        qr = []
        for l in range(self.L):
            Fl, O = self.feats[l], self.orients[l]
            kernel = getattr(self, f"q_reward{l + 1}").permute(0, 2, 1, 3, 4).reshape(A, 3 * Fl, 3, 3)
            qr.append(F.conv2d(rolled_rewards[l], kernel).view(B, O, A, s, s))
        T = self.total_orients
        qr = torch.cat(qr, 1).view(B * T, A, s, s)
        value = qr.amax(1).reshape(B, -1)
        transition = self.transition.view(A, 3, 3, 3)
        for _ in range(1, self.K):
            value = (qr + F.conv2d(self.exchange_and_roll(value), transition)).amax(1).reshape(B, -1)
        O1 = self.orients[0]
        index = self.neighbours.index_select(0, heading)
        return self.policy(value.narrow(1, 0, O1 * s * s).gather(1, index))


def windows(batch, size, gen):
    occ = torch.zeros(batch, 1, size, size)
    for b in range(batch):
        for _ in range(size // 4):
            x, y = torch.randint(0, size - 2, (2,), generator=gen).tolist()
            w, h = torch.randint(1, max(2, size // 6), (2,), generator=gen).tolist()
            occ[b, 0, y:y + h, x:x + w] = 1
        occ[b, 0, size // 2, size // 2] = 0
    goal = torch.zeros(batch, 1, size, size)
    idx = torch.randint(0, size * size, (batch,), generator=gen)
    goal.view(batch, -1)[torch.arange(batch), idx] = torch.randint(1, 17, (batch,), generator=gen).float()
    heading = torch.randint(0, 16, (batch,), generator=gen)
    labels = torch.randint(0, ACTIONS, (batch,), generator=gen)
    return occ, goal, heading, labels


def golden(directory):
    """The C++ module's logits (bench_learning --avin_golden=DIR) against this port's, same weights
    and the C++ footprint kernels. Returns (max |difference|, max |C++ logit|)."""
    import struct
    base = f"{directory}/AVINSE2_32"
    raw = open(base + ".bin", "rb").read()
    B, S, L = struct.unpack("<iii", raw[:12])
    off = 12
    take = lambda n, dtype: torch.frombuffer(bytearray(raw[off:off + 4 * n]), dtype=dtype)
    occ = take(B * S * S, torch.float32).view(B, 1, S, S); off += 4 * B * S * S
    goal = take(B * S * S, torch.float32).view(B, 1, S, S); off += 4 * B * S * S
    heading = take(B, torch.int32).long(); off += 4 * B
    cpp = take(B * ACTIONS, torch.float32).view(B, ACTIONS); off += 4 * B * ACTIONS
    kernels = []
    for _ in range(L):
        rows, side = struct.unpack("<ii", raw[off:off + 8]); off += 8
        kernels.append(take(rows * side * side, torch.float32).view(rows, 1, side, side)); off += 4 * rows * side * side
    if off != len(raw):
        sys.exit(f"{base}.bin: {len(raw) - off} trailing bytes (not a bench_learning golden file?)")
    module = torch.jit.load(base + ".pt")
    arch = dict(kv.split("=", 1) for kv in module.architecture.split())
    net = AvinSe2(S=S, levels=L, radii=tuple(k.size(2) // 2 for k in kernels),
                  context=arch.get("footprint_context", "false") == "true")
    state = {k[len("network."):]: v for k, v in module.state_dict().items()}
    missing, unexpected = net.load_state_dict(state, strict=False)
    params = {n for n, _ in net.named_parameters()}
    if unexpected or params & set(missing):
        sys.exit(f"{base}.pt: parameters differ from the port's: missing {sorted(params & set(missing))}, "
                 f"unexpected {sorted(unexpected)}")
    for l, k in enumerate(kernels, start=1):
        getattr(net, f"footprint{l}").copy_(k)
    net.eval()
    with torch.no_grad():
        ours = net(occ, goal, heading)
    return (ours - cpp).abs().max().item(), cpp.abs().max().item()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--golden", metavar="DIR",
                    help="only compare with the C++ logits of bench_learning --avin_golden=DIR, then exit")
    ap.add_argument("--size", type=int, default=32)
    ap.add_argument("--steps", type=int, default=8, help="timed training steps (after 2 warm-up steps)")
    ap.add_argument("--calls", type=int, default=100, help="timed batch-1 calls (after 10 warm-up calls)")
    ap.add_argument("--threads", type=int, default=2, help="training threads (batch-1 calls use 1)")
    a = ap.parse_args()
    if a.golden:
        diff, scale = golden(a.golden)
        print(f"AVINSE2 32 golden: max |logit difference| C++ vs this port {diff:.3g} (logits up to {scale:.3g})")
        return 0 if diff <= 1e-4 * max(1.0, scale) else 1
    torch.manual_seed(1)
    net = AvinSe2(S=a.size)
    params = sum(p.numel() for p in net.parameters())
    print(f"torch {torch.__version__}; AVIN-SE2 S={a.size}: parameters={params}", flush=True)
    gen = torch.Generator().manual_seed(20190)
    data = [windows(128, a.size, gen) for _ in range(3)]
    weights = torch.rand(ACTIONS, generator=gen) + 0.5
    opt = torch.optim.RMSprop(net.parameters(), lr=1e-3, alpha=0.99, eps=1e-6)
    torch.set_num_threads(a.threads)
    net.train()

    def step(i):
        occ, goal, heading, y = data[i % len(data)]
        opt.zero_grad()
        loss = F.cross_entropy(net(occ, goal, heading), y, weight=weights)
        loss.backward()
        opt.step()
        return loss.item()

    for i in range(2):
        step(i)
    ms = []
    for i in range(a.steps):
        t0 = time.perf_counter()
        step(i)
        ms.append(1e3 * (time.perf_counter() - t0))
    print(f"AVINSE2 S={a.size} train step batch 128, {a.threads} threads: best {min(ms):.1f} ms "
          f"({128e3 / min(ms):.0f} samples/s), median {statistics.median(ms):.1f} ms "
          f"({128e3 / statistics.median(ms):.0f} samples/s)", flush=True)
    torch.set_num_threads(1)
    net.eval()
    occ, goal, heading, _ = windows(1, a.size, gen)
    with torch.inference_mode():
        for _ in range(10):
            net(occ, goal, heading).argmax(1).tolist()
        ms = []
        for _ in range(a.calls):
            t0 = time.perf_counter()
            net(occ, goal, heading).argmax(1).tolist()
            ms.append(1e3 * (time.perf_counter() - t0))
    print(f"AVINSE2 S={a.size} batch-1 forward, 1 thread: median {statistics.median(ms):.3f} ms, "
          f"min {min(ms):.3f} ms", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
