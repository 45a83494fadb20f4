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
"""

from __future__ import annotations

import copy
import hashlib
import threading
from collections import OrderedDict

import mujoco
from robosuite.utils.binding_utils import MjData, MjModel, MjSim

__all__ = ["CACHE_SIZE", "CompiledModel", "cache_info", "clear_cache", "compiled_sim"]

CACHE_SIZE = 4
"""Compiled models kept per process (the kitchen's tasks share one XML; ReachCube has its own)."""

_cache: OrderedDict[bytes, mujoco.MjModel] = OrderedDict()
_lock = threading.Lock()
_counts = {"hits": 0, "misses": 0}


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


def compiled_sim(xml: str) -> MjSim:
    """An ``MjSim`` of ``xml`` (what ``MjSim.from_xml_string`` gives), compiled once per process."""
    key = hashlib.sha256(xml.encode()).digest()
    with _lock:
        model = _cache.get(key)
        if model is None:
            _counts["misses"] += 1
            model = mujoco.MjModel.from_xml_string(xml)
            _cache[key] = model
            while len(_cache) > CACHE_SIZE:
                _cache.popitem(last=False)
        else:
            _counts["hits"] += 1
            _cache.move_to_end(key)
        own = copy.copy(model)
    return _CompiledSim(own, xml, key)


def cache_info() -> dict[str, int]:
    """``hits``, ``misses`` and ``size`` of this process's cache."""
    with _lock:
        return {**_counts, "size": len(_cache)}


def clear_cache() -> None:
    """Forget every compiled model (the next reset of each task compiles again)."""
    with _lock:
        _cache.clear()
        _counts.update(hits=0, misses=0)
