"""Running the paper's studies with people: one participant's session at the gamepad.

``robosuite-sa-session`` (:mod:`robosuite_sa.scripts.session`) runs one participant through a
study's design (:mod:`.design`), shows the screens and the questionnaire (:mod:`.questionnaire`,
:mod:`robosuite_sa.render.screens`), runs each trial through collection's recording stack and
the one episode loop (:mod:`.trial`) and writes everything durably (:mod:`.record`);
``robosuite-sa-study report DIR...`` (:mod:`.report`) computes the simulated study's report
from session directories. The protocol: README, "Running a study with people", and
docs/sessions.md.
"""
