"""Simulated respondents: the project's human model answering the real pages in a browser.

A respondent opens ``URL/start`` in headless Chromium (Selenium, Debian's ``chromium`` and
``chromium-driver``), reads each page as a person would, and answers it:

- the instructions: begins; the qualifying question: picks the goal the instructions name
  (a ``careless`` share of respondents picks another object, and is rightly left out);
- a round: waits for the motion to end, then lets the robot continue with the probability the
  fitted human model gives (:mod:`robosuite_sa.fit.likelihood`, the paper's ``b(θ)|u|``:
  ``P(let go) = V / (V + Z(w))``, ``Z`` the normaliser of the cost with effort weight ``w``),
  else steers toward its goal. ``w`` is the belief in its goal as the respondent sees it: the
  percentage shown beside it with the interface; without it, the belief the project's own
  inference (:class:`~robosuite_sa.assist.SharedAutonomy`, ``learning``) draws from the
  robot's motion on the page, read as if it were a push. The parameters are the pooled fit
  of the paper's in-person participants with the interface (``docs/results/people_study1``:
  ``beta = 1838 /m``, ``log V = -18.44``, on their arm's ``U = 1.56 mm``), the distance that
  of the robot's last position to the goal;
- the questionnaire: answers each item with the midpoint plus three times how much more it let
  go with the interface than without, plus noise, clipped to the scale.
"""

from __future__ import annotations

import itertools
import json
import logging
import math
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy, model

__all__ = ["HumanModel", "RespondentResult", "browser", "respond", "simulate"]

log = logging.getLogger(__name__)

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"


@dataclass(frozen=True)
class HumanModel:
    """The fitted ``b(θ)|u|`` model a respondent decides by (module docstring)."""

    beta: float = 1838.26
    log_volume: float = -18.4445
    radius: float = 0.03125 / 20.0

    def let_go_probability(self, belief: float, distance: float) -> float:
        """``V / (V + Z(w = belief))`` at ``distance`` (m) from the goal."""
        w = float(np.clip(belief, 0.0, 1.0))
        log_z = model.log_normalizer(
            np.array([max(distance, 1e-3)]), np.array([w]), self.beta, self.radius
        )[0]
        return 1.0 / (1.0 + math.exp(float(log_z) - self.log_volume))


def belief_from_motion(objects: list[dict[str, Any]], positions: list[list[float]]) -> np.ndarray:
    """The belief the project's inference draws from the robot's motion, from uniform: each
    step's displacement read as a push (``learning``, ``AssistConfig.paper``)."""
    cfg = AssistConfig.paper("learning")
    sa = SharedAutonomy(cfg)
    goals = np.array([[o["x"], o["y"], 0.0] for o in objects])
    sa.reset(GoalSet([o["name"] for o in objects], goals))
    for a, b in itertools.pairwise(positions):
        s = np.array([a[0], a[1], 0.0])
        step = (np.array([b[0], b[1], 0.0]) - s) / cfg.k
        sa.step(s, step)
    return sa.belief


@dataclass
class RespondentResult:
    """What one respondent did: its token, whether it finished, its choices."""

    token: str
    finished: bool
    qualified: bool
    let_go_with: list[bool]
    let_go_without: list[bool]


def browser() -> Any:
    """A headless Chromium under Selenium (Debian's chromium and chromium-driver)."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    for arg in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--window-size=360,740",
        "--disable-extensions",
        "--mute-audio",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-default-apps",
        "--disable-features=Translate,OptimizationHints,MediaRouter,AutofillServerCommunication",
    ):
        options.add_argument(arg)
    options.binary_location = CHROMIUM
    return webdriver.Chrome(options=options, service=Service(CHROMEDRIVER))


_SNAPSHOT = """
var b=document.body; if(!b||document.readyState!=='complete'){return null;}
var q=function(sel){return document.querySelector(sel);};
var step=q("input[name='step']");
var m=q('#motion'); var g=q('#goal-name');
var labels={}; document.querySelectorAll('.pct').forEach(function(e){
  labels[e.getAttribute('data-object')]=e.textContent;});
return {page:b.getAttribute('data-page'), ready:b.getAttribute('data-ready'),
  shown:b.getAttribute('data-interface')==='1', step:step?step.value:null,
  goal:g?g.textContent:null, motion:m?m.textContent:null, labels:labels,
  options:Array.prototype.map.call(document.querySelectorAll("button[name='choice']"),
    function(x){return x.value;}),
  items:Array.prototype.map.call(document.querySelectorAll('fieldset[data-item]'),
    function(f){return [f.getAttribute('data-item'),
      f.querySelectorAll("input[type='radio']").length];})};
