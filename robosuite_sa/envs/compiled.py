"""Compile a scene's MJCF once per process and give each reset a copy of the compiled model.

robosuite resets with ``hard_reset=True`` by default: every reset rebuilds the scene's XML and
compiles it again with ``mujoco.MjModel.from_xml_string``, although a task's XML is the same on
every reset (its placements and intent are drawn into the state after the model is built).
Compiling the kitchen (meshes, textures, 60 MB of model) is most of a reset; copying a compiled
model (``mj_copyModel``) is a memcpy. The copy keeps every env's model its own, since
:func:`~robosuite_sa.render.context.cheap_model_settings` and the goal markers edit it. A copy
of a model compiled from the same XML simulates bit for bit as a fresh compile does.

One thing of MuJoCo's depends on which XML was compiled last: ``mj_saveLastXML``, which
robosuite's ``sim.model.get_xml()`` (the ``model_file`` of every recorded demonstration) uses
to write the model back as MJCF. :class:`CompiledModel` loads its own XML again just before it
saves, so ``get_xml()`` gives what it gave after a fresh compile, whatever was compiled since
(without this, two envs in one process gave each other's XML).

robosuite also compiles each robot on its own (robot and gripper, without the scene) whenever it
loads the robot, on every hard reset: ``Robot.load_model`` ends with
``RobotModel.set_mujoco_model()``, which compiles the robot's MJCF to fill
``robot_model.mujoco_model`` (a model none of robosuite 1.5.2's arm controllers read, nor
robosuite-sa). That compile was about 0.08 s of a Panda reset's 0.18 s. :func:`robot_models_cached`
fills it with the robot's model compiled once per process from the same XML string robosuite
would compile (``get_model`` compiles ``get_xml()``), so the attribute holds what a fresh
compile gives. It is one object for every robot of that XML, not a copy each (a copy of the
Panda's 44 MB of meshes took 0.06 s): nothing edits it, where the scene models above are edited.
"""

from __future__ import annotations

import copy
import hashlib
import threading
from collections import OrderedDict
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import mujoco
from robosuite.utils.binding_utils import MjData, MjModel, MjSim

__all__ = [
    "CACHE_SIZE",
    "CompiledModel",
    "cache_info",
    "clear_cache",
    "compiled_sim",
    "robot_model",
    "robot_models_cached",
]

CACHE_SIZE = 8
"""Compiled models kept per process: one per scene XML, and a scene's XML differs with the robot
and gripper (the kitchen's tasks share one with a given robot; ReachCube has its own). A kitchen
model is about 60 MB; a process that uses one robot keeps two."""

_cache: OrderedDict[bytes, mujoco.MjModel] = OrderedDict()
_lock = threading.Lock()
_counts = {"hits": 0, "misses": 0}

ROBOT_CACHE_SIZE = 8
"""Robot-only models kept per process (one per robot and gripper; each a few MB)."""

_robot_cache: OrderedDict[bytes, mujoco.MjModel] = OrderedDict()
_robot_patch = threading.RLock()


class CompiledModel(MjModel):
    """robosuite's model binding whose :meth:`get_xml` names this model's XML, not the last one
    MuJoCo compiled."""

    def __init__(self, model: mujoco.MjModel, xml: str, key: bytes) -> None:
        super().__init__(model)
        self._xml = xml
        self.xml_key = key
        """The SHA-256 of the XML: two models with one key are copies of one compiled model
        (the same meshes and textures)."""

    def get_xml(self) -> str:
        """The model as MJCF, as ``mj_saveLastXML`` writes it after compiling this XML."""
        with _lock:  # MuJoCo's last-loaded XML is one global
            mujoco.MjModel.from_xml_string(self._xml)
            return str(super().get_xml())


class _CompiledSim(MjSim):
    def __init__(self, model: mujoco.MjModel, xml: str, key: bytes) -> None:
        # MjSim.__init__ with the binding above (robosuite 1.5.2 sets these three attributes).
        self.model = CompiledModel(model, xml, key)
        self.data = MjData(self.model)
        self._render_context_offscreen = None

    def free(self) -> None:
        """robosuite 1.5.2's ``MjSim.free`` (every hard reset and ``close`` call it) without its
        ``gc.collect()``: a full collection on every reset, 0.1 s in a small process and
        0.3-0.4 s in a test worker or a study driver with a large heap (a third of the test
        suite's CPU). It was there for reference cycles that kept an old sim alive; this sim
        is in none (``render_in_own_context`` holds it weakly), and the attributes deleted
        here release its model and data at once even if something still holds the sim."""
        del self._render_context_offscreen
        del self.data
        del self.model


def compiled_sim(xml: str) -> MjSim:
    """An ``MjSim`` of ``xml`` (what ``MjSim.from_xml_string`` gives), compiled once per process."""
    model, key = _compiled(_cache, xml, CACHE_SIZE, _counts)
    return _CompiledSim(copy.copy(model), xml, key)


def robot_model(xml: str) -> mujoco.MjModel:
    """A robot's own ``mujoco.MjModel`` of ``xml`` (what ``MujocoXML.get_model()`` returns),
    compiled once per process and shared: read it, do not edit it."""
    return _compiled(_robot_cache, xml, ROBOT_CACHE_SIZE)[0]


def _compiled(
    cache: OrderedDict[bytes, mujoco.MjModel],
    xml: str,
    size: int,
    counts: dict[str, int] | None = None,
) -> tuple[mujoco.MjModel, bytes]:
    """The model of ``xml`` in ``cache`` (compiled now if it is not there), and its key; the
    cache keeps the ``size`` most recently used."""
    key = hashlib.sha256(xml.encode()).digest()
    with _lock:
        model = cache.get(key)
        hit = model is not None
        if model is None:
            model = mujoco.MjModel.from_xml_string(xml)
            cache[key] = model
            while len(cache) > size:
                cache.popitem(last=False)
        else:
            cache.move_to_end(key)
        if counts is not None:
            counts["hits" if hit else "misses"] += 1
    return model, key


def _set_mujoco_model(self: Any, mujoco_model: mujoco.MjModel | None = None) -> None:
    """robosuite 1.5.2's ``RobotModel.set_mujoco_model``, with the compile from the cache."""
    self.mujoco_model = mujoco_model if mujoco_model is not None else robot_model(self.get_xml())


@contextmanager
def robot_models_cached() -> Iterator[None]:
    """While held, robosuite's robots take their own model from :func:`robot_model`.

    ``RobotModel.set_mujoco_model`` is replaced for the duration (robosuite gives no other
    way in: ``Robot.load_model`` makes the robot model and compiles it in one call); the lock
    keeps two threads' envs from restoring each other's replacement.
    """
    from robosuite.models.robots.robot_model import RobotModel

    with _robot_patch:
        original = RobotModel.__dict__["set_mujoco_model"]
        RobotModel.set_mujoco_model = _set_mujoco_model  # type: ignore[method-assign]
        try:
            yield
        finally:
            RobotModel.set_mujoco_model = original  # type: ignore[method-assign]


def cache_info() -> dict[str, int]:
    """``hits``, ``misses`` and ``size`` of this process's cache."""
    with _lock:
        return {**_counts, "size": len(_cache)}


def clear_cache() -> None:
    """Forget every compiled model (the next reset of each task compiles again)."""
    with _lock:
        _cache.clear()
        _robot_cache.clear()
        _counts.update(hits=0, misses=0)
