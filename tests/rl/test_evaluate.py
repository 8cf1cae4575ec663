import math

from genrob.rl.evaluate import episode_quota, per_object


def test_per_object_counts_every_episode_and_rates_the_known_successes():
    episodes = [
        {"object": "door-16", "success": True},
        {"object": "door-16", "success": False},
        {"object": "door-15", "success": False},
        {"object": "door-18", "success": None},  # a task without a success flag
        {"object": None, "success": True},  # a task without objects is left out
    ]
    rows = per_object(episodes)
    assert list(rows) == ["door-15", "door-16", "door-18"]
    assert rows["door-16"] == {"episodes": 2, "success_rate": 0.5}
    assert rows["door-15"] == {"episodes": 1, "success_rate": 0.0}
    assert rows["door-18"]["episodes"] == 1 and math.isnan(rows["door-18"]["success_rate"])


def test_episode_quota_splits_evenly_first_copies_take_the_rest():
    assert episode_quota(10, 3) == [4, 3, 3] and sum(episode_quota(100, 7)) == 100
