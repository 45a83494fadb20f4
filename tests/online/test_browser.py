"""The survey in a real browser: headless Chromium (Debian's) under Selenium.

The whole flow of one participant, what the round's canvas shows, and a ``kill -9`` of the
server mid-survey with the participant going on after a restart (25 respondents at once:
``test_browser_crowd.py``).
"""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

from robosuite_sa.online.app import create_app
from robosuite_sa.online.motion import percent
from robosuite_sa.online.respondent import browser, respond
from robosuite_sa.online.serving import free_port, serve_in_thread
from robosuite_sa.online.settings import COLOURS

from .helpers import make_study, request

pytestmark = pytest.mark.browser


@pytest.fixture
def driver():
    d = browser()
    yield d
    d.quit()


def test_one_participant_goes_through_the_whole_survey(tmp_path, driver) -> None:
    study = make_study(tmp_path)
    with serve_in_thread(create_app(study)) as base:
        result = respond(driver, base, np.random.default_rng(3))
    assert result.finished and result.qualified
    assert len(result.let_go_with) == 5 and len(result.let_go_without) == 5
    rounds = [a for a in study.store.answers() if a.kind == "interaction"]
    assert [(a.setting, a.condition) for a in rounds] == study.order(1)
    assert [a.choice == "continue" for a in rounds if a.condition == "with_interface"] == (
        result.let_go_with
    )
    assert all(0 < a.response_ms < 10_000 for a in rounds)
    assert [a.kind for a in study.store.answers()][-1] == "questionnaire"


def _canvas(driver) -> tuple[np.ndarray, float]:
    canvas = driver.find_element("id", "table")
    img = np.asarray(Image.open(io.BytesIO(canvas.screenshot_as_png)).convert("RGB")).astype(int)
    return img, img.shape[1] / 600.0  # CSS pixels of the screenshot per canvas pixel


def _hex(colour: str) -> np.ndarray:
    return np.array([int(colour[i : i + 2], 16) for i in (1, 3, 5)])


def _centroid(img: np.ndarray, rgb: np.ndarray, tol: int = 30) -> np.ndarray:
    mask = np.abs(img - rgb).sum(axis=2) < tol
    ys, xs = np.nonzero(mask)
    assert len(xs) > 20, f"no {rgb} on the canvas"
    return np.array([xs.mean(), ys.mean()])


@pytest.mark.parametrize("condition", ["with_interface", "without_interface"])
def test_the_round_shows_the_objects_the_robot_and_the_percentages_only_with_the_interface(
    tmp_path, driver, condition
) -> None:
    study = make_study(tmp_path, animation_s=2.0)
    with serve_in_thread(create_app(study)) as base:
        driver.set_window_size(500, 1000)
        driver.get(base + "/start")
        url = driver.current_url
        request(url, {"step": 0, "choice": "continue"})
        request(url, {"step": 1, "choice": "green square"})
        step = 2
        while study.order(1)[step - 2][1] != condition:
            request(url, {"step": step, "choice": "continue", "response_ms": 5})
            step += 1
        sid = study.order(1)[step - 2][0]
        setting, motion = study.settings.setting(sid), study.motions[sid]
        driver.get(url)
        body = driver.find_element("tag name", "body")
        # read at once, as the page has loaded: the choices wait for the motion
        ready, disabled = driver.execute_script(
            "return [document.body.dataset.ready,"
            " document.querySelector(\"button[value='continue']\").disabled]"
        )
        assert (ready, disabled) == ("0", True)
        while body.get_attribute("data-ready") != "1":
            time.sleep(0.02)
        assert driver.execute_script("return window.sa.frame") == len(motion.positions) - 1
        img, scale = _canvas(driver)
        to_px = driver.execute_script
        for o in setting.objects:  # each object drawn in its colour where the setting puts it
            x, y = to_px(f"return window.sa.px({o.position[0]}, {o.position[1]})")
            found = _centroid(img, _hex(COLOURS[o.colour]))
            np.testing.assert_allclose(found / scale, [x, y], atol=12)
        # the robot where the core's trajectory ends
        x, y = to_px(f"return window.sa.px({motion.positions[-1][0]}, {motion.positions[-1][1]})")
        robot = _centroid(img, np.array([26, 26, 26]), tol=12)
        np.testing.assert_allclose(robot / scale, [x, y], atol=6)
        labels = {
            e.get_attribute("data-object"): e.text
            for e in driver.find_elements("css selector", ".pct")
        }
        if condition == "with_interface":
            assert labels == {o.name: f"{percent(o.prior)}%" for o in setting.objects}
        else:
            assert labels == {}


def test_the_robot_is_drawn_along_the_cores_trajectory(tmp_path, driver) -> None:
    study = make_study(tmp_path, animation_s=2.0)
    with serve_in_thread(create_app(study)) as base:
        driver.get(base + "/start")
        url = driver.current_url
        request(url, {"step": 0, "choice": "continue"})
        request(url, {"step": 1, "choice": "green square"})
        driver.get(url)
        sid = study.order(1)[0][0]
        motion = study.motions[sid]
        time.sleep(0.6)  # mid-motion: the frame shown is neither the first nor the last
        frame = driver.execute_script("return window.sa.frame")
        assert 0 < frame < len(motion.positions) - 1
        while driver.find_element("tag name", "body").get_attribute("data-ready") != "1":
            time.sleep(0.02)
        for k in (0, len(motion.positions) // 2):  # draw frame k and find the robot there
            driver.execute_script(f"window.saDraw({k})")
            img, scale = _canvas(driver)
            x, y = driver.execute_script(
                f"return window.sa.px({motion.positions[k][0]}, {motion.positions[k][1]})"
            )
            robot = _centroid(img, np.array([26, 26, 26]), tol=12)
            np.testing.assert_allclose(robot / scale, [x, y], atol=6)


def _serve(directory, port: int) -> subprocess.Popen:
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "robosuite_sa.scripts.online",
            "serve",
            "--out",
            str(directory),
            "--port",
            str(port),
            "--animation-s",
            "0.05",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    end = time.monotonic() + 60
    while time.monotonic() < end:
        try:
            if request(f"http://127.0.0.1:{port}/")[0] == 200:
                return proc
        except OSError:
            time.sleep(0.1)
    proc.kill()
    raise RuntimeError("the server did not start")


def test_a_kill_9_mid_survey_loses_no_committed_answer(tmp_path, driver) -> None:
    port = free_port()
    server = _serve(tmp_path, port)
    base = f"http://127.0.0.1:{port}"
    try:
        first = respond(driver, base, np.random.default_rng(5), stop_after=6)  # 4 rounds done
        assert not first.finished
        study = make_study(tmp_path)
        before = study.store.answers()
        assert [a.kind for a in before].count("interaction") == 4
    finally:
        os.kill(server.pid, signal.SIGKILL)
        server.wait()
    server = _serve(tmp_path, port)
    try:
        link = f"{base}/p/{first.token}"
        rest = respond(driver, base, np.random.default_rng(6), token_url=link)
        assert rest.finished
    finally:
        server.terminate()
        server.wait(timeout=20)
    after = make_study(tmp_path).store.answers()
    assert after[: len(before)] == before
    assert [a.kind for a in after].count("interaction") == 10
    assert len(after) == len({(a.step, a.item) for a in after}) == 13
