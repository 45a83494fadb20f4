"""The apps' one window: the frame it is given, upright (SDL's dummy driver), and teleop's and
collection's windows on a real X server (Xvfb), driven by the virtual pad, showing what an
offscreen render of the same state shows. Also: the live window leaves the recording as it
was without one.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pygame
import pytest

from robosuite_sa.render.window import Window


@pytest.fixture(autouse=True)
def _quit_pygame() -> Iterator[None]:
    yield
    pygame.quit()


def test_the_window_shows_the_frame_pixel_for_pixel() -> None:
    rng = np.random.default_rng(0)
    frame = rng.integers(0, 256, size=(48, 48, 3), dtype=np.uint8)
    frame[:8] = (255, 0, 0)  # a red band at the top: the image must stay upright
    window = Window(48, "test")
    window.show(frame)
    shown = pygame.surfarray.array3d(window.surface).swapaxes(0, 1)  # (x, y) -> (row, col)
    np.testing.assert_array_equal(shown, frame)
    assert pygame.display.get_caption()[0] == "test"
    window.close()
    assert not pygame.display.get_init()


def test_a_frame_of_another_size_is_refused() -> None:
    from robosuite_sa.errors import InvalidInput

    window = Window(48, "test")
    with pytest.raises(InvalidInput, match="48x48"):
        window.show(np.zeros((32, 48, 3), np.uint8))


# ------------------------------------------------------------------ a real X server
@pytest.fixture(scope="module")
def x_server() -> Iterator[str]:
    """An Xvfb of its own (24-bit colour: pixels compare exactly); its display name."""
    from robosuite_sa.render.xvfb import VirtualDisplay, XvfbError

    server = VirtualDisplay(640, 480)
    try:
        display = server.start()
    except XvfbError as exc:
        pytest.fail(f"the window tests need Xvfb ({exc}; .ci/run installs it)")
    yield display
    server.stop()


@pytest.fixture
def on_x(x_server: str, monkeypatch: pytest.MonkeyPatch) -> str:
    """This test's windows open on the Xvfb, at the screen's top-left corner."""
    pygame.quit()  # SDL picks its video driver when the display starts
    monkeypatch.setenv("DISPLAY", x_server)
    monkeypatch.setenv("SDL_VIDEODRIVER", "x11")
    monkeypatch.setenv("SDL_VIDEO_WINDOW_POS", "0,0")  # no window manager: no decorations
    return x_server


def x_screen(display: str, size: int) -> np.ndarray:
    """What the X server shows in the window's square (read back from the server)."""
    from PIL import ImageGrab

    return np.asarray(ImageGrab.grab(bbox=(0, 0, size, size), xdisplay=display))


def changed_pixels(a: np.ndarray, b: np.ndarray) -> int:
    return int((np.abs(a.astype(int) - b).max(axis=-1) > 30).sum())


def drive_pad(pad: Any, env: Any, *, steps: int) -> Callable[[], None]:
    """Start pushing the left stick (up: away from the camera) and press Back once the env has
    made ``steps`` steps, from a thread of its own as a person's hand would; returns the
    function that waits for it."""

    def run() -> None:
        pad.set_stick("left", 0.0, 1.0)
        give_up = time.monotonic() + 60.0
        while env.timestep < steps and time.monotonic() < give_up:
            time.sleep(0.01)
        pad.press("back")

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return lambda: thread.join(70.0)


