"""What a collection session records, and its manifest ``DIR/collection.json``.

The manifest holds the session's :class:`CollectionSettings`, the env's class name and
``env_info``, robosuite's version and the assistance config; ``--resume`` reads it back to
continue a session with the same env and mode.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from robosuite_sa.checks import check_seed, is_number
from robosuite_sa.collection.gather import check_keep
from robosuite_sa.collection.schema import DemoFileError
from robosuite_sa.errors import InvalidConfig

__all__ = [
    "DEVICES",
    "MANIFEST",
    "CollectionSettings",
    "load_settings",
    "read_manifest",
]

MANIFEST = "collection.json"
"""The session's settings file in the collection directory."""
DEVICES: tuple[str, ...] = ("gamepad", "keyboard", "sim")
"""Where the operator's actions come from; stored as each demo's ``operator`` attribute."""


@dataclass(frozen=True, kw_only=True)
class CollectionSettings:
    """What a collection session records; stored in ``DIR/collection.json``.

    The fields above ``device`` decide the env and the assistance: a resumed session must keep
    them. The others may change between runs of the same session.
    """

    task: str = "Seasoning"
    """robosuite env name of the task (Seasoning, Drink, Utensil, ReachCube)."""
    mode: str = "aligned"
    """Assistance mode: teleop, learning, communication or aligned."""
    robots: tuple[str, ...] = ("Panda",)
    """robosuite robot names (one single-arm robot); one name alone is taken as ``(name,)``,
    as ``robosuite.make(robots="Panda")`` takes it."""
    controller: str | None = None
    """robosuite composite controller name or JSON file; None: the robot's default."""
    preset: str = "paper"
    """AssistConfig preset: paper or reference."""
    device: str = "sim"
    """gamepad, keyboard or sim (simulated operator)."""
    keep: str = "success"
    """Episodes that go into demo.hdf5: success (robosuite's rule) or all."""
    seed: int = 0
    """Base seed: attempt k of the session resets the env's rng with seed + k."""
    horizon: int | None = None
    """Control steps at most per episode; None: the env's horizon with sim, unlimited else."""
    success_hold: int = 10
    """Steps recorded after the task first succeeds (robosuite's 10), then the episode ends.
    Unlike robosuite's loop the count does not restart if success lapses (ReachCube's reach
    is a moment; the simulated operator rises off the cube once it succeeded)."""
    max_fr: float | None = None
    """Pace the loop to this many steps per second; None: the control rate with a person,
    as fast as possible with sim."""
    pos_sensitivity: float = 1.0
    """Scale of the device's translation command."""
    rot_sensitivity: float = 1.0
    """Scale of the device's rotation command."""
    camera: str = "operatorview"
    """Camera shown in the window (``operatorview``: every item distinct, clear of the HUD)."""
    size: int = 512
    """Window width and height in pixels."""
    window: bool = True
    """Show a window with the camera and the HUD (gamepad and keyboard, if a display exists)."""

    ENV_FIELDS = ("task", "mode", "robots", "controller", "preset")

    def __post_init__(self) -> None:
        if isinstance(self.robots, str):
            object.__setattr__(self, "robots", (self.robots,))
        if not isinstance(self.robots, (list, tuple)) or not all(
            isinstance(r, str) for r in self.robots
        ):
            raise InvalidConfig(f"`robots` must be a list of robot names, got {self.robots!r}")
        for name in ("task", "mode", "preset", "device", "keep", "camera"):
            if not isinstance(getattr(self, name), str):
                raise InvalidConfig(f"`{name}` must be a name, got {getattr(self, name)!r}")
        if self.controller is not None and not isinstance(self.controller, str):
            raise InvalidConfig(f"`controller` must be a name or a file, got {self.controller!r}")
        if self.device not in DEVICES:
            raise InvalidConfig(f"unknown device {self.device!r}; allowed: {', '.join(DEVICES)}")
        check_keep(self.keep)
        for name, low in (("horizon", 1), ("success_hold", 0), ("size", 1)):
            value = getattr(self, name)
            if value is None and name == "horizon":
                continue
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise InvalidConfig(f"`{name}` must be an integer of at least {low}, got {value!r}")
        if not isinstance(self.window, bool):
            raise InvalidConfig(f"`window` must be true or false, got {self.window!r}")
        if self.max_fr is not None and not (is_number(self.max_fr) and 0 < self.max_fr < 1e6):
            raise InvalidConfig(
                f"`max_fr` must be a positive number of steps/s, got {self.max_fr!r}"
            )
        for name in ("pos_sensitivity", "rot_sensitivity"):
            value = getattr(self, name)
            if not (is_number(value) and 0 < value <= 10):
                raise InvalidConfig(f"`{name}` must be in the range (0, 10], got {value!r}")
        check_seed(self.seed)
        object.__setattr__(self, "robots", tuple(self.robots))

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable fields."""
        out = asdict(self)
        out["robots"] = list(self.robots)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> CollectionSettings:
        """Inverse of :meth:`to_dict`, ignoring unknown keys of newer versions.

        Raises:
            InvalidConfig: if ``data`` is not a mapping or a value is of the wrong kind.
        """
        if not isinstance(data, dict):
            raise InvalidConfig(f"the settings must be a JSON object, got {data!r}")
        names = {f.name for f in fields(cls)}
        try:
            return cls(**{k: v for k, v in data.items() if k in names})
        except TypeError as exc:  # e.g. a number where the robots' list belongs
            raise InvalidConfig(f"the settings hold a value of the wrong kind: {exc}") from exc


def read_manifest(path: Path) -> dict[str, Any]:
    """The manifest at ``path``, checked for its ``settings``, ``env`` and ``env_info``.

    Raises:
        DemoFileError: for an unreadable file, or one that lacks any of those keys.
    """
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise DemoFileError(f"{path} is not a readable collection manifest: {exc}") from exc
    missing = [k for k in ("settings", "env", "env_info") if k not in data]
    if missing:
        raise DemoFileError(f"{path} is missing {', '.join(missing)}")
    return data


def load_settings(directory: str | Path) -> CollectionSettings:
    """The settings of the session in ``directory`` (from its ``collection.json``)."""
    path = Path(directory) / MANIFEST
    if not path.is_file():
        raise DemoFileError(f"{path}: no such file; {directory} holds no collection session")
    try:
        return CollectionSettings.from_dict(read_manifest(path)["settings"])
    except InvalidConfig as exc:
        raise DemoFileError(f"{path}: {exc}") from exc
