"""The fine-tuning levers of a recipe that does no harm, one option each, all off by default.

``genrob finetune --recipe.*`` (docs/learning.md § A fine-tuning recipe that does no harm). Each lever is an
ablation row of ``experiments/grids/adapt-ablation.toml``; the two levers that live in ``SACConfig`` are the
anchor's floor (``--sac.anchor-floor``) and the critic warm-up (``--sac.actor-delay``). The defaults reproduce the
paper's recipe draw for draw (tests/test_pinned_behaviour.py). ``genrob.rl.finetune`` turns the options into
what the env builders and the trainer take (:func:`env_kwargs`, :func:`prior_plan`, and the helpers of
``genrob.rl.shaping``); the pieces live in ``genrob.rl.shaping``, ``genrob.rl.prior``, ``genrob.rl.cabinet_sets``
and ``genrob.rl.selection``.
"""

from __future__ import annotations

from dataclasses import dataclass

from genrob.rl import cabinet_sets
from genrob.rl.prior import PriorPlan, PriorSource
from genrob.rl.shaping import RewardChoice, ShapingChoice

#: Added to the training seed for the validation episodes' evaluation seed (the test evaluation uses 10_000).
VALIDATION_SEED_OFFSET = 20_000


@dataclass
class RecipeConfig:
    """Fine-tuning levers: reward terms, a prior buffer, fresh cabinets, "do no harm" early stopping."""

    reward: RewardChoice = "follower"
    """Which reward terms the robot's runs learn from: 'follower' (w_ms R_ms + w_ik R_ik as --follower-kwargs
    set them: the paper's recipe), 'task' (the task's own reward executed by the robot, w_ms R_ms: w_ik = 0) or
    'by-mode' ('task' for --embodiment physical, whose success ignores IK feasibility, so a per-step R_ik can
    move the optimum; 'follower' kinematically, where the strict rule's success needs every step feasible).
    The evaluation envs get the same terms."""
    shaping: ShapingChoice = "none"
    """Potential-based shaping added to the training reward, F = gamma Phi(s') - Phi(s) with gamma the SAC
    discount, Phi 0 at a termination (keeps the optimal policy: Ng, Harada & Russell 1999): 'none', 'tracking'
    (Phi = -shaping_scale * info['tracking_error'], m: the servos' lag) or 'contact' (Phi = -shaping_scale *
    info['robot_contacts']: robot links touching furniture); both need --embodiment physical. Training envs
    only: evaluation rewards stay unshaped (``genrob.rl.shaping``)."""
    shaping_scale: float = 10.0
    """Reward units per metre of tracking error ('tracking') or per robot-link contact ('contact') in Phi."""
    prior_steps: int = 0
    """Transitions of the base policy's own (the starting actor, sampling its own actions, no action noise)
    collected with the robot before fine-tuning into a prior buffer that is never overwritten (RLPD, WSRL;
    ``genrob.rl.prior``). Not counted in --train.total-steps. 0 = no prior buffer."""
    prior_source: PriorSource = "base"
    """Who acts while the prior buffer is filled: 'base' (the starting actor, sampling its own actions: WSRL) or
    'expert' (the task's scripted expert executed by the same robot: demonstrations, as RLPD mixes them in). Only
    with prior_steps > 0; 'expert' needs --env.vectorization sync and a task with an expert (drawer, door, chair)."""
    prior_share: float = 0.5
    """Fraction of every batch drawn from the prior buffer, round(prior_share * batch_size) rows (0.5 as in
    RLPD); the rest from the online replay buffer. Only with prior_steps > 0."""
    clone_updates: int = 0
    """Behaviour-cloning steps of the actor on the prior buffer before online fine-tuning (after the base's
    validation at step 0, so the base stays the first candidate): the actor's trainable weights fit the prior
    rows' actions by mean squared error, the critic untouched, and the anchor (``--sac.anchor-weight``) then holds
    the cloned actor instead of the base (DAPG's pre-training, ``genrob.rl.demo_clone``). Meant for
    ``prior_source = 'expert'``. Only with prior_steps > 0; 0 = no cloning."""
    clone_lr: float = 1e-3
    """Adam learning rate of the cloning steps."""
    expert_gain: float | None = None
    """With prior_source 'expert': the scripted expert's speed, the fraction of the remaining joint error it servos
    per step (``genrob expert-demo --gain``; lower is slower: a slow robot base keeps up with a slower expert).
    None = the expert's default (0.6)."""
    fresh_cabinets: int = 0
    """Train on the 15 train cabinets plus this many procedural cabinets drawn for the run from a seed range
    disjoint from train, test and validation (``genrob.rl.cabinet_sets``; the drawer task). 0 = the 15 train
    cabinets only."""
    early_stopping: bool = False
    """"Do no harm": validate on cabinets outside both splits (the base before any update included), keep the
    best policy by validation success (ties to the earlier: the base wins ties), write it as the run's policy/
    (the last one as policy_last/) and run the final test evaluation on it; eval.json's ``selection`` says which
    step was chosen (``genrob.rl.selection``). The test cabinets are never read for the choice."""
    validation_cabinets: int = 10
    """With early_stopping: the validation cabinets, the first N of the fixed validation seeds 20000, 20001, ...
    (``genrob.rl.cabinet_sets``; at most 100)."""
    validation_every: int = 10_000
    """With early_stopping: environment steps between validations (plus step 0 and the last step)."""
    validation_episodes: int = 20
    """With early_stopping: episodes per validation, always the same ones (evaluation seed = train seed +
    20000)."""
    selection_margin: float = 0.0
    """With early_stopping: a policy after the base is kept only at a validation success of at least the base's
    plus this much (0: any strict gain; e.g. 0.06 is three episodes in fifty, about one standard error at 80 %)."""
    confirm_episodes: int = 0
    """With early_stopping: before a step after the base replaces it, the step and the base run this many other
    episodes of the validation cabinets (another evaluation seed), and the step is kept only if it beats the base
    there by the margin as well; else the base is the run's policy. 0 = no confirmation. The best of several
    validations of one fixed episode set is biased up; this second draw is not (docs/results.md § "The do-no-harm
    recipe")."""

    def __post_init__(self):
        if self.prior_steps < 0 or self.fresh_cabinets < 0:
            raise ValueError("recipe.prior_steps and recipe.fresh_cabinets must be >= 0")
        if self.clone_updates < 0 or not self.clone_lr > 0:
            raise ValueError(f"recipe.clone_updates must be >= 0 and recipe.clone_lr > 0, got {self.clone_updates} "
                             f"and {self.clone_lr}")
        if self.clone_updates and not self.prior_steps:
            raise ValueError("recipe.clone_updates clones the prior buffer's rows: it needs recipe.prior_steps > 0")
        if self.confirm_episodes < 0:
            raise ValueError(f"recipe.confirm_episodes must be >= 0, got {self.confirm_episodes}")
        if not 0.0 <= self.selection_margin < 1.0:
            raise ValueError(f"recipe.selection_margin must lie in [0, 1), got {self.selection_margin}")
        if not 0.0 <= self.prior_share <= 1.0:
            raise ValueError(f"recipe.prior_share must lie in [0, 1], got {self.prior_share}")


def env_kwargs(recipe: RecipeConfig, task: str, train_kwargs: dict, eval_kwargs: dict,
               seed: int) -> tuple[dict, dict | None]:
    """(training env kwargs, validation env kwargs or None): the train cabinets plus the fresh ones where
    ``fresh_cabinets`` > 0; the validation cabinets in the evaluation env's settings where ``early_stopping``."""
    if recipe.fresh_cabinets:
        train_kwargs = cabinet_sets.train_kwargs_with_fresh(task, train_kwargs, recipe.fresh_cabinets, seed)
    val = cabinet_sets.validation_kwargs(task, eval_kwargs, recipe.validation_cabinets) if recipe.early_stopping \
        else None
    return train_kwargs, val


def prior_plan(recipe: RecipeConfig) -> PriorPlan | None:
    """The trainer's prior buffer plan, or None without ``prior_steps``."""
    if not recipe.prior_steps:
        return None
    return PriorPlan(recipe.prior_steps, recipe.prior_share, recipe.prior_source, recipe.clone_updates,
                     recipe.clone_lr, recipe.expert_gain)
