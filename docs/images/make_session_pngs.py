"""Make the session pictures of the README: ``python docs/images/make_session_pngs.py``.

What participant 7 of Study 2 sees at 512x512: the instruction screen of the first round
that shows the belief (its task sentence read from the env reset with that trial's seed), and
the third questionnaire item after it, with the answer 6 marked.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("PYNPUT_BACKEND", "dummy")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

from robosuite_sa.collection.lerobot_export import task_sentence
from robosuite_sa.render import save_png
from robosuite_sa.render.screens import ScreenPainter
from robosuite_sa.session.app import instruction_text
from robosuite_sa.session.design import build_design
from robosuite_sa.session.io import KEYS_HINT
from robosuite_sa.session.questionnaire import default_questionnaire
from robosuite_sa.session.trial import Trial, TrialEnvs

HERE = Path(__file__).parent
SIZE = 512


def main() -> None:
    design = build_design("study2", 7)
    rounds = [t for t in design.trials if not t.practice]
    planned = next(t for t in rounds if t.spec.mode == "aligned")
    painter = ScreenPainter(SIZE)
    with tempfile.TemporaryDirectory() as tmp:
        envs = TrialEnvs(Path(tmp), offscreen=False)
        trial = Trial(envs.get(planned.spec), planned.spec)
        sentence = task_sentence(trial.te.env)
        envs.close()
    title, body = instruction_text(planned, sentence, rounds.index(planned) + 1, len(rounds))
    frame, _ = painter.message(title, body, KEYS_HINT["gamepad"][0],
                               f"trial {planned.trial_id} of {len(design.trials)}")
    save_png(HERE / "session_instruction.png", frame)
    q = default_questionnaire("study2")
    items = q.after_condition("aligned")
    frame, _ = painter.likert("Question 3 of 4", items[2].text, q.scale.points, q.scale.low,
                              q.scale.high, 6, hint=KEYS_HINT["gamepad"][1])
    save_png(HERE / "session_likert.png", frame)


if __name__ == "__main__":
    main()
