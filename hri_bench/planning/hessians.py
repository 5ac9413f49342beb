"""Batched autograd Hessians: values, gradients and Hessians of a batch of independent objectives.

`value_grad_hessian` takes the Hessians of all b members from one eager autograd graph (``torch.func``
costs ~75 ms per call on this CPU whatever the batch; this ~6 ms at small batches and ~35 us per member at
thousands). These functions run inside the compiled kernels (planning/derivatives.py), so this module is one
of the kernel sources (planning/kernels.SOURCES); Newton's loop, which only calls kernels, is not.
"""

from __future__ import annotations

from collections.abc import Callable

import torch

Objective = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]  # (u (b, n), idx (b,)) -> values (b,)

REPLICATE_BELOW = 128  # rows; measured crossover of the two eager Hessian strategies on this CPU


def value_grad_hessian(f: Objective, u: torch.Tensor, idx: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """Values (b,), gradients (b, n) and Hessians (b, n, n) of f at u, one autograd graph for the batch.

    The Hessians of all b members come from one double backward: differentiate the batch *sum* once with
    create_graph (rows are independent, so its gradient is every member's own gradient), then take the
    Hessian rows: `replicated_hessian` below REPLICATE_BELOW rows (~30% less overhead), ``is_grads_batched``
    (vmap) from there on. Both give the same Hessian to the last bit.
    """
    if u.shape[0] < REPLICATE_BELOW:
        return replicated_hessian(f, u, idx)
    b, n = u.shape
    u = u.detach().requires_grad_(True)
    with torch.enable_grad():
        val = f(u, idx)
        (g,) = torch.autograd.grad(val.sum(), u, create_graph=True)
        eye = torch.eye(n, dtype=u.dtype).unsqueeze(1).expand(n, b, n)
        (h,) = torch.autograd.grad(g, u, grad_outputs=eye, is_grads_batched=True)
    return val.detach(), g.detach(), h.transpose(0, 1).detach()


def replicated_hessian(f: Objective, u: torch.Tensor, idx: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """`value_grad_hessian` by replicating the rows n times: the k-th replica's gradient component k gives
    Hessian row k, in one double backward (no vmap: it also traces to a plain graph)."""
    b, n = u.shape
    ur = u.detach().repeat(n, 1).requires_grad_(True)  # replica k = rows k*b .. (k+1)*b - 1
    with torch.enable_grad():
        val = f(ur, idx.repeat(n))
        (g,) = torch.autograd.grad(val.sum(), ur, create_graph=True)
        pick = torch.eye(n, dtype=u.dtype).repeat_interleave(b, dim=0)
        (h,) = torch.autograd.grad((g * pick).sum(), ur)
    return val[:b].detach(), g[:b].detach(), h.view(n, b, n).transpose(0, 1).contiguous()


def hessian_rows(val: torch.Tensor, u: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Gradient (b, n) and Hessian (b, n, n) of val (b,) in u (b, n) by n plain backward passes.

    The traceable form of `value_grad_hessian` (no replication, no vmap): the forward pass and its
    transcendental functions are computed once and shared by the n second backward passes.
    """
    (g,) = torch.autograd.grad(val.sum(), u, create_graph=True)
    rows = [torch.autograd.grad(g[:, k].sum(), u, retain_graph=True)[0] for k in range(u.shape[1])]
    return g, torch.stack(rows, dim=1)
