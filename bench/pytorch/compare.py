"""Side-by-side of bench_engine_layers against PyTorch on the identical layers and weights.

Usage: compare.py WORKDIR   (WORKDIR holds weights.dvsw, the inputs and our outputs written by
`bench_engine_layers --export=WORKDIR`, and ours.json, its Google Benchmark JSON output).
Times are per-call thread CPU time (the machine is shared), median of 5 repetitions, 1 thread.
"""
import json
import os
import statistics
import sys
import time

import numpy as np
import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(__file__))
import dvsw  # noqa: E402

torch.set_num_threads(1)
torch.set_grad_enabled(False)


def cfg_list(text):
    return [int(v) for v in text.split(",")]


class Net:
    def __init__(self, header, t):
        self.pool = int(header["pool"])
        self.convs = []
        i = 0
        while f"encoder.conv{i}.weight" in t:
            self.convs.append((torch.from_numpy(t[f"encoder.conv{i}.weight"]),
                               torch.from_numpy(t[f"encoder.conv{i}.bias"])))
            i += 1
        self.fc = (torch.from_numpy(t["encoder.fc.weight"]), torch.from_numpy(t["encoder.fc.bias"]))
        self.cells = []
        i = 0
        while f"head.lstm{i}.w_ih" in t:
            w_ih = t[f"head.lstm{i}.w_ih"]
            cell = torch.nn.LSTMCell(w_ih.shape[1], w_ih.shape[0] // 4)
            cell.weight_ih.data = torch.from_numpy(w_ih)
            cell.weight_hh.data = torch.from_numpy(t[f"head.lstm{i}.w_hh"])
            cell.bias_ih.data = torch.from_numpy(t[f"head.lstm{i}.b_ih"])
            cell.bias_hh.data = torch.from_numpy(t[f"head.lstm{i}.b_hh"])
            self.cells.append(cell)
            i += 1
        self.fc1 = (torch.from_numpy(t["head.fc1.weight"]), torch.from_numpy(t["head.fc1.bias"]))
        self.fc2 = (torch.from_numpy(t["head.fc2.weight"]), torch.from_numpy(t["head.fc2.bias"]))

    def params(self):
        ps = [p for c in self.convs for p in c] + list(self.fc) + list(self.fc1) + list(self.fc2)
        for c in self.cells:
            ps += list(c.parameters())
        return ps

    def stage(self, i, x):
        w, b = self.convs[i]
        y = F.relu(F.conv2d(x, w, b, padding=1))
        return F.max_pool2d(y, self.pool) if i + 1 < len(self.convs) else y

    def encode(self, x):
        for i in range(len(self.convs)):
            x = self.stage(i, x)
        return F.relu(F.linear(x.flatten(1), *self.fc))

    def step(self, flow, poses, state):
        x = torch.cat([poses, self.encode(flow)], dim=1)
        new = []
        for cell, (h, c) in zip(self.cells, state):
            h, c = cell(x, (h, c))
            new.append((h, c))
            x = h
        x = F.relu(F.linear(x, *self.fc1))
        q = F.linear(x, *self.fc2)
        norm = q.norm(dim=1, keepdim=True)
        q = torch.where(norm < 1e-6, q, q / norm)
        return q, new

    def zero_state(self, n):
        return [(torch.zeros(n, c.hidden_size), torch.zeros(n, c.hidden_size)) for c in self.cells]


def median_ms(fn, reps=5, min_time=0.3):
    fn()
    fn()
    n = 1
    while True:  # calibrate the iteration count to ~min_time of CPU time
        t0 = time.thread_time()
        for _ in range(n):
            fn()
        dt = time.thread_time() - t0
        if dt >= min_time or n > 1 << 20:
            break
        n *= 2
    samples = []
    for _ in range(reps):
        t0 = time.thread_time()
        for _ in range(n):
            fn()
        samples.append((time.thread_time() - t0) / n * 1e3)
    return statistics.median(samples)


def main(work):
    header, tensors = dvsw.read(os.path.join(work, "weights.dvsw"))
    net = Net(header, tensors)
    cin, h, w = int(header["in_channels"]), int(header["in_h"]), int(header["in_w"])
    npose = int(header["pose_features"])
    flow = torch.from_numpy(np.fromfile(os.path.join(work, "flow.f32"), "<f4").reshape(1, cin, h, w))
    poses = torch.from_numpy(np.fromfile(os.path.join(work, "poses.f32"), "<f4").reshape(1, npose))

    # Agreement on the exported input: flow code, two recurrent steps, last hidden state.
    print("agreement with PyTorch on the same weights and input (max abs diff):")
    code = net.encode(flow).numpy().ravel()
    state = net.zero_state(1)
    qs = []
    for _ in range(2):
        q, state = net.step(flow, poses, state)
        qs.append(q.numpy().ravel())
    ours = {k: np.fromfile(os.path.join(work, f"ours_{k}.f32"), "<f4") for k in ("code", "q", "h_last")}
    theirs = {"code": code, "q": np.concatenate(qs), "h_last": state[-1][0].numpy().ravel()}
    worst = 0.0
    for k in ("code", "h_last", "q"):
        d = float(np.max(np.abs(ours[k] - theirs[k])))
        worst = max(worst, d)
        print(f"  {k:8s} max|ours - torch| = {d:.3g}  (max |value| {np.max(np.abs(theirs[k])):.3g})")

    stage_inputs = []  # each stage's input at its real shape
    x = flow
    for i in range(len(net.convs)):
        stage_inputs.append(x.clone())
        x = net.stage(i, x)
    ours_json = json.load(open(os.path.join(work, "ours.json")))
    ours_ms = {}
    for b in ours_json["benchmarks"]:
        if b.get("aggregate_name") == "median" and "ms" in b:
            ours_ms[b["run_name"]] = b["ms"]
    torch_ms = {}
    for name in ours_ms:
        parts = name.split("/")
        if parts[0] == "encoder" and parts[1].startswith("stage"):
            i = int(parts[1][5:])
            xi = stage_inputs[i].uniform_(-1, 1)
            torch_ms[name] = median_ms(lambda i=i, xi=xi: net.stage(i, xi))
        elif name.startswith("encoder/fc"):
            xin = torch.full((1, net.fc[0].shape[1]), 0.5)
            torch_ms[name] = median_ms(lambda: F.relu(F.linear(xin, *net.fc)))
        elif name.startswith("head/lstm"):
            idx = int(parts[1][4:parts[1].index("_")])
            n = int(parts[1].rsplit("_b", 1)[1])
            cell = net.cells[idx]
            xin = torch.full((n, cell.input_size), 0.5)
            hc = (torch.full((n, cell.hidden_size), 0.1), torch.full((n, cell.hidden_size), 0.1))
            torch_ms[name] = median_ms(lambda cell=cell, xin=xin, hc=hc: cell(xin, hc))
        elif name.startswith("head/fc512"):
            xin = torch.full((1, net.fc1[0].shape[1]), 0.5)
            torch_ms[name] = median_ms(lambda: F.relu(F.linear(xin, *net.fc1)))
        elif name.startswith("head/fc256"):
            xin = torch.full((1, net.fc2[0].shape[1]), 0.5)
            torch_ms[name] = median_ms(lambda: F.linear(xin, *net.fc2))
        elif name.startswith("step/forward_b"):
            n = int(name.rsplit("_b", 1)[1])
            fl = torch.rand(n, cin, h, w) * 2 - 1
            po = torch.rand(n, npose) * 2 - 1
            torch_ms[name] = median_ms(lambda fl=fl, po=po, n=n: net.step(fl, po, net.zero_state(n)))
        elif name.startswith("step/forward_backward_b"):
            n = int(name.rsplit("_b", 1)[1])
            fl = torch.rand(n, cin, h, w) * 2 - 1
            po = torch.rand(n, npose) * 2 - 1
            params = net.params()

            def train_step(fl=fl, po=po, n=n):
                with torch.enable_grad():
                    for p in params:
                        p.requires_grad_(True)
                        p.grad = None
                    q, _ = net.step(fl, po, net.zero_state(n))
                    q.sum().backward()

            torch_ms[name] = median_ms(train_step, reps=3)
    print()
    print(f"{'layer':48s} {'ours (ms)':>10s} {'PyTorch (ms)':>13s} {'ratio':>7s}")
    for name, ms in ours_ms.items():
        if name in torch_ms:
            t = torch_ms[name]
            print(f"{name:48s} {ms:10.4f} {t:13.4f} {t / ms:6.2f}x")
    print("(ratio = PyTorch time / our time; > 1 means we are faster)")
    return 0 if worst < 1e-3 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
