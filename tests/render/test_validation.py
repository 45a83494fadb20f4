"""Bad input fails at the boundary with the package's errors, naming what was wrong."""

from __future__ import annotations

import numpy as np
import pytest

from robosuite_sa.errors import InvalidConfig, InvalidInput, UnknownName
from robosuite_sa.render import BeliefOverlay, HudState, OverlayStyle

from .conftest import FIVE_GOALS, gradient_frame, make_hud


@pytest.mark.parametrize(
    ("frame", "words"),
    [
        (np.zeros((64, 64, 4), np.uint8), ["(64, 64, 4)"]),
        (np.zeros((64, 64), np.uint8), ["(64, 64)"]),
        (np.zeros((64, 64, 3), np.float32), ["float32"]),
        (np.zeros((0, 64, 3), np.uint8), ["(0, 64, 3)"]),
        ([[[0, 0, 0]]], ["list"]),
    ],
    ids=["rgba", "grey", "float", "empty", "list"],
)
def test_bad_frames_are_rejected_saying_what_was_given(
    overlay: BeliefOverlay, frame: object, words: list[str]
) -> None:
    for draw in (overlay.draw, overlay.draw_into):
        with pytest.raises(InvalidInput) as err:
            draw(frame, make_hud())  # type: ignore[arg-type]
        for word in words:
            assert word in str(err.value)


def test_draw_into_a_read_only_frame_is_rejected_but_draw_copies(
    overlay: BeliefOverlay,
) -> None:
    frame = gradient_frame(64)
    frame.setflags(write=False)
    with pytest.raises(InvalidInput, match="read-only"):
        overlay.draw_into(frame, make_hud())
    assert overlay.draw(frame, make_hud()).shape == frame.shape


def test_hud_must_be_a_hud_state(overlay: BeliefOverlay) -> None:
    with pytest.raises(InvalidInput, match="HudState"):
        overlay.draw(gradient_frame(64), {"belief": [1.0]})  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("belief", "match"),
    [
        ([0.5, 0.5], r"`belief` must have shape \(5,\)"),
        ([[0.2] * 5], r"`belief` must have shape \(5,\)"),
        ([0.2, 0.2, np.nan, 0.2, 0.2], "`belief` must be finite"),
        ([0.2, 0.2, np.inf, 0.2, 0.2], "`belief` must be finite"),
        ([0.6, 0.6, -0.2, 0.0, 0.0], r"`belief` entries must be in \[0, 1\]"),
        ([1.5, 0.0, 0.0, 0.0, 0.0], r"`belief` entries must be in \[0, 1\]"),
        (["a", "b", "c", "d", "e"], "`belief` must be a numeric"),
    ],
    ids=["short", "2d", "nan", "inf", "negative", "above-one", "strings"],
)
def test_bad_beliefs_are_rejected_naming_the_argument(belief: list, match: str) -> None:
    with pytest.raises(InvalidInput, match=match):
        make_hud(belief)


@pytest.mark.parametrize("alpha", [-0.1, 1.1, float("nan"), float("inf"), "high"])
def test_bad_alpha_is_rejected(alpha: object) -> None:
    with pytest.raises(InvalidInput, match="`alpha`"):
        make_hud(alpha=alpha)  # type: ignore[arg-type]


def test_unknown_mode_lists_the_modes() -> None:
    with pytest.raises(UnknownName, match="teleop, learning, communication, aligned"):
        make_hud(mode="shared")


def test_unknown_intended_goal_lists_the_goals() -> None:
    with pytest.raises(UnknownName, match="salt, pepper"):
        make_hud(intended_goal="fork")


@pytest.mark.parametrize(
    ("names", "match"),
    [
        (("salt", "salt", "mug", "plate", "fork"), "repeated: salt"),
        (("salt", 3, "mug", "plate", "fork"), "must be strings"),
        ("saltp", "sequence of names"),
    ],
)
def test_bad_goal_names_are_rejected(names: object, match: str) -> None:
    with pytest.raises(InvalidInput, match=match):
        make_hud(names=names)  # type: ignore[arg-type]


def test_phase_must_be_text() -> None:
    with pytest.raises(InvalidInput, match="`phase`"):
        make_hud(phase=3)  # type: ignore[arg-type]


def test_hud_state_is_frozen_and_keeps_a_read_only_copy() -> None:
    belief = np.array([0.5, 0.2, 0.1, 0.1, 0.1])
    hud = make_hud(belief)
    belief[0] = 0.0
    assert hud.belief[0] == 0.5
    with pytest.raises(ValueError, match="read-only"):
        hud.belief[0] = 0.3
    with pytest.raises(AttributeError):
        hud.alpha = 0.9  # type: ignore[misc]


def test_hud_state_from_a_belief_mapping_keeps_its_order() -> None:
    hud = HudState.from_mapping({"mug": 0.25, "salt": 0.75}, alpha=0.5, mode="communication")
    assert hud.goal_names == ("mug", "salt")
    np.testing.assert_array_equal(hud.belief, [0.25, 0.75])
    assert hud.most_likely == 1 and hud.phase == ""


@pytest.mark.parametrize(
    ("field", "value", "error"),
    [
        ("corner", "middle", UnknownName),
        ("confident_threshold", 0.0, InvalidConfig),
        ("confident_threshold", 1.5, InvalidConfig),
        ("panel_opacity", -0.1, InvalidConfig),
        ("opacity", 2.0, InvalidConfig),
        ("text_height", 0.0, InvalidConfig),
        ("text_height", 0.5, InvalidConfig),
        ("text_height", "big", InvalidConfig),
        ("text_height", None, InvalidConfig),
        ("min_text_px", 2, InvalidConfig),
        ("min_text_px", 9.5, InvalidConfig),
        ("text_color", (0, 0, 300), InvalidConfig),
        ("bar_color", (0, 0), InvalidConfig),
        ("leading_color", "green", InvalidConfig),
    ],
)
def test_bad_style_values_are_rejected(field: str, value: object, error: type) -> None:
    with pytest.raises(error, match=field if error is InvalidConfig else "top-left"):
        OverlayStyle(**{field: value})
    with pytest.raises(error):
        BeliefOverlay(**{field: value})


def test_unknown_style_option_lists_the_options() -> None:
    with pytest.raises(UnknownName, match="confident_threshold"):
        BeliefOverlay(threshold=0.7)


def test_a_missing_font_fails_at_construction() -> None:
    with pytest.raises(InvalidConfig, match=r"no-such-font\.ttf"):
        BeliefOverlay(font_path="/nonexistent/no-such-font.ttf")


def test_style_overrides_replace_the_given_style() -> None:
    base = OverlayStyle(corner="bottom-right", opacity=0.8)
    overlay = BeliefOverlay(base, confident_threshold=0.75)
    assert overlay.style.corner == "bottom-right"
    assert overlay.style.opacity == 0.8 and overlay.style.confident_threshold == 0.75


def test_colours_given_as_lists_are_stored_as_tuples() -> None:
    assert OverlayStyle(text_color=[1, 2, 3]).text_color == (1, 2, 3)  # type: ignore[arg-type]


def test_most_likely_goal() -> None:
    assert make_hud((0.1, 0.6, 0.1, 0.1, 0.1)).most_likely == 1
    assert make_hud((0.3, 0.3, 0.2, 0.1, 0.1)).most_likely is None
    assert make_hud((), ()).most_likely is None
    assert make_hud((1.0,), FIVE_GOALS[:1]).most_likely == 0
