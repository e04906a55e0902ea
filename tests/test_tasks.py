"""The envs' reward and episode end as task objects (hexapod_env.envs.tasks)."""

from __future__ import annotations

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env
from hexapod_env.envs import HexapodEnv, HexapodLegEnv
from hexapod_env.envs.tasks import Task, TrackingTask, WalkingTask

ENTRY_CLASSES = {
    env_id: HexapodLegEnv if env_id.startswith("HexapodLeg") else HexapodEnv
    for env_id in hexapod_env.ENV_IDS
}
FAST = {"Hexapod-v0": {"walk_time": 1.5}, "Hexapod-v1": {"walk_time": 1.5}}


def test_each_env_composes_its_task():
    assert HexapodLegEnv.TASK is TrackingTask and HexapodEnv.TASK is WalkingTask
    assert issubclass(WalkingTask, TrackingTask) and issubclass(TrackingTask, Task)
    n = len(TrackingTask.TERMS)
    assert WalkingTask.TERMS[-n:] == TrackingTask.TERMS  # the legs' terms after the body's


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_the_task_declares_its_settings_and_the_env_takes_them(env_id):
    cls = ENTRY_CLASSES[env_id]
    assert cls.REWARD_TERMS == cls.TASK.TERMS
    for setting in cls.TASK.SETTINGS:
        assert setting.name in cls.ARGUMENTS, setting.name
        assert cls.ARGUMENTS[setting.name].rule == setting.rule
    env = gym.make(env_id, tracking_weight=0.5, **FAST.get(env_id, {})).unwrapped
    assert env.task.tracking_weight == 0.5 and env.task.env is env


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_rebuilt_env_s_task_reads_that_env(env_id, how):
    env = gym.make(env_id, **FAST.get(env_id, {})).unwrapped
    env.reset(seed=2)
    clone = pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)
    assert clone.task.env is clone and clone.task is not env.task
    if how == "pickle":
        clone.reset(seed=2)
        env.reset(seed=2)
    zero = np.zeros(env.action_space.shape, np.float32)
    for _ in range(5):
        a, b = env.step(zero), clone.step(zero)
        assert a[1] == b[1] and a[2:4] == b[2:4]
        assert {k: a[4][k] for k in env.REWARD_TERMS} == {k: b[4][k] for k in env.REWARD_TERMS}
