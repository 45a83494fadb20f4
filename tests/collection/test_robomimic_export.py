"""robomimic-ready data: env_args rebuilds the env, and the export is what robomimic reads.

robomimic 0.5 is not on PyPI (0.3.0 there needs mujoco_py), so these tests reproduce, from
robomimic 0.5's source, how ``EnvUtils.create_env_from_metadata`` builds the env from
``env_args``, the loop of ``scripts/dataset_states_to_obs.py`` and how ``SequenceDataset``
reads a file (``load_demo_info`` with a filter key, ``load_dataset_in_memory``).
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest

from robosuite_sa.collection import CollectionSettings, Collector
from robosuite_sa.collection.export import SA_STREAMS, export_robomimic, make_env_from_env_args
from robosuite_sa.envs.oracle import Oracle
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.scripts.collect import main as collect_main

pytestmark = pytest.mark.sim


class OracleSource:
    """The scripted oracle as the collector's operator."""

    operator = "sim"

    def __init__(self, env: Any) -> None:
        self.env = env
        self.oracle: Oracle | None = None

    def start(self) -> None:
        self.oracle = Oracle(self.env)

    def action(self, hud: Any) -> Any:
        return self.oracle.act()

    def end_reason(self) -> str:
        return "save"


@pytest.fixture(scope="module")
def seasoning_demo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One Seasoning demo collected through the collector (env built from its settings)."""
    directory = tmp_path_factory.mktemp("seasoning") / "demos"
    settings = CollectionSettings(task="Seasoning", mode="teleop", device="sim", horizon=400)
    collector = Collector(directory, settings)
    collector.source = OracleSource(collector.env)
    report = collector.run(1, max_attempts=1)
    collector.close()
    assert report.kept == 1
    return directory / "demo.hdf5"


@pytest.fixture(scope="module")
def seasoning_export(seasoning_demo: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The robomimic export of the Seasoning demo by the command line (its defaults are
    export_robomimic's: valid fraction 0.1, seed 0, rewards as collected)."""
    out = tmp_path_factory.mktemp("seasoning_export") / "robomimic.hdf5"
    assert collect_main(["export", str(seasoning_demo), "--robomimic", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def seasoning_env(seasoning_demo: Path) -> Iterator[Any]:
    """The env of the demo's ``env_args``, made as robomimic's create_env_from_metadata makes
    it (its robosuite.make call); the reference loop below resets it to each demo."""
    with h5py.File(seasoning_demo, "r") as f:
        env_args = json.loads(f["data"].attrs["env_args"])
    env = make_env_from_env_args(env_args)
    yield env
    env.close()


def test_env_args_records_every_kwarg_and_rebuilds_the_env(
    seasoning_demo: Path, seasoning_env: Any
) -> None:
    with h5py.File(seasoning_demo, "r") as f:
        env_args = json.loads(f["data"].attrs["env_args"])
        env_info = json.loads(f["data"].attrs["env_info"])
    assert env_args["env_name"] == "Seasoning" and env_args["type"] == 1
    kwargs = env_args["env_kwargs"]
    assert kwargs["reward_shaping"] is True and kwargs["control_freq"] == 20
    assert kwargs["ignore_done"] is True and kwargs["seed"] == 0
    assert kwargs["robots"] == env_info["robots"] == ["Panda"]
    assert kwargs["controller_configs"] == env_info["controller_configs"]
    env = seasoning_env  # make_env_from_env_args(env_args): create_env_from_metadata's call
    assert type(env).__name__ == "Seasoning" and env.reward_shaping and env.control_freq == 20


def _robomimic_states_to_obs(path: Path, env: Any) -> dict[str, dict[str, Any]]:
    """robomimic 0.5's dataset_states_to_obs (done_mode 2, shaped rewards as collected), with
    its EnvRobosuite.reset_to and get_observation, on every demo of ``path``, in ``env`` (made
    from the file's ``env_args``)."""
    from robosuite_sa.collection.export import robomimic_observation

    with h5py.File(path, "r") as f:
        out = {}
        for ep in f["data"]:
            states, actions = f[f"data/{ep}/states"][()], f[f"data/{ep}/actions"][()]
            env.set_ep_meta(json.loads(f[f"data/{ep}"].attrs["ep_meta"]))
            env.reset()
            env.reset_from_xml_string(env.edit_model_xml(f[f"data/{ep}"].attrs["model_file"]))
            env.sim.reset()
            env.sim.set_state_from_flattened(states[0])
            env.sim.forward()
            obs = robomimic_observation(env)
            traj: dict[str, list[Any]] = {"obs": [], "next_obs": [], "rewards": [], "dones": []}
            for t in range(1, len(states) + 1):
                if t == len(states):
                    raw, _, _, _ = env.step(actions[t - 1])
                    next_obs = {k: np.atleast_1d(np.array(raw[k])) for k in obs if k in raw}
                    next_obs["object"] = np.array(raw["object-state"])
                else:
                    env.sim.set_state_from_flattened(states[t])
                    env.sim.forward()
                    next_obs = robomimic_observation(env)
                traj["rewards"].append(env.reward())
                traj["dones"].append(int(t == len(states) or env._check_success()))
                traj["obs"].append(obs)
                traj["next_obs"].append(next_obs)
                obs = next_obs
            out[ep] = traj
    return out


def test_export_matches_robomimics_loop_and_the_recorded_streams(
    seasoning_demo: Path, seasoning_export: Path, seasoning_env: Any
) -> None:
    out = seasoning_export
    reference = _robomimic_states_to_obs(seasoning_demo, seasoning_env)
    with h5py.File(seasoning_demo, "r") as src, h5py.File(out, "r") as f:
        demo, recorded = f["data/demo_1"], src["data/demo_1"]
        steps = int(demo.attrs["num_samples"])
        assert steps == len(recorded["actions"]) > 100
        ref = reference["demo_1"]
        for key in ("object", "robot0_eef_pos", "robot0_joint_pos"):
            np.testing.assert_array_equal(
                demo[f"obs/{key}"][()], np.array([o[key] for o in ref["obs"]]), err_msg=key
            )
            np.testing.assert_array_equal(
                demo[f"next_obs/{key}"][: steps - 1],
                np.array([o[key] for o in ref["next_obs"][:-1]]),
                err_msg=key,
            )
        np.testing.assert_array_equal(demo["rewards"][()], ref["rewards"])
        np.testing.assert_array_equal(demo["dones"][()], ref["dones"])
        # the restored states give what the live env said while collecting
        np.testing.assert_array_equal(demo["rewards"][()], recorded["rewards"][()])
        phases = [p.decode() for p in recorded["phase"][()]]
        env_phases = ("reach_item", "carry_to_target", "return", "done")
        want = [env_phases.index(p) for p in phases]
        start, stop = json.loads(f["data"].attrs["object_layout"])["phase_index"]
        assert demo["obs/object"][:, start:stop].ravel().tolist() == want
        assert len(set(want)) == 4  # every phase
        # done: at success (reward 1.0 after the step) and at the end
        success = np.isclose(recorded["rewards"][()], 1.0)
        assert demo["dones"][()].tolist() == [int(s) for s in success[:-1]] + [1]
        assert demo["dones"][()].sum() > 1
        for name in SA_STREAMS:
            np.testing.assert_array_equal(demo[name][()], recorded[name][()], err_msg=name)
        assert f["mask/train"][()].tolist() == [b"demo_1"] and len(f["mask/valid"]) == 0


def test_robomimics_sequence_dataset_reads_the_export(
    sim_collection: tuple[Path, Any], tmp_path: Path
) -> None:
    directory, _ = sim_collection
    out = tmp_path / "reach.hdf5"
    result = export_robomimic(directory / "demo.hdf5", out, valid_fraction=0.5, seed=1)
    assert sorted(result.train + result.valid) == ["demo_1", "demo_2"] and len(result.valid) == 1
    obs_keys = ("object", "robot0_eef_pos", "robot0_gripper_qpos")
    dataset_keys = ("actions", "rewards", "dones", "human_actions", "alpha")
    f = h5py.File(out, "r")
    try:
        assert json.loads(f["data"].attrs["env_args"])["env_name"] == "ReachCube"
        for split in ("train", "valid"):
            # SequenceDataset.load_demo_info(filter_by_attribute=split)
            demos = [e.decode("utf-8") for e in np.array(f[f"mask/{split}"][:])]
            demos = [demos[i] for i in np.argsort([int(e[5:]) for e in demos])]
            assert demos == list(getattr(result, split))
            total = 0
            for ep in demos:  # load_dataset_in_memory
                n = f[f"data/{ep}"].attrs["num_samples"]
                loaded = {k: f[f"data/{ep}/obs/{k}"][()] for k in obs_keys}
                loaded_next = {k: f[f"data/{ep}/next_obs/{k}"][()] for k in obs_keys}
                others = {k: f[f"data/{ep}/{k}"][()].astype("float32") for k in dataset_keys}
                assert all(len(v) == n for v in (*loaded.values(), *loaded_next.values()))
                assert all(len(v) == n for v in others.values())
                np.testing.assert_array_equal(loaded["object"][1:], loaded_next["object"][:-1])
                assert others["dones"][-1] == 1 and others["rewards"][-1] > 0
                total += n
            assert total > 0
        lengths = [f[f"data/{d}"].attrs["num_samples"] for d in f["data"]]
        assert f["data"].attrs["total"] == sum(lengths)
    finally:
        f.close()


def test_export_refuses_bad_arguments(seasoning_demo: Path, tmp_path: Path) -> None:
    with pytest.raises(InvalidConfig, match="valid_fraction"):
        export_robomimic(seasoning_demo, tmp_path / "x.hdf5", valid_fraction=1.0)
    with pytest.raises(InvalidConfig, match="overwrite its source"):
        export_robomimic(seasoning_demo, seasoning_demo)
    assert collect_main(["export", str(tmp_path / "missing.hdf5"), "--robomimic", "o.hdf5"]) == 2


class RobomimicEnvRobosuite:
    """The parts of robomimic 0.5's ``EnvRobosuite`` (``envs/env_robosuite.py``) a rollout uses,
    reproduced from its source: the kwargs ``__init__`` forces and the observables it
    activates, ``reset_to`` with a model and episode metadata, ``step`` and
    ``get_observation`` (no cameras: no image keys)."""

    def __init__(self, env_meta: dict[str, Any]) -> None:
        import robosuite

        kwargs = dict(env_meta["env_kwargs"])
        kwargs.update(
            has_renderer=False,
            has_offscreen_renderer=False,
            ignore_done=True,
            use_object_obs=True,
            use_camera_obs=False,
            camera_depths=False,
        )
        self.env = robosuite.make(env_meta["env_name"], **kwargs)
        for name in self.env.observation_names:
            if "joint_pos" in name or "eef_vel" in name:
                self.env.modify_observable(observable_name=name, attribute="active", modifier=True)

    def get_observation(self, di: dict[str, Any] | None = None) -> dict[str, np.ndarray]:
        if di is None:
            di = self.env._get_observations(force_update=True)
        ret = {"object": np.array(di["object-state"])}
        for robot in self.env.robots:
            pf = robot.robot_model.naming_prefix
            for k in di:
                if k.startswith(pf) and k not in ret and not k.endswith("proprio-state"):
                    ret[k] = np.array(di[k])
        return ret

    def reset_to(self, model: str, ep_meta: str, state: np.ndarray) -> dict[str, np.ndarray]:
        self.env.set_ep_meta(json.loads(ep_meta))
        self.env.reset()
        self.env.reset_from_xml_string(self.env.edit_model_xml(model))
        self.env.sim.reset()
        self.env.sim.set_state_from_flattened(state)
        self.env.sim.forward()
        return self.get_observation()

    def step(self, action: np.ndarray) -> tuple[dict[str, np.ndarray], float, bool, Any]:
        obs, reward, _, info = self.env.step(action)
        return self.get_observation(obs), reward, False, info


def test_every_exported_key_is_what_robomimics_wrapper_hands_a_policy_at_rollout(
    seasoning_export: Path,
) -> None:
    """A policy trained on all the export's keys can be rolled out: robomimic's wrapper, run
    live from the demo's first state with its actions, gives each key at each step, with the
    exported values (the task's goals and phase inside ``object``, where ``object_layout``
    says). Before, ``goal_pos``, ``phase_index`` and ``object_pos`` were keys of their own that
    the wrapper never hands over, and a step's observations were of one substep into the step
    (the end effector up to 1.2 cm, the phase one step behind the restored state's)."""
    with h5py.File(seasoning_export, "r") as f:
        demo = f["data/demo_1"]
        keys = sorted(demo["obs"])
        exported = {k: demo[f"obs/{k}"][()] for k in keys}
        states, actions = demo["states"][()], demo["actions"][()]
        model, ep_meta = demo.attrs["model_file"], demo.attrs["ep_meta"]
        env_args = json.loads(f["data"].attrs["env_args"])
        layout = json.loads(f["data"].attrs["object_layout"])
    rm_env = RobomimicEnvRobosuite(env_args)
    try:
        live = [rm_env.reset_to(model, ep_meta, states[0])]
        assert sorted(live[0]) == keys  # every exported key, and nothing the export lacks
        for action in actions[:-1]:
            live.append(rm_env.step(action)[0])
        env = rm_env.env
        assert list(layout) == ["goal_pos", "phase_index", "object_pos"]
        assert layout["object_pos"][1] == exported["object"].shape[1]
        assert layout["object_pos"][1] - layout["object_pos"][0] == 3 * len(env.object_names)
    finally:
        rm_env.env.close()
    for key in keys:
        rollout = np.array([obs[key] for obs in live])
        assert rollout.shape == exported[key].shape, key
        np.testing.assert_array_equal(rollout, exported[key], err_msg=key)
    phase = slice(*layout["phase_index"])
    assert len(np.unique(exported["object"][:, phase])) == 4  # the rollout went through every phase
