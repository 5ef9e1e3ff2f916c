"""Side-by-side of bench_engine_layers against PyTorch on the identical layers and weights.

Usage: compare.py WORKDIR [BENCH_BIN]   (WORKDIR holds weights.dvsw, the inputs and our outputs
written by `bench_engine_layers --export=WORKDIR`, and ours.json, its Google Benchmark JSON
output; with BENCH_BIN, that binary, the whole-step rows are also timed in interleaved rounds).
Times are per-call thread CPU time (the machine is shared), median of 5 repetitions, 1 thread.

The framework kernels behind PyTorch's ops (the profiler lists the ops per layer at the end):
conv2d is aten::mkldnn_convolution (oneDNN) or aten::_slow_conv2d_forward (im2col + BLAS
sgemm) as PyTorch picks per shape (measured: oneDNN for the two wide stages at batch 1 and for
all five at batch 16); ReLU is
clamp_min, the pool max_pool2d_with_indices (ATen's own loop); linear is addmm and LSTMCell
aten::lstm_cell (two addmm + one fused gate kernel), both BLAS sgemm; their backward nodes call
the same libraries. Which BLAS libblas.so.3 is, the allocator setting and the thread count are
printed first (bench/compare_pytorch.sh sets them; see there why).
"""
import json
import os
import statistics
import subprocess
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


def backward_ms(forward, seed, reps=5):
    """Backward alone: median(forward + backward) - median(forward), with grad enabled."""
    def fwd():
        with torch.enable_grad():
            return forward()

    def fwd_bwd():
        with torch.enable_grad():
            out = forward()
            out.backward(seed(out))

    return median_ms(fwd_bwd, reps) - median_ms(fwd, reps)


# Allocation, view and bookkeeping ops that the profiler lists but that do no arithmetic.
_TRIVIAL = {"aten::empty", "aten::empty_like", "aten::empty_strided", "aten::zeros", "aten::zero_",
            "aten::zeros_like", "aten::fill_", "aten::view", "aten::as_strided", "aten::resize_",
            "aten::t", "aten::transpose", "aten::expand", "aten::ones_like", "aten::detach",
            "aten::to", "aten::_to_copy", "aten::copy_", "aten::reshape", "aten::result_type",
            "aten::set_", "aten::unsqueeze", "aten::squeeze", "aten::select", "aten::slice",
            "aten::narrow", "aten::chunk", "aten::split", "aten::unsafe_split", "aten::contiguous",
            "aten::clone", "aten::flatten", "aten::_reshape_alias", "aten::permute",
            "aten::unbind", "aten::alias", "aten::lift_fresh", "aten::_unsafe_view",
            "aten::new_empty_strided", "aten::new_zeros", "aten::new_empty", "detach",
            "aten::empty_quantized", "aten::resolve_conj", "aten::resolve_neg", "aten::is_nonzero",
            "aten::item", "aten::_local_scalar_dense", "aten::sum_to_size", "aten::expand_as",
            "aten::scalar_tensor", "aten::_has_compatible_shallow_copy_type", "AccumulateGrad",
            "torch::autograd::AccumulateGrad"}


def torch_ops(fn):
    """The framework ops (and autograd nodes) one call runs, in order, without the trivial ones."""
    with torch.profiler.profile(activities=[torch.profiler.ProfilerActivity.CPU]) as prof:
        fn()
    names = []
    for evt in prof.events():
        n = evt.name
        if n in _TRIVIAL or not (n.startswith("aten::") or n.endswith("Backward0")):
            continue
        if n not in names:
            names.append(n)
    return names


