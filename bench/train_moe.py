#!/usr/bin/env python3
"""The PyTorch side of `mib bench-train`: the same mixture-of-experts network, optimiser and
synthetic data as src/train/moe_bench.cc, timed for a few seconds. Prints one JSON line.

The network: a gating MLP on the last `gating` inputs (dropout, Linear, ELU, ..., softmax) and
three layers of E experts whose weights are [E, out, in] tensors; each layer computes every
expert's output for the batch with one matrix product and blends the outputs with the gate
weights. The optimiser is the reference's AdamW (decoupled decay first, not scaled by the learning
rate), written with the same in-place tensor operations as src/train/adamw_restarts.cc.
"""
import argparse
import json
import math
import time

import torch


def uniform(sizes, fan_in, fan_out):
    bound = math.sqrt(6.0 / (fan_in * fan_out))
    return torch.empty(sizes).uniform_(-bound, bound).requires_grad_(True)


class Moe(torch.nn.Module):
    def __init__(self, inputs, gating, outputs, experts, hidden, gating_hidden, dropout):
        super().__init__()
        self.main_inputs = inputs - gating
        self.dropout = dropout
        g = [gating, gating_hidden, gating_hidden, experts]
        self.gw = torch.nn.ParameterList(
            [torch.nn.Parameter(uniform((g[l + 1], g[l]), g[l], g[l + 1])) for l in range(3)])
        self.gb = torch.nn.ParameterList([torch.nn.Parameter(torch.zeros(g[l + 1])) for l in range(3)])
        m = [self.main_inputs, hidden, hidden, outputs]
        self.mw = torch.nn.ParameterList(
            [torch.nn.Parameter(uniform((experts, m[l + 1], m[l]), m[l], m[l + 1])) for l in range(3)])
        self.mb = torch.nn.ParameterList(
            [torch.nn.Parameter(torch.zeros(experts, m[l + 1])) for l in range(3)])

    def drop(self, x):
        return torch.nn.functional.dropout(x, self.dropout, self.training)

    def forward(self, x):
        h = x[:, self.main_inputs:]
        for l in range(3):
            h = torch.addmm(self.gb[l], self.drop(h), self.gw[l].t())
            if l < 2:
                h = torch.nn.functional.elu(h)
        gate = torch.softmax(h, 1)
        h = x[:, :self.main_inputs]
        for l in range(3):
            w, b = self.mw[l], self.mb[l]
            e, out, inp = w.shape
            every = torch.mm(self.drop(h), w.view(e * out, inp).t()).view(h.shape[0], e, out)
            h = (every * gate.unsqueeze(2)).sum(1) + torch.mm(gate, b)
            if l < 2:
                h = torch.nn.functional.elu(h)
        return h


class AdamWRestarts:
    def __init__(self, params, beta1=0.9, beta2=0.999, eps=1e-8):
        self.params = list(params)
        self.m = [torch.zeros_like(p) for p in self.params]
        self.v = [torch.zeros_like(p) for p in self.params]
        self.d = [torch.empty_like(p) for p in self.params]
        self.beta1, self.beta2, self.eps, self.t = beta1, beta2, eps, 0

    def zero_grad(self):
        for p in self.params:
            if p.grad is not None:
                p.grad.zero_()

    @torch.no_grad()
    def step(self, lr, wd):
        self.t += 1
        step = lr * math.sqrt(1 - self.beta2 ** self.t) / (1 - self.beta1 ** self.t)
        for p, m, v, d in zip(self.params, self.m, self.v, self.d):
            g = p.grad
            m.mul_(self.beta1).add_(g, alpha=1 - self.beta1)
            v.mul_(self.beta2).addcmul_(g, g, value=1 - self.beta2)
            p.mul_(1 - wd)
            torch.sqrt(v, out=d).add_(self.eps)
            p.addcdiv_(m, d, value=-step)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--input", type=int, default=784)
    parser.add_argument("--gating", type=int, default=130)
    parser.add_argument("--output", type=int, default=757)
    parser.add_argument("--experts", type=int, default=8)
    parser.add_argument("--hidden", type=int, default=512)
    parser.add_argument("--gating-hidden", type=int, default=128)
    parser.add_argument("--dropout", type=float, default=0.3)
    a = parser.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(1)
    model = Moe(a.input, a.gating, a.output, a.experts, a.hidden, a.gating_hidden, a.dropout)
    model.train()
    optimizer = AdamWRestarts(model.parameters())
    pool = 8
    x = torch.randn(pool, a.batch, a.input)
    y = torch.randn(pool, a.batch, a.output)

    def step(i):
        optimizer.zero_grad()
        loss = torch.nn.functional.mse_loss(model(x[i % pool]), y[i % pool])
        loss.backward()
        optimizer.step(1e-4, 1e-6)
        return loss.item()

    for i in range(3):
        step(i)
    batches, start, elapsed, loss = 0, time.perf_counter(), 0.0, 0.0
    while elapsed < a.seconds or batches < 2:
        loss = step(batches)
        batches += 1
        elapsed = time.perf_counter() - start
    parameters = sum(p.numel() for p in model.parameters())
    print(json.dumps({"samples_per_s": batches * a.batch / elapsed, "batches": batches,
                      "seconds": elapsed, "parameters": parameters, "final_loss": loss,
                      "torch": torch.__version__, "threads": torch.get_num_threads()}))


if __name__ == "__main__":
    main()
