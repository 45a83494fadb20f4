"""Make the online study's pictures: ``python docs/images/make_online_pngs.py``.

One participant (number 1) through every page of the survey in headless Chromium, at a
phone's size (390 x 844 CSS pixels) and, for the rounds, at a desktop's (1000 x 900): the
instructions, the qualifying question, a round with the interface and one without (after the
motion, the choices open), the questionnaire, the end, and an unknown link.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from selenium.webdriver.common.by import By

from robosuite_sa.online.app import OnlineStudy, create_app
from robosuite_sa.online.respondent import browser
from robosuite_sa.online.serving import serve_in_thread
from robosuite_sa.online.settings import default_settings
from robosuite_sa.session.questionnaire import default_questionnaire

HERE = Path(__file__).parent


def _wait_ready(driver) -> None:
    while driver.find_element(By.TAG_NAME, "body").get_attribute("data-ready") != "1":
        time.sleep(0.05)


def _click(driver, value: str) -> None:
    for b in driver.find_elements(By.CSS_SELECTOR, "button[name='choice']"):
        if b.get_attribute("value") == value:
            b.click()
            time.sleep(0.3)
            return
    raise RuntimeError(value)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        study = OnlineStudy(Path(tmp), default_settings(), default_questionnaire("study1"), 1.0)
        with serve_in_thread(create_app(study)) as url:
            driver = browser()
            try:
                driver.set_window_size(390, 844)
                driver.get(url + "/start")
                driver.save_screenshot(str(HERE / "online_instructions.png"))
                _click(driver, "continue")
                driver.save_screenshot(str(HERE / "online_qualify.png"))
                _click(driver, "green square")
                shots = {"with_interface": False, "without_interface": False}
                for _ in range(10):
                    _wait_ready(driver)
                    shown = driver.find_element(By.TAG_NAME, "body").get_attribute("data-interface")
                    key = "with_interface" if shown == "1" else "without_interface"
                    if not shots[key]:
                        driver.save_screenshot(str(HERE / f"online_round_{key}.png"))
                        driver.set_window_size(1000, 900)
                        driver.refresh()
                        _wait_ready(driver)
                        driver.save_screenshot(str(HERE / f"online_round_{key}_desktop.png"))
                        driver.set_window_size(390, 844)
                        driver.refresh()
                        _wait_ready(driver)
                        shots[key] = True
                    _click(driver, "continue")
                driver.save_screenshot(str(HERE / "online_questionnaire.png"))
                driver.find_elements(By.CSS_SELECTOR, "input[type='radio']")[5].click()
                _click(driver, "submit")
                driver.save_screenshot(str(HERE / "online_done.png"))
                driver.get(url + "/p/not-a-token")
                driver.save_screenshot(str(HERE / "online_unknown_link.png"))
            finally:
                driver.quit()


if __name__ == "__main__":
    main()
