"""Adam with PyTorch's fused CPU kernel, minus the per-step bookkeeping.

``torch.optim.Adam(fused=True).step()`` spends more time regrouping its tensors by device and dtype and in
hooks than in the kernel itself for our small networks (profiled: docs/benchmarks.md § SAC updates). ``FastAdam`` is a drop-in subclass: the first step (which also creates the state) goes through
``torch.optim.Adam``; later steps call the same two kernels Adam's fused path calls
(``_foreach_add_`` on the step counters, then ``_fused_adam_``) on lists gathered once. Same state layout, so
``state_dict`` / ``load_state_dict`` and checkpoints are unchanged, and the arithmetic is identical (tested).
"""

from __future__ import annotations

import torch


class FastAdam(torch.optim.Adam):
    """``torch.optim.Adam(params, lr, fused=True)`` with a lean ``step`` and ``zero_grad`` (one param group)."""

    def __init__(self, params, lr: float):
        super().__init__(params, lr=lr, fused=True)
        if len(self.param_groups) != 1:
            raise ValueError("FastAdam supports one parameter group")
        self._lists: tuple | None = None

    def load_state_dict(self, state_dict) -> None:
        super().load_state_dict(state_dict)
        self._lists = None

    def moments(self) -> tuple[list[torch.Tensor], list[torch.Tensor], list[torch.Tensor]] | None:
        """(first moments, second moments, step counters), one tensor per parameter in ``params`` order: the very
        state tensors ``state_dict`` saves, for an update that steps them itself (``genrob.rl.sac_compiled``);
        None until the first step has made them (and after ``load_state_dict``, until the next step)."""
        return self._lists

    def zero_grad(self, set_to_none: bool = True) -> None:
        if not set_to_none:
            return super().zero_grad(set_to_none=False)
        for p in self.param_groups[0]["params"]:
            p.grad = None

    @torch.no_grad()
    def step(self, closure=None):
        group = self.param_groups[0]
        params = group["params"]
        if self._first_step():
            result = super().step(closure)
            if all(p in self.state for p in params):
                self._lists = (
                    [self.state[p]["exp_avg"] for p in params],
                    [self.state[p]["exp_avg_sq"] for p in params],
                    [self.state[p]["step"] for p in params],
                )
            return result
        self._kernels()
        return None

    def step_lean(self) -> None:
        """``step()`` without torch.optim's per-call wrapper (a profiler range, optimizer hooks, the no-grad
        switch): for a caller already under ``torch.no_grad`` that registers no optimizer hooks, as
        ``genrob.rl.sac_by_hand`` does three times an update. The first step still goes through ``step()``."""
        if self._first_step():
            self.step()
            return
        self._kernels()

    def _first_step(self) -> bool:
        """True until torch's Adam has made the state this class's kernels read (or when a gradient is missing)."""
        return self._lists is None or any(p.grad is None for p in self.param_groups[0]["params"])

    def _kernels(self) -> None:
        group = self.param_groups[0]
        params = group["params"]
        exp_avgs, exp_avg_sqs, steps = self._lists
        beta1, beta2 = group["betas"]
        torch._foreach_add_(steps, 1)
        torch._fused_adam_(params, [p.grad for p in params], exp_avgs, exp_avg_sqs, [], steps, amsgrad=False,
                           lr=group["lr"], beta1=beta1, beta2=beta2, weight_decay=group["weight_decay"],
                           eps=group["eps"], maximize=False, grad_scale=None, found_inf=None)