# What each of our benchmarks runs (one entry per name prefix), for the per-op table.
OURS_KERNELS = [
    ("encoder/stage4", "conv3x3_forward, channels-last kernel, ReLU fused: 1 op"),
    ("encoder/stage", "conv3x3_relu_maxpool_forward: conv + ReLU + pool fused, 1 op"),
    ("encoder/fc", "linear_forward, ReLU fused: 1 op"),
    ("head/lstm", "lstm_forward: packed gate panels, activations fused: 1 op"),
    ("head/fc512", "linear_forward, ReLU fused: 1 op"),
    ("head/fc256", "linear_forward: 1 op"),
    ("backward/stage0", "conv3x3_relu_maxpool_backward (winners only), dweight + dbias, no dx"),
    ("backward/stage4", "conv3x3_backward, direct loop (narrow image), ReLU mask"),
    ("backward/stage", "conv3x3_relu_maxpool_backward (winners only), dx + dweight + dbias"),
    ("backward/lstm", "Lstm::gate_gradients + Gemm dx, dh; Gemm dW deferred (once per tape)"),
    ("backward/", "linear_backward (ReLU mask)"),
    ("step/", "the layers above"),
]


def ours_kernels(name):
    for prefix, what in OURS_KERNELS:
        if name.startswith(prefix):
            return what
    return ""


def setup_lines():
    """What this PyTorch process runs with: the things that decide whether it is a fair baseline."""
    blas = sorted({line.split()[-1] for line in open("/proc/self/maps")
                   if "blas" in line and line.split()[-1].startswith("/")})
    ref = any("/blas/libblas" in b for b in blas)
    dnnl = sorted({line.split()[-1].rsplit("/", 1)[-1] for line in open("/proc/self/maps")
                   if "libdnnl" in line})
    malloc = {k: os.environ.get(k, "unset") for k in ("MALLOC_MMAP_MAX_", "MALLOC_TRIM_THRESHOLD_")}
    return [f"PyTorch {torch.__version__}, {torch.get_num_threads()} thread(s), "
            f"oneDNN {'on' if torch.backends.mkldnn.enabled else 'off'} ({', '.join(dnnl) or '-'}), "
            "denormals not flushed",
            f"  BLAS: {', '.join(blas) or 'none loaded'}"
            + ("  <- the Netlib REFERENCE BLAS: install libopenblas0-pthread" if ref else ""),
            f"  malloc: {', '.join(f'{k}={v}' for k, v in malloc.items())}"
            + ("" if malloc["MALLOC_MMAP_MAX_"] == "0" else
               "  <- large blocks are fresh mmaps: b16 times include page faults")]


def ours_row_ms(bench_bin, name, reps=3):
    """One fresh run of our benchmark binary for one row: the median ms of `reps` repetitions."""
    out = subprocess.run(
        [bench_bin, f"--benchmark_filter=^{name}$", f"--benchmark_repetitions={reps}",
         "--benchmark_min_time=0.3", "--benchmark_format=json", "--peak_seconds=0.05"],
        check=True, capture_output=True, text=True,
        env={k: v for k, v in os.environ.items() if not k.startswith("MALLOC_")}).stdout
    rows = [b for b in json.loads(out[out.index("{"):])["benchmarks"]
            if b.get("aggregate_name") == "median"]
    return rows[0]["ms"]


def interleaved_step_ratios(bench_bin, step_fns, rounds=5):
    """The machine's speed drifts by ~20 % over minutes (other guests on the host), and the main
    table times all of our rows before any of PyTorch's. For the whole-step rows, each round times
    ours then PyTorch's back to back, so both sides see the same machine; the ratio is taken per
    round and its median and range reported."""
    print()
    print(f"Whole step, interleaved: {rounds} rounds of (ours, PyTorch) back to back, "
          "ratio per round:")
    print(f"{'row':28s} {'ours ms (median)':>17s} {'PyTorch ms':>11s} {'ratio median':>13s} "
          f"{'min':>6s} {'max':>6s}")
    for name, fn in step_fns.items():
        ours, theirs, ratios = [], [], []
        for _ in range(rounds):
            o = ours_row_ms(bench_bin, name)
            t = median_ms(fn, reps=3)
            ours.append(o)
            theirs.append(t)
            ratios.append(t / o)
        print(f"{name:28s} {statistics.median(ours):17.3f} {statistics.median(theirs):11.3f} "
              f"{statistics.median(ratios):12.2f}x {min(ratios):5.2f}x {max(ratios):5.2f}x")