@pytest.mark.sim
@pytest.mark.render
def test_teleop_shows_the_scene_and_the_hud_on_an_x_display(
    on_x: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    from robosuite_sa.devices import VirtualPad
    from robosuite_sa.scripts import teleop

    size, seen = 128, {}
    real_loop = teleop.run_loop

    def run_loop(wrapper: Any, source: Any, view: Any, **kwargs: Any) -> Any:
        seen["first"] = wrapper.render_frame(view.camera, size, size)
        joined = drive_pad(pad, wrapper.env, steps=16)
        stats = real_loop(wrapper, source, view, **kwargs)
        joined()
        # The loop is over and nothing steps: the window shows the last state (flushed).
        seen["screen"] = x_screen(on_x, size)
        seen["reference"] = wrapper.render_frame(view.camera, size, size)
        seen["stats"] = stats
        return stats

    monkeypatch.setattr(teleop, "run_loop", run_loop)
    args = ["--task", "reachcube", "--mode", "communication", "--device", "gamepad"]
    with VirtualPad() as pad:
        assert teleop.main([*args, "--size", str(size)]) == 0
    stats = seen["stats"]
    assert stats.steps >= 16 and stats.display.presented >= 2  # frames shown while it ran
    np.testing.assert_array_equal(seen["screen"], seen["reference"])  # scene and HUD
    assert changed_pixels(seen["screen"], seen["first"]) > 50  # the arm moved on screen


@pytest.mark.sim
@pytest.mark.render
def test_collection_shows_the_scene_on_an_x_display(
    on_x: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from robosuite_sa.collection import collector as collector_module
    from robosuite_sa.devices import VirtualPad
    from robosuite_sa.scripts import collect

    size, seen = 128, {}
    real_episode, real_close = (
        collector_module.Collector.run_episode,
        collector_module.Collector.close,
    )

    def run_episode(self: Any) -> Any:
        joined = drive_pad(pad, self.env, steps=12)
        outcome = real_episode(self)
        joined()
        return outcome

    def close(self: Any) -> None:  # before the window closes: what it shows at the end
        seen["screen"] = x_screen(on_x, size)
        seen["reference"] = self.wrapper.render_frame(self.settings.camera, size, size)
        real_close(self)

    monkeypatch.setattr(collector_module.Collector, "run_episode", run_episode)
    monkeypatch.setattr(collector_module.Collector, "close", close)
    directory = tmp_path / "demos"
    args = ["--task", "reachcube", "--device", "gamepad", "--directory", str(directory)]
    with VirtualPad() as pad:
        code = collect.main([*args, "--episodes", "1", "--keep", "all", "--size", str(size)])
    assert code == 0
    np.testing.assert_array_equal(seen["screen"], seen["reference"])
    with h5py.File(directory / "demo.hdf5", "r") as f:
        human = f["data/demo_1/human_actions"][()]
    assert len(human) >= 12 and np.all(human[2:, 0] < -0.9)  # the pad's push, recorded


@pytest.mark.sim
@pytest.mark.render
def test_the_live_window_leaves_the_recording_as_without_one(
    on_x: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The same simulated operator and seed, collected with the live window and without any:
    every stream of the episode files (states, actions, the shared-autonomy streams) is equal."""
    from robosuite_sa.collection import CollectionSettings, Collector, build_env
    from robosuite_sa.sources import SimSource, make_sim_operator

    shown: list[int] = []
    real_show = Window.show

    def show(self: Window, frame: np.ndarray) -> None:
        shown.append(1)
        real_show(self, frame)

    monkeypatch.setattr(Window, "show", show)
    base = CollectionSettings(
        task="ReachCube", mode="aligned", device="sim", horizon=40, size=64, camera="frontview"
    )
    env, env_info = build_env(base)
    files = {}
    for name, device in (("none", "sim"), ("window", "keyboard")):
        # A keyboard session opens the window (the operator is simulated all the same);
        # paced at 100 steps/s so that the window shows frames between steps.
        settings = CollectionSettings(**{**base.to_dict(), "device": device, "max_fr": 100.0})
        source = SimSource(make_sim_operator(env, seed=3, assisted=True))
        collector = Collector(tmp_path / name, settings, source=source, env=env, env_info=env_info)
        try:
            assert collector.run_episode().reason == "save"
        finally:  # the window's run is the last: it closes the env too
            collector.close() if name == "window" else collector.lock.release()
        (files[name],) = sorted((tmp_path / name / "episodes").glob("*.hdf5"))
    assert len(shown) >= 2  # frames were drawn and shown while the episode ran
    with_window, without = _datasets(files["window"]), _datasets(files["none"])
    assert with_window.keys() == without.keys()
    names = {key.rsplit("/", 1)[-1] for key in without}
    assert {"states", "actions", "human_actions", "robot_actions", "alpha", "belief"} <= names
    for key, value in without.items():
        np.testing.assert_array_equal(with_window[key], value, err_msg=key)


def _datasets(path: Path) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    with h5py.File(path, "r") as f:
        f.visititems(
            lambda name, item: out.__setitem__(name, item[()])
            if isinstance(item, h5py.Dataset)
            else None
        )
    return out


@pytest.mark.sim
@pytest.mark.render
def test_a_session_shows_its_screens_and_the_scene_on_an_x_display(
    on_x: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A short session (--device sim) on the X server: every frame the app gives the window is
    what the X server shows, the screens and, while the trial runs, the moving scene."""
    from robosuite_sa.scripts import session
    from robosuite_sa.session.io import SessionIO

    size, shown = 256, []  # (in the trial, frame, what X shows)
    in_trial = threading.Event()
    real_show, real_view = Window.show, SessionIO.trial_view

    def show(self: Window, frame: np.ndarray) -> None:
        real_show(self, frame)
        if len(shown) < 400:
            shown.append((in_trial.is_set(), frame.copy(), x_screen(on_x, size)))

    def trial_view(self: SessionIO, wrapper: Any) -> Any:
        with real_view(self, wrapper) as idle:
            in_trial.set()
            yield idle
            in_trial.clear()

    monkeypatch.setattr(Window, "show", show)
    monkeypatch.setattr(SessionIO, "trial_view", contextlib.contextmanager(trial_view))
    argv = ["study2", "--participant", "1", "--out", str(tmp_path / "p01"), "--device", "sim"]
    argv += ["--tasks", "Seasoning", "--modes", "aligned", "--practice", "0", "--horizon", "24"]
    assert session.main([*argv, "--size", str(size), "--camera", "frontview"]) == 0
    assert shown, "the session showed nothing"
    for _, frame, screen in shown:
        np.testing.assert_array_equal(screen, frame)  # X shows what the app drew
    scene = [frame for trial, frame, _ in shown if trial]
    screens = [frame for trial, frame, _ in shown if not trial]
    assert len(scene) >= 2 and screens  # the trial's frames and the screens around it
    assert changed_pixels(scene[-1], scene[0]) > 50  # the arm moved on screen
    assert changed_pixels(scene[0], screens[0]) > 10_000  # a scene, not a text screen
