"""The ``compiled`` SAC backend: the hand-written update as one graph, ``torch.compile`` with inductor's C++ backend.

Why: written out by hand (``genrob.rl.sac_by_hand``), an update is still a few hundred small operations between
its matrix products (docs/benchmarks.md § SAC updates), and the time goes to their dispatch, not their
arithmetic. Inductor fuses those element-wise chains (ReLU masks, bias sums, casts, the squashed Gaussian and its
derivative) into a few C++ loops and leaves the products to the BLAS; compiled with them are the three Adam steps
and the Polyak average, so an update is one call. The graph is ``HandWrittenUpdate._arithmetic`` as it stands: one
arithmetic, run eager or compiled. Its speed against the eager update: docs/benchmarks.md § SAC updates
(``benchmarks/sac_updates.py``).

What differs from the eager update:

* **Adam's step.** PyTorch's fused Adam kernel cannot be traced, so inside the graph the step is Adam's update
  rule written with tensor operations (``_adam``), on the very state tensors ``FastAdam`` keeps: ``state_dict``,
  checkpoints and resuming are unchanged, and the first step of each optimizer (which makes that state) runs eager.
* **Rounding.** Inductor evaluates a chain of bf16 element-wise operations in fp32 and rounds once, where eager
  rounds after each, so a compiled run is not bit-equal to an eager one (tests/rl/test_sac_compiled.py holds it to
  the eager update in float64).
* **Guards.** A call whose signature (``_signature``) equals one that already passed dynamo's full check runs with
  only the guards that tell this update's graphs apart (the full walk over every tensor and module the update reads
  costs a noticeable share of an update).
* **Cost.** A C++ compiler at run time, and tens of seconds of compiling at the first updates (one graph; two
  with a delayed actor); inductor caches what it compiled on disk (a few seconds the next time). If compiling fails, the
  update warns once and stays eager.
"""

from __future__ import annotations

import warnings

import torch

from genrob.rl import sac_backend, sac_by_hand
from genrob.rl.optim import FastAdam
from genrob.rl.sac_backend import SACState
from genrob.rl.sac_by_hand import HandWrittenUpdate


def supported(state: SACState) -> str | None:
    """None if ``CompiledUpdate`` can run updates of this state (the hand-written update applies, and every
    optimizer is a plain ``FastAdam`` whose step the graph can write out), else the reason it cannot."""
    reason = sac_by_hand.supported(state)
    if reason is not None:
        return reason
    for opt in (state.critic_opt, state.actor_opt, state.alpha_opt):
        if opt is None:
            continue
        if type(opt) is not FastAdam:
            return "an optimizer is not FastAdam (fused_adam=False)"
        group = opt.param_groups[0]
        if group["weight_decay"] or group["amsgrad"] or group["maximize"]:
            return "an optimizer uses weight decay, AMSGrad or maximize"
    return None


