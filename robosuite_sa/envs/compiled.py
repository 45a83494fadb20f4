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

Between processes, each robot's own model is also kept on disk as MuJoCo's binary model (MJB,
``mj_saveModel``), in :func:`disk_cache_dir`: a new process (an app, a study's worker, a test's
subprocess) loads the Panda's in about 0.1 s where compiling it took 0.5 s. A file is named by
the SHA-256 of the XML together with MuJoCo's and robosuite's versions, so another XML or another
version is another file; it is written to a temporary name and renamed, so a reader sees a whole
file or none; one that does not load (cut short, damaged) is compiled again and replaced. A loaded
model is the compiled one to the byte (``mj_saveModel`` of both is equal) but for
``mjModel.signature``, which MJB does not keep (it loads as 0). That is why the scene models are
not kept on disk: ``mj_saveLastXML`` copies the model's values into the XML it writes only when the
signatures match, so a scene loaded from MJB gave ``get_xml()`` without the env's edits (no
``offsamples="0"``, every recorded demo's ``model_file`` different). The directory keeps the
:data:`DISK_CACHE_FILES` most recently used files.
"""

from __future__ import annotations

import copy
import hashlib
import logging
import os
import tempfile
import threading
from collections import OrderedDict
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import robosuite
from robosuite.utils.binding_utils import MjData, MjModel, MjSim

__all__ = [
    "CACHE_SIZE",
    "CompiledModel",
    "cache_info",
    "clear_cache",
    "compiled_sim",
    "disk_cache_dir",
    "robot_model",
    "robot_models_cached",
]

logger = logging.getLogger(__name__)

CACHE_SIZE = 8
"""Compiled models kept per process: one per scene XML, and a scene's XML differs with the robot
and gripper (the kitchen's tasks share one with a given robot; ReachCube has its own). A kitchen
model is about 60 MB; a process that uses one robot keeps two."""

_cache: OrderedDict[bytes, mujoco.MjModel] = OrderedDict()
_lock = threading.Lock()
_counts = {"hits": 0, "misses": 0}

ROBOT_CACHE_SIZE = 8
"""Robot-only models kept per process (one per robot and gripper; the Panda's is 42 MB)."""

_robot_cache: OrderedDict[bytes, mujoco.MjModel] = OrderedDict()
_robot_patch = threading.RLock()

DISK_CACHE_ENV = "ROBOSUITE_SA_MODEL_CACHE"
"""The environment variable naming the directory of compiled models kept between processes;
``off`` (or ``0``, or empty) keeps none."""
DISK_CACHE_FILES = 16
"""Files kept in that directory, the most recently used (one per robot and gripper; the Panda's
is 42 MB): enough for every robot the tests and studies use."""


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
        """robosuite 1.5.2's ``MjSim.free`` (``close`` and ``reset_from_xml_string`` call it,
        which ``DataCollectionWrapper`` runs at every recorded episode's start) without its
        ``gc.collect()``: a full collection each time, 0.3-0.4 s in a test worker or a study
        driver with a large heap (a third of the test suite's CPU). It was there for reference
        cycles that kept an old sim alive; this sim is in none (``render_in_own_context``
        holds it weakly), and the attributes deleted here release its model and data at once
        even if something still holds the sim."""
        del self._render_context_offscreen
        del self.data
        del self.model


def compiled_sim(xml: str) -> MjSim:
    """An ``MjSim`` of ``xml`` (what ``MjSim.from_xml_string`` gives), compiled once per process."""
    model, key = _compiled(_cache, xml, CACHE_SIZE, _counts)
    return _CompiledSim(copy.copy(model), xml, key)


def robot_model(xml: str) -> mujoco.MjModel:
    """A robot's own ``mujoco.MjModel`` of ``xml`` (what ``MujocoXML.get_model()`` returns),
    compiled once per process (and kept on disk for the next: :func:`disk_cache_dir`) and
    shared: read it, do not edit it."""
    return _compiled(_robot_cache, xml, ROBOT_CACHE_SIZE, disk=True)[0]


def _compiled(
    cache: OrderedDict[bytes, mujoco.MjModel],
    xml: str,
    size: int,
    counts: dict[str, int] | None = None,
    *,
    disk: bool = False,
) -> tuple[mujoco.MjModel, bytes]:
    """The model of ``xml`` in ``cache`` (compiled now if it is not there), and its key; the
    cache keeps the ``size`` most recently used; with ``disk``, a model not in it is loaded from
    the disk cache if it is there (and written there once compiled)."""
    key = hashlib.sha256(xml.encode()).digest()
    with _lock:
        model = cache.get(key)
        hit = model is not None
        if model is None:
            model = _load_or_compile(xml, key) if disk else mujoco.MjModel.from_xml_string(xml)
            cache[key] = model
            while len(cache) > size:
                cache.popitem(last=False)
        else:
            cache.move_to_end(key)
        if counts is not None:
            counts["hits" if hit else "misses"] += 1
    return model, key


def disk_cache_dir() -> Path | None:
    """Where compiled models are kept between processes: ``$ROBOSUITE_SA_MODEL_CACHE`` if it is
    set (``off``, ``0`` or empty: nowhere, ``None``), else ``robosuite-sa/models`` in
    ``$XDG_CACHE_HOME`` (``~/.cache`` when that is unset)."""
    value = os.environ.get(DISK_CACHE_ENV)
    if value is not None:
        return None if value.strip().lower() in ("", "0", "off") else Path(value)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "robosuite-sa" / "models"


def _disk_path(key: bytes) -> Path | None:
    directory = disk_cache_dir()
    if directory is None:
        return None
    versions = f"mujoco {mujoco.__version__} robosuite {robosuite.__version__}".encode()
    return directory / f"{hashlib.sha256(key + versions).hexdigest()[:40]}.mjb"


def _load_or_compile(xml: str, key: bytes) -> mujoco.MjModel:
    """The model of ``xml``: from the disk cache if a whole file of it is there, else compiled
    (and then written there; a cache that cannot be written is only logged)."""
    path = _disk_path(key)
    if path is not None and path.is_file():
        try:
            model = mujoco.MjModel.from_binary_path(str(path))
        except Exception as exc:  # cut short or damaged: compiled again and replaced below
            logger.warning("compiled-model cache: %s does not load (%s); compiling it", path, exc)
        else:
            with _quiet_os_errors(path, "touch"):
                os.utime(path)  # most recently used
            return model
    model = mujoco.MjModel.from_xml_string(xml)
    if path is not None:
        _store(model, path)
    return model


def _store(model: mujoco.MjModel, path: Path) -> None:
    """Write ``model`` to ``path`` whole or not at all, and keep the newest files."""
    with _quiet_os_errors(path, "write"):
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".", suffix=".mjb.tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                # into memory first: mj_saveModel to a file reports no write error (a full
                # disk gave a cut-short file), where Python's write raises OSError
                buffer = np.empty(mujoco.mj_sizeModel(model), np.uint8)
                mujoco.mj_saveModel(model, None, buffer)
                f.write(memoryview(buffer))
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
        files = sorted(path.parent.glob("*.mjb"), key=lambda f: f.stat().st_mtime, reverse=True)
        for old in files[DISK_CACHE_FILES:]:
            old.unlink(missing_ok=True)


@contextmanager
def _quiet_os_errors(path: Path, what: str) -> Iterator[None]:
    """The disk cache only saves time: a read-only or full disk, or a file another process
    removed meanwhile, is logged and the model is used from memory."""
    try:
        yield
    except OSError as exc:
        logger.debug("compiled-model cache: could not %s %s: %s", what, path, exc)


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