"""


def _snapshot(driver: Any, timeout: float = 30.0) -> dict[str, Any]:
    """What the page shows, in one round trip (waits for the page to have loaded)."""
    from selenium.common.exceptions import WebDriverException

    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            snap = driver.execute_script(_SNAPSHOT)
        except WebDriverException:  # mid-navigation: the document is being replaced
            snap = None
        if snap is not None:
            return dict(snap)
        time.sleep(0.01)
    raise TimeoutError(f"the page at {driver.current_url} did not load")


def _click(driver: Any, value: str) -> None:
    """Click the choice button of ``value`` (a real click, through the browser)."""
    from selenium.webdriver.common.by import By

    quoted = value.replace("\\", "\\\\").replace('"', '\\"')
    found = driver.find_elements(By.CSS_SELECTOR, f'button[name="choice"][value="{quoted}"]')
    if not found:
        raise RuntimeError(f"no button {value!r} on {driver.current_url}")
    driver.execute_script("arguments[0].click()", found[0])


def _next(driver: Any, before: dict[str, Any], timeout: float = 30.0) -> dict[str, Any]:
    """Wait for the page after ``before`` (another page or step) and return it."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        snap = _snapshot(driver, timeout)
        if (snap["page"], snap["step"]) != (before["page"], before["step"]):
            return snap
        time.sleep(0.01)
    raise TimeoutError("the next page did not load")


def respond(
    driver: Any,
    url: str,
    rng: np.random.Generator,
    human: HumanModel | None = None,
    *,
    careless: bool = False,
    stop_after: int | None = None,
    token_url: str | None = None,
    think_s: tuple[float, float] = (0.02, 0.12),
) -> RespondentResult:
    """One respondent through the survey at ``url`` (``token_url``: go on at that link
    instead of enrolling); ``stop_after`` pages answered, then stop (a participant who left);
    ``think_s``: the range of the pause before each round's click (s)."""
    from selenium.webdriver.common.by import By

    human = human or HumanModel()
    driver.get(token_url or url.rstrip("/") + "/start")
    token = driver.current_url.rstrip("/").rsplit("/", 1)[-1]
    result = RespondentResult(token, False, True, [], [])
    goal = ""
    answered = 0
    snap = _snapshot(driver)
    while stop_after is None or answered < stop_after:
        kind = snap["page"]
        if kind == "done":
            result.finished = True
            break
        if kind == "ineligible":
            result.qualified = False
            break
        if kind == "instructions":
            goal = snap["goal"]
            _click(driver, "continue")
        elif kind == "qualify":
            options = snap["options"]
            if not goal:  # came back mid-survey: the instructions named the goal earlier
                goal = options[0]
            _click(driver, goal if not careless else next(o for o in options if o != goal))
        elif kind == "interaction":
            end = time.monotonic() + 60.0
            while snap["ready"] != "1":
                if time.monotonic() > end:
                    raise TimeoutError("the round's motion never ended")
                time.sleep(0.01)
                snap = _snapshot(driver)
            data = json.loads(snap["motion"])
            names = [o["name"] for o in data["objects"]]
            goal = goal or names[0]
            if snap["shown"]:
                belief = float(snap["labels"][goal].rstrip("%")) / 100.0
            else:
                motion_belief = belief_from_motion(data["objects"], data["positions"])
                belief = float(motion_belief[names.index(goal)])
            o = data["objects"][names.index(goal)]
            p = human.let_go_probability(belief, math.dist((o["x"], o["y"]), data["positions"][-1]))
            let_go = bool(rng.uniform() < p)
            (result.let_go_with if snap["shown"] else result.let_go_without).append(let_go)
            time.sleep(float(rng.uniform(*think_s)))  # reading the page
            _click(driver, "continue" if let_go else f"steer:{goal}")
        elif kind == "questionnaire":
            diff = float(np.mean(result.let_go_with or [0.0])) - float(
                np.mean(result.let_go_without or [0.0])
            )
            for item, points in snap["items"]:
                value = int(
                    np.clip(round((points + 1) / 2 + 3 * diff + rng.normal(0, 1)), 1, points)
                )
                driver.find_element(
                    By.CSS_SELECTOR, f"fieldset[data-item='{item}'] input[value='{value}']"
                ).click()
            _click(driver, "submit")
        else:
            raise RuntimeError(f"unexpected page {kind!r} at {driver.current_url}")
        snap = _next(driver, snap)
        answered += 1
    return result


def simulate(
    url: str,
    participants: int,
    *,
    browsers: int = 4,
    seed: int = 0,
    careless: float = 0.0,
    think_s: tuple[float, float] = (0.02, 0.12),
) -> list[RespondentResult]:
    """``participants`` respondents against ``url``, ``browsers`` at once (each its own
    headless Chromium, each running its share one after another)."""
    seeds = np.random.SeedSequence(seed).spawn(participants)
    careless_draw = np.random.default_rng(seed).uniform(size=participants) < careless
    shares = [list(range(i, participants, browsers)) for i in range(min(browsers, participants))]

    def run(indices: list[int]) -> list[RespondentResult]:
        out = []
        driver = browser()
        try:
            for i in indices:
                rng = np.random.default_rng(seeds[i])
                out.append(
                    respond(driver, url, rng, careless=bool(careless_draw[i]), think_s=think_s)
                )
                log.info("respondent %d of %d done", i + 1, participants)
        finally:
            driver.quit()
        return out

    with ThreadPoolExecutor(max_workers=len(shares)) as pool:
        results = [r for batch in pool.map(run, shares) for r in batch]
    return results