def main(work, bench_bin=None):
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
    ours_ms, ours_gflops = {}, {}
    peaks = []  # the start-up best and every repetition of fma_peak: the peak is their best
    for b in ours_json["benchmarks"]:
        if b["run_name"].startswith("fma_peak"):
            if "startup_best_GFLOP/s" in b:
                peaks.append(b["startup_best_GFLOP/s"])
            if b.get("run_type") == "iteration" and "GFLOP/s" in b:  # each repetition
                peaks.append(b["GFLOP/s"])
            continue
        if b.get("aggregate_name") == "median" and "ms" in b:
            ours_ms[b["run_name"]] = b["ms"]
            if "GFLOP/s" in b:
                ours_gflops[b["run_name"]] = b["GFLOP/s"]
    torch_ms = {}
    torch_kernels = {}
    step_fns = {}  # the whole-step rows' PyTorch calls, for the interleaved rounds
    for name in ours_ms:
        parts = name.split("/")
        if parts[0] == "backward":
            params = net.params()
            for p in params:
                p.requires_grad_(True)

            def seed(out):  # the gradient our benchmark seeds: -0.5 at every third element, else 1
                g = torch.ones(out.numel())
                g[::3] = -0.5
                return g.reshape(out.shape)

            if parts[1].startswith("stage"):
                i = int(parts[1][5:])
                xi = stage_inputs[i].clone().uniform_(-1, 1).requires_grad_(i > 0)
                fwd = (lambda i=i, xi=xi: net.stage(i, xi))
            elif parts[1].startswith("lstm"):
                idx = int(parts[1][4:parts[1].index("_")])
                n = int(parts[1].rsplit("_b", 1)[1])
                cell = net.cells[idx]
                xin = (torch.rand(n, cell.input_size) - 0.5).requires_grad_(True)
                hc = ((torch.rand(n, cell.hidden_size) - 0.5).requires_grad_(True),
                      (torch.rand(n, cell.hidden_size) - 0.5).requires_grad_(True))
                fwd = (lambda cell=cell, xin=xin, hc=hc: cell(xin, hc)[0])
            else:
                layer = {"encoder_fc128to64_relu": (net.fc, True),
                         "head_fc512to256_relu": (net.fc1, True),
                         "head_fc256to4": (net.fc2, False)}[parts[1]]
                (wt, bs), relu = layer
                xin = torch.full((1, wt.shape[1]), 0.5).requires_grad_(True)
                fwd = (lambda wt=wt, bs=bs, relu=relu, xin=xin:
                       F.relu(F.linear(xin, wt, bs)) if relu else F.linear(xin, wt, bs))
            torch_ms[name] = backward_ms(fwd, seed)

            def once(fwd=fwd):
                with torch.enable_grad():
                    out = fwd()
                    out.backward(seed(out))
            torch_kernels[name] = torch_ops(once)
            for p in params:
                p.requires_grad_(False)
                p.grad = None
        elif parts[0] == "encoder" and parts[1].startswith("stage"):
            i = int(parts[1][5:])
            xi = stage_inputs[i].uniform_(-1, 1)
            torch_ms[name] = median_ms(lambda i=i, xi=xi: net.stage(i, xi))
            torch_kernels[name] = torch_ops(lambda i=i, xi=xi: net.stage(i, xi))
        elif name.startswith("encoder/fc"):
            xin = torch.full((1, net.fc[0].shape[1]), 0.5)
            torch_ms[name] = median_ms(lambda: F.relu(F.linear(xin, *net.fc)))
            torch_kernels[name] = torch_ops(lambda: F.relu(F.linear(xin, *net.fc)))
        elif name.startswith("head/lstm"):
            idx = int(parts[1][4:parts[1].index("_")])
            n = int(parts[1].rsplit("_b", 1)[1])
            cell = net.cells[idx]
            xin = torch.full((n, cell.input_size), 0.5)
            hc = (torch.full((n, cell.hidden_size), 0.1), torch.full((n, cell.hidden_size), 0.1))
            torch_ms[name] = median_ms(lambda cell=cell, xin=xin, hc=hc: cell(xin, hc))
            torch_kernels[name] = torch_ops(lambda cell=cell, xin=xin, hc=hc: cell(xin, hc))
        elif name.startswith("head/fc512"):
            xin = torch.full((1, net.fc1[0].shape[1]), 0.5)
            torch_ms[name] = median_ms(lambda: F.relu(F.linear(xin, *net.fc1)))
            torch_kernels[name] = torch_ops(lambda: F.relu(F.linear(xin, *net.fc1)))
        elif name.startswith("head/fc256"):
            xin = torch.full((1, net.fc2[0].shape[1]), 0.5)
            torch_ms[name] = median_ms(lambda: F.linear(xin, *net.fc2))
            torch_kernels[name] = torch_ops(lambda: F.linear(xin, *net.fc2))
        elif name.startswith("step/forward_b") and not name.startswith("step/forward_backward_b"):
            n = int(name.rsplit("_b", 1)[1])
            fl = torch.rand(n, cin, h, w) * 2 - 1
            po = torch.rand(n, npose) * 2 - 1
            step_fns[name] = lambda fl=fl, po=po, n=n: net.step(fl, po, net.zero_state(n))
            torch_ms[name] = median_ms(step_fns[name])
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

            step_fns[name] = train_step
            torch_ms[name] = median_ms(train_step)
            torch_kernels[name] = torch_ops(train_step)
    peak = max(peaks) if peaks else float("nan")
    print()
    for line in setup_lines():
        print(line)
    print(f"FMA peak: best of {len(peaks)} measurements in this run = {peak:.1f} GFLOP/s")
    print(f"{'layer':48s} {'ours (ms)':>10s} {'PyTorch (ms)':>13s} {'ratio':>7s} "
          f"{'GFLOP/s':>8s} {'% peak':>7s}")
    over = []
    for name, ms in ours_ms.items():
        if name in torch_ms:
            t = torch_ms[name]
            g = ours_gflops.get(name)
            frac = f"{100 * g / peak:6.1f}%" if g else ""
            if g and g > peak:
                over.append(name)
            gs = f"{g:8.1f}" if g else ""
            print(f"{name:48s} {ms:10.4f} {t:13.4f} {t / ms:6.2f}x {gs:>8s} {frac:>7s}")
    print("(ratio = PyTorch time / our time; > 1 means we are faster. Backward rows: ours is")
    print(" tape.backward() of the layer alone; PyTorch's is median(forward + backward) minus")
    print(" median(forward). GFLOP/s count the taps and products actually computed; the")
    print(" sparse conv backward is counted for every pool window, an upper bound.)")
    if over:
        print("ABOVE 100 % OF PEAK (a FLOP count is wrong): " + ", ".join(over))
    # A batch of 16 should cost at most 16 batches of 1 on either side; far more means the
    # baseline measures something else (page faults, a reference BLAS).
    for kind in ("forward", "forward_backward"):
        b1, b16 = f"step/{kind}_b1", f"step/{kind}_b16"
        if all(k in ours_ms and k in torch_ms for k in (b1, b16)):
            print(f"{b16}: ours {ours_ms[b16] / (16 * ours_ms[b1]):.2f} x 16 x b1, PyTorch "
                  f"{torch_ms[b16] / (16 * torch_ms[b1]):.2f} x 16 x b1; ours against 16 x "
                  f"PyTorch's b1: {16 * torch_ms[b1] / ours_ms[b16]:.2f}x")
    if bench_bin and step_fns:
        interleaved_step_ratios(bench_bin, step_fns)
    print()
    print("What each side runs per layer (ours: our ops; PyTorch: the ops its profiler records):")
    for name in ours_ms:
        if name in torch_kernels:
            print(f"  {name}")
            print(f"    ours:    {ours_kernels(name)}")
            print(f"    PyTorch: {', '.join(torch_kernels[name])}")
    return 0 if worst < 1e-3 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None))