class CompiledUpdate(HandWrittenUpdate):
    """``HandWrittenUpdate`` whose arithmetic runs as one compiled graph once every optimizer has its state."""

    def __init__(self, state: SACState):
        reason = supported(state)
        if reason is not None:
            raise ValueError(f"the compiled SAC update does not apply: {reason}")
        super().__init__(state)
        opts = [(state.critic_opt, [p for ps in self.critic_params for p in ps]), (state.actor_opt, self.actor_params)]
        if state.alpha_opt is not None:
            opts.append((state.alpha_opt, [state.log_alpha]))
        for opt, params in opts:  # the graph hands each optimizer its gradients in this order
            if [id(p) for p in opt.param_groups[0]["params"]] != [id(p) for p in params]:
                raise ValueError("an optimizer's parameters are not in the order the update computes their gradients")
        # cpp_wrapper: the calls between kernels from generated C++ rather than Python (~3 % of an update here).
        self._compiled = torch.compile(self._arithmetic, fullgraph=True, dynamic=False, options={"cpp_wrapper": True})
        self._checked: set[tuple] = set()

    def _signature(self, batch, noise, actor_turn: bool, anchor) -> tuple:
        """Everything a graph of this update is specialised on that can differ between calls: which branches run,
        the shapes and dtypes of what comes in, and the Python numbers the graph holds as constants (discount,
        Polyak factor, entropy target, each optimizer's hyper-parameters). A changed learning rate does reach an
        old graph otherwise (tested); changed batch shapes and keys were seen caught by the guards dynamo still
        runs, and are kept here so as not to depend on that."""
        state, cfg = self.state, self.state.cfg
        opts = tuple((o.param_groups[0]["lr"], o.param_groups[0]["betas"], o.param_groups[0]["eps"])
                     for o in (state.critic_opt, state.actor_opt, state.alpha_opt) if o is not None)
        return (actor_turn, anchor is None, tuple((k, v.shape, v.dtype) for k, v in batch.items()), noise.shape,
                self.actor_w.head[0].dtype, self.critic_w[0].head[0].dtype, cfg.gamma, cfg.tau,
                state.target_entropy, opts)

    def _ready(self, actor_turn: bool) -> bool:
        """Whether every optimizer this update steps has made its state (its first step runs eager)."""
        state = self.state
        opts = [state.critic_opt] + ([state.actor_opt, state.alpha_opt] if actor_turn else [])
        return all(opt is None or opt.moments() is not None for opt in opts)

    def _run(self, batch, noise, actor_turn: bool, anchor: float | None) -> dict[str, torch.Tensor]:
        if self._compiled is None or not self._ready(actor_turn):
            return self._arithmetic(batch, noise, actor_turn, anchor)
        if anchor is not None:  # a tensor, so its decay does not make a new graph each update
            anchor = torch.tensor(anchor, dtype=batch["obs"].dtype)
        try:
            signature = self._signature(batch, noise, actor_turn, anchor)
            if signature in self._checked:
                # A call like one that already passed every guard: only the guards that tell this update's graphs
                # apart run. Dynamo's full check walks every tensor and module the update reads, ~6 % of an update
                # here; what could make an old graph wrong for this call is in the signature above (the tensors
                # the graph reads are fetched afresh each call, and their layout is checked in __call__).
                with torch.compiler.set_stance("default", skip_guard_eval_unsafe=True):
                    return self._compiled(batch, noise, actor_turn, anchor)
            out = self._compiled(batch, noise, actor_turn, anchor)  # every guard: compiles or picks the graph
            self._checked.add(signature)
            return out
        except Exception as err:  # noqa: BLE001 - no compiler, or inductor cannot lower something: run eager
            warnings.warn(f"compiling the SAC update failed, so it runs eager from here on ({type(err).__name__}: "
                          f"{str(err).strip().splitlines()[0] if str(err).strip() else ''})", stacklevel=2)
            self._compiled = None
            return self._arithmetic(batch, noise, actor_turn, anchor)

    def _apply(self, opt: torch.optim.Optimizer, params: list[torch.Tensor], grads: list[torch.Tensor]) -> None:
        if torch.compiler.is_compiling():
            _adam(opt, params, grads)
        else:
            super()._apply(opt, params, grads)


def _adam(opt: FastAdam, params: list[torch.Tensor], grads: list[torch.Tensor]) -> None:
    """Adam's step (Kingma & Ba 2015, as ``torch.optim.Adam`` states it) on ``opt``'s own state tensors, in
    traceable operations. Written here because the fused kernel ``FastAdam`` calls cannot be traced, and
    torch.optim's functional ``adam`` fails to trace on CPU step counters in this torch (2.13)."""
    group = opt.param_groups[0]
    beta1, beta2 = group["betas"]
    lr, eps = group["lr"], group["eps"]
    exp_avgs, exp_avg_sqs, steps = opt.moments()
    for p, g, m, v, step in zip(params, grads, exp_avgs, exp_avg_sqs, steps, strict=True):
        # Flat views: inductor (torch 2.13) drops in-place updates of a 0-d tensor by another 0-d tensor (the
        # temperature's moments kept their old values: tests/rl/test_sac_compiled.py), and 1-d views are exact.
        p, m, v, g = p.view(-1), m.view(-1), v.view(-1), g.reshape(-1)
        step.add_(1)
        m.lerp_(g, 1 - beta1)
        v.mul_(beta2).addcmul_(g, g, value=1 - beta2)
        t = step.double()  # the bias corrections in double, as the fused kernel computes them
        step_size = (lr / (1 - beta1 ** t)).to(p.dtype)
        bias_correction2_sqrt = (1 - beta2 ** t).sqrt().to(p.dtype)
        p.sub_(step_size * m / (v.sqrt() / bias_correction2_sqrt + eps))


sac_backend.register(sac_backend.Backend(
    name="compiled", preference=20,
    enabled=lambda cfg, compile_choice: bool(cfg.hand_gradients) and compile_choice.compiled,
    supported=supported, build=CompiledUpdate))
