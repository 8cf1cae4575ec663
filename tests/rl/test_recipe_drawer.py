"""The recipe on the drawer task itself (shipped base, the free hand, a few steps): every env finetune builds is
recorded, and only the final evaluation's names the test cabinets; validation runs on the validation cabinets,
training on the train cabinets plus the fresh ones."""

from __future__ import annotations

import json

from genrob.nn import adapters
from genrob.rl import cabinet_sets, finetune as finetune_module
from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
from genrob.rl.finetune import FinetuneConfig, finetune
from genrob.rl.recipe import RecipeConfig
from genrob.rl.sac import SACConfig
from genrob.scenes.procedural.named_cabinets import cabinet_ids


def test_a_drawer_run_validates_and_trains_off_the_test_cabinets(tmp_path, monkeypatch):
    built = []
    original = finetune_module.make_vector_env

    def recording(task, num_envs, kwargs, *args, **kw):
        envs = original(task, num_envs, kwargs, *args, **kw)
        ids = envs.call("get_wrapper_attr", "object_ids")[0] if hasattr(envs, "call") else None
        built.append((dict(kwargs), ids))
        return envs

    monkeypatch.setattr(finetune_module, "make_vector_env", recording)
    recipe = RecipeConfig(fresh_cabinets=3, early_stopping=True, validation_cabinets=2, validation_episodes=2,
                          validation_every=1000)
    cfg = FinetuneConfig(robot="hand", method="lora", base="shipped", adapter=adapters.AdapterConfig(rank=2, alpha=2),
                         env=EnvConfig(num_envs=2, eval_num_envs=2), sac=SACConfig(batch_size=8),
                         train=TrainConfig(total_steps=16, learning_starts=8, utd=0.5, buffer_size=1000,
                                           random_warmup=False),
                         recipe=recipe,
                         run=RunConfig(runs_dir=str(tmp_path), eval_every=0, checkpoint_every=0,
                                       final_eval_episodes=2, progress=False, tensorboard=False))
    run_dir, _ = finetune(cfg)
    test_ids = set(cabinet_ids("test"))
    test_seeds = {f"seed-{s}" for s in cabinet_sets.TEST_SEEDS}
    validation = [(k, ids) for k, ids in built if k.get("cabinet_seeds") == [20000, 20001]]
    training = [(k, ids) for k, ids in built if len(k.get("cabinet_seeds", ())) == 18]
    final = [(k, ids) for k, ids in built if k.get("split") == "test"]
    assert len(validation) == 1 and len(final) == 1 and training  # the probe and the training env
    assert len(validation) + len(training) + len(final) == len(built)
    for kwargs, ids in validation + training:
        assert "split" not in kwargs and not set(ids) & (test_ids | test_seeds)
    assert validation[0][1] == ["seed-20000", "seed-20001"]
    assert training[0][0]["cabinet_seeds"] == list(cabinet_sets.TRAIN_SEEDS) + cabinet_sets.fresh_seeds(3, 0)
    assert set(final[0][1]) == test_ids
    result = json.loads((run_dir / "eval.json").read_text())
    assert [h["step"] for h in result["selection"]["history"]] == [0, 16]
    assert result["selection"]["validation_cabinet_seeds"] == [20000, 20001]
    config = json.loads((run_dir / "config.json").read_text())
    assert config["recipe"]["early_stopping"] is True  # the run is labelled as early-stopped in its config too
