"""What the belief HUD draws, where, and when (synthetic frames, no simulator)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robosuite_sa.render import BeliefOverlay, HudState, OverlayStyle
from robosuite_sa.render.glyphs import ELLIPSIS
from robosuite_sa.render.style import CORNERS, LAYOUTS

from .conftest import FIVE_GOALS, changed, gradient_frame, make_hud, rect_mask

STYLE = OverlayStyle()
LONG_NAMES = (
    "salt shaker on the left of the plate",
    "pepper",
    "left of the plate, next to the fork",
    "mug",
    "right of the plate",
    "base position of the salt shaker",
    "soda can",
    "spoon",
    "an extraordinarily long goal name",
)


def overlaps(a, b) -> bool:
    return a.x < b.right and b.x < a.right and a.y < b.bottom and b.y < a.bottom


def bar_centre_row(rect) -> int:
    return rect.y + rect.height // 2


# ----------------------------------------------------------------------- what is drawn where


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("size", [256, 512, 1024])
def test_changing_one_goals_belief_changes_its_bar_and_nothing_else(layout: str, size: int) -> None:
    overlay = BeliefOverlay(layout=layout)
    frame = gradient_frame(size)
    before = make_hud((0.5, 0.2, 0.1, 0.1, 0.1))
    after = make_hud((0.5, 0.2, 0.3, 0.1, 0.1))  # goal 2 rises but stays below the leader
    a, b = overlay.draw(frame, before), overlay.draw(frame, after)
    row = overlay.layout(frame.shape, after).goals[2]
    diff = changed(a, b)
    assert diff[row.bar.slices].sum() > 0.15 * row.bar.width * row.bar.height
    allowed = rect_mask(frame.shape, row.bar, row.percent, grow=1)
    assert not np.any(diff & ~allowed), "pixels outside goal 2's bar and percentage changed"


@pytest.mark.parametrize("fraction", [0.0, 0.25, 0.5, 0.8, 1.0])
def test_bar_fill_length_is_the_belief_times_the_bar_width(
    overlay: BeliefOverlay, fraction: float
) -> None:
    frame = gradient_frame(512)
    base = overlay.draw(frame, make_hud((0.0, 0.0, 0.0, 0.0, 0.0), alpha=0.0))
    drawn = overlay.draw(frame, make_hud((0.0, 0.0, 0.0, fraction, 0.0), alpha=0.0))
    bar = overlay.layout(frame.shape, make_hud()).goals[3].bar
    y = bar_centre_row(bar)
    filled = changed(base[y : y + 1, bar.x : bar.right], drawn[y : y + 1, bar.x : bar.right])
    assert abs(int(filled.sum()) - fraction * bar.width) <= 1.5


def test_alpha_gauge_changes_with_alpha_only_inside_the_gauge(overlay: BeliefOverlay) -> None:
    frame = gradient_frame(256)
    a = overlay.draw(frame, make_hud(alpha=0.2))
    b = overlay.draw(frame, make_hud(alpha=0.9))
    lay = overlay.layout(frame.shape, make_hud())
    diff = changed(a, b)
    assert diff[lay.alpha_bar.slices].any()
    assert not np.any(diff & ~rect_mask(frame.shape, lay.alpha_bar, lay.alpha_value, grow=1))


@pytest.mark.parametrize("layout", LAYOUTS)
def test_phase_and_mode_are_drawn_in_the_header(layout: str) -> None:
    overlay = BeliefOverlay(layout=layout)
    frame = gradient_frame(256)
    lay = overlay.layout(frame.shape, make_hud())
    outside_header = ~rect_mask(frame.shape, lay.header, grow=1)
    for a, b in [
        (make_hud(phase="grasp"), make_hud(phase="place")),
        (make_hud(mode="aligned"), make_hud(mode="communication")),
    ]:
        diff = changed(overlay.draw(frame, a), overlay.draw(frame, b))
        assert diff[lay.header.slices].any()
        assert not np.any(diff & outside_header)


def test_stacked_layout_gives_the_phase_its_own_line() -> None:
    stacked, rows = BeliefOverlay(layout="stacked"), BeliefOverlay(layout="rows")
    with_phase, without = make_hud(phase="grasp"), make_hud(phase="")
    for overlay in (stacked, rows):
        lay = overlay.layout((256, 256), with_phase)
        assert lay.header.height >= overlay.layout((256, 256), without).header.height
    line = stacked.layout((256, 256), without).header.height
    assert stacked.layout((256, 256), with_phase).header.height == 2 * line
    assert rows.layout((256, 256), with_phase).header == rows.layout((256, 256), without).header


def test_stacked_panel_is_narrower_than_rows() -> None:
    hud = make_hud()
    stacked = BeliefOverlay(layout="stacked").layout((256, 256), hud).panel
    rows = BeliefOverlay(layout="rows").layout((256, 256), hud).panel
    assert stacked.right <= 0.42 * 256 < rows.right


@pytest.mark.parametrize("mode", ["teleop", "learning"])
def test_no_hud_in_modes_without_interface(overlay: BeliefOverlay, mode: str) -> None:
    frame = gradient_frame(256)
    hud = make_hud(mode=mode)
    out = overlay.draw(frame, hud)
    assert out is not frame
    np.testing.assert_array_equal(out, frame)
    target = frame.copy()
    assert overlay.draw_into(target, hud) is target
    np.testing.assert_array_equal(target, frame)


@pytest.mark.parametrize("mode", ["communication", "aligned"])
def test_hud_is_drawn_only_inside_its_panel(overlay: BeliefOverlay, mode: str) -> None:
    frame = gradient_frame(256)
    hud = make_hud(mode=mode)
    diff = changed(overlay.draw(frame, hud), frame)
    panel = overlay.layout(frame.shape, hud).panel
    assert diff[panel.slices].mean() > 0.5  # the dark panel covers nearly all of it
    assert not np.any(diff & ~rect_mask(frame.shape, panel))


def test_draw_copies_and_draw_into_works_in_place(overlay: BeliefOverlay) -> None:
    frame = gradient_frame(256)
    original = frame.copy()
    out = overlay.draw(frame, make_hud())
    np.testing.assert_array_equal(frame, original)
    target = frame.copy()
    assert overlay.draw_into(target, make_hud()) is target
    np.testing.assert_array_equal(target, out)


def test_drawing_on_a_flipped_view_writes_through(overlay: BeliefOverlay) -> None:
    # robosuite renders bottom-up; callers flip with [::-1], a negative-stride view.
    base = gradient_frame(256)
    view = base[::-1]
    expected = overlay.draw(np.ascontiguousarray(view), make_hud())
    overlay.draw_into(view, make_hud())
    np.testing.assert_array_equal(base[::-1], expected)


def test_zero_opacity_changes_no_pixel() -> None:
    frame = gradient_frame(256)
    out = BeliefOverlay(opacity=0.0).draw(frame, make_hud())
    np.testing.assert_array_equal(out, frame)


def test_drawing_is_deterministic_and_warm_up_changes_nothing() -> None:
    frame = gradient_frame(512)
    hud = make_hud((0.37, 0.21, 0.2, 0.12, 0.1), alpha=0.63)
    cold = BeliefOverlay().draw(frame, hud)
    warm_overlay = BeliefOverlay()
    warm_overlay.warm_up(frame.shape, hud)
    np.testing.assert_array_equal(warm_overlay.draw(frame, hud), cold)
    np.testing.assert_array_equal(warm_overlay.draw(frame, hud), cold)


# ------------------------------------------------------------------------------ highlighting


def fill_colour(overlay: BeliefOverlay, out: np.ndarray, hud: HudState, goal: int) -> tuple:
    """Colour at the middle of the filled part of a goal's bar (full coverage there)."""
    bar = overlay.layout(out.shape, hud).goals[goal].bar
    x = bar.x + int(hud.belief[goal] * bar.width) // 2
    return tuple(int(c) for c in out[bar_centre_row(bar), x])


@pytest.mark.parametrize(
    ("top", "expected"),
    [
        (0.95, STYLE.confident_color),
        (0.7, STYLE.confident_color),
        (0.6, STYLE.confident_color),  # the threshold itself counts as confident
        (0.59, STYLE.leading_color),
        (0.4, STYLE.leading_color),
    ],
)
def test_most_likely_goal_is_green_only_once_confident(
    overlay: BeliefOverlay, top: float, expected: tuple
) -> None:
    rest = (1.0 - top) / 4
    hud = make_hud((rest, top, rest, rest, rest))
    out = overlay.draw(gradient_frame(512), hud)
    assert fill_colour(overlay, out, hud, 1) == expected
    bar = overlay.layout(out.shape, hud).goals[0].bar
    if rest * bar.width >= 2 * bar.height:  # a fill long enough to leave the rounded end
        for other in (0, 2, 3, 4):
            assert fill_colour(overlay, out, hud, other) == STYLE.bar_color


def test_most_likely_name_and_percentage_take_the_highlight_colour(
    overlay: BeliefOverlay,
) -> None:
    hud = make_hud((0.1, 0.1, 0.7, 0.05, 0.05))
    out = overlay.draw(gradient_frame(512), hud)
    row = overlay.layout(out.shape, hud).goals[2]
    for box in (row.name_box, row.percent):
        pixels = out[box.slices].reshape(-1, 3)
        green = np.all(np.abs(pixels.astype(int) - STYLE.confident_color) <= 8, axis=1)
        assert green.sum() >= 10


def test_the_threshold_is_configurable() -> None:
    hud = make_hud((0.1, 0.1, 0.7, 0.05, 0.05))
    strict = BeliefOverlay(confident_threshold=0.8)
    out = strict.draw(gradient_frame(512), hud)
    assert fill_colour(strict, out, hud, 2) == STYLE.leading_color


def test_a_tie_highlights_no_goal(overlay: BeliefOverlay) -> None:
    hud = make_hud((0.5, 0.5), names=("salt", "pepper"))
    out = overlay.draw(gradient_frame(512), hud)
    assert hud.most_likely is None
    for goal in (0, 1):
        assert fill_colour(overlay, out, hud, goal) == STYLE.bar_color


def test_intended_goal_is_not_drawn_by_default(overlay: BeliefOverlay) -> None:
    frame = gradient_frame(256)
    plain = overlay.draw(frame, make_hud())
    np.testing.assert_array_equal(overlay.draw(frame, make_hud(intended_goal="mug")), plain)


def test_intended_goal_marker_when_asked() -> None:
    overlay = BeliefOverlay(show_intended_goal=True)
    frame = gradient_frame(256)
    hud = make_hud(intended_goal="mug")
    diff = changed(overlay.draw(frame, hud), overlay.draw(frame, make_hud()))
    lay = overlay.layout(frame.shape, hud)
    row = lay.goals[FIVE_GOALS.index("mug")].row
    assert diff.any()
    # Only in the panel's left padding, beside the intended goal's row.
    ys, xs = np.nonzero(diff)
    assert ys.min() >= row.y and ys.max() < row.bottom
    assert xs.min() >= lay.panel.x and xs.max() < row.x


# ------------------------------------------------------------------------- sizes and fitting


def text_pixels(out: np.ndarray, box, colour=STYLE.text_color, tolerance: int = 30) -> int:
    pixels = out[box.slices].reshape(-1, 3).astype(int)
    return int(np.all(np.abs(pixels - colour) <= tolerance, axis=1).sum())


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("size", [256, 1024])
@pytest.mark.parametrize("n_goals", range(2, 10))
def test_hud_fits_and_text_is_not_blank(layout: str, size: int, n_goals: int) -> None:
    overlay = BeliefOverlay(layout=layout)
    names = LONG_NAMES[:n_goals]
    belief = np.full(n_goals, 1.0 / n_goals)
    belief[0] += 0.01  # a unique leader, drawn in the highlight colour
    belief /= belief.sum()
    hud = make_hud(belief, names, phase="carry to the plate")
    frame = gradient_frame(size)
    lay = overlay.layout(frame.shape, hud)
    out = overlay.draw(frame, hud)

    assert lay.fits
    assert 0 <= lay.panel.x and 0 <= lay.panel.y
    assert lay.panel.right <= size and lay.panel.bottom <= size
    rects = [lay.header, lay.alpha_bar, lay.alpha_value]
    for row in lay.goals:
        rects += [row.row, row.name_box, row.bar, row.percent]
    assert all(lay.panel.contains(r) for r in rects)
    for upper, lower in zip(lay.goals[:-1], lay.goals[1:], strict=True):
        assert upper.row.bottom <= lower.row.y
    for row in lay.goals:
        parts = (row.name_box, row.bar, row.percent)
        assert all(row.row.contains(r) for r in parts)
        for i, a in enumerate(parts):
            for b in parts[i + 1 :]:
                assert not overlaps(a, b), (a, b)
    # Text large enough relative to the frame: 10 px at 256 for up to 5 goals; more goals
    # may shrink it to fit, but not below 9 px at 256.
    assert lay.text_px >= (10 if n_goals <= 5 else 9) * size / 256 - 1
    min_pixels = max(4, (lay.text_px // 4) ** 2)
    for row in lay.goals[1:]:  # goal 0 is highlighted, in another colour
        assert text_pixels(out, row.name_box) >= min_pixels, row.label
        assert text_pixels(out, row.percent) >= min_pixels


def test_text_is_rendered_at_the_frame_size_not_upscaled(overlay: BeliefOverlay) -> None:
    hud = make_hud()
    small = overlay.layout((256, 256), hud).text_px
    large = overlay.layout((1024, 1024), hud).text_px
    assert abs(large - 4 * small) <= 4
    # Crisp: at 1024 most of a glyph's pixels are fully covered, unlike a blurred upscale.
    glyphs = overlay._glyphs
    mask = glyphs.mask("pepper", large)
    assert mask.shape[0] == glyphs.line_height(large)
    inked = mask > 0.02
    assert (mask[inked] > 0.98).mean() > 0.5


@pytest.mark.parametrize("size", [256, 1024])
def test_long_names_are_cut_with_an_ellipsis(overlay: BeliefOverlay, size: int) -> None:
    hud = make_hud(np.full(4, 0.25), ("mug", *LONG_NAMES[:3]))
    lay = overlay.layout((size, size), hud)
    assert lay.goals[0].label == "mug"
    long_rows = [lay.goals[1], lay.goals[3]]
    for row in long_rows:
        assert row.label.endswith(ELLIPSIS) and len(row.label) > 2
        assert row.name.startswith(row.label[:-1].rstrip())
        assert overlay._glyphs.width(row.label, lay.text_px) <= row.name_box.width


@pytest.mark.parametrize(("height", "width"), [(256, 512), (480, 640), (720, 1280), (512, 256)])
def test_hud_fits_non_square_frames(overlay: BeliefOverlay, height: int, width: int) -> None:
    hud = make_hud(np.full(9, 1 / 9), LONG_NAMES)
    lay = overlay.layout((height, width, 3), hud)
    assert lay.fits and lay.panel.right <= width and lay.panel.bottom <= height


@pytest.mark.parametrize("corner", CORNERS)
def test_the_panel_sits_in_the_chosen_corner(corner: str) -> None:
    overlay = BeliefOverlay(corner=corner)
    panel = overlay.layout((512, 512), make_hud()).panel
    if corner.endswith("left"):
        assert panel.x < 32
    else:
        assert 512 - panel.right < 32
    if corner.startswith("top"):
        assert panel.y < 32
    else:
        assert 512 - panel.bottom < 32


def test_text_height_scales_the_hud() -> None:
    hud = make_hud()
    small = BeliefOverlay(text_height=0.03).layout((512, 512), hud)
    large = BeliefOverlay(text_height=0.06).layout((512, 512), hud)
    assert small.panel.width < large.panel.width


def test_a_frame_too_small_for_the_hud_is_clipped_not_an_error(overlay: BeliefOverlay) -> None:
    frame = gradient_frame(48, 64)
    hud = make_hud(np.full(9, 1 / 9), LONG_NAMES)
    lay = overlay.layout(frame.shape, hud)
    out = overlay.draw(frame, hud)
    assert not lay.fits
    assert out.shape == frame.shape and changed(out, frame).any()


def test_an_empty_goal_set_draws_header_and_alpha(overlay: BeliefOverlay) -> None:
    frame = gradient_frame(256)
    hud = make_hud((), ())
    out = overlay.draw(frame, hud)
    lay = overlay.layout(frame.shape, hud)
    assert lay.goals == () and lay.fits
    assert changed(out, frame)[lay.panel.slices].any()


@settings(max_examples=40, deadline=None)
@given(
    n_goals=st.integers(0, 9),
    height=st.integers(24, 400),
    width=st.integers(24, 400),
    corner=st.sampled_from(CORNERS),
    alpha=st.floats(0.0, 1.0),
    seed=st.integers(0, 2**16),
)
def test_pixels_outside_the_panel_never_change(
    n_goals: int, height: int, width: int, corner: str, alpha: float, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    belief = rng.dirichlet(np.ones(n_goals)) if n_goals else np.zeros(0)
    names = [f"goal {i}" * int(rng.integers(1, 4)) for i in range(n_goals)]
    names = [f"{i}:{n}" for i, n in enumerate(names)]
    overlay = BeliefOverlay(corner=corner)
    hud = make_hud(belief, names, alpha=alpha, phase="p" * int(rng.integers(0, 30)))
    frame = rng.integers(0, 256, (height, width, 3), dtype=np.uint8)
    out = overlay.draw(frame, hud)
    panel = overlay.layout(frame.shape, hud).panel
    assert out.shape == frame.shape and out.dtype == np.uint8
    assert not np.any(changed(out, frame) & ~rect_mask(frame.shape, panel))


def test_while_waiting_the_gauge_says_so_in_the_highlight_colour(overlay: BeliefOverlay) -> None:
    from robosuite_sa.render.overlay import WAITING_LABEL

    names = FIVE_GOALS
    frame = gradient_frame(512)
    kwargs = {"goal_names": names, "belief": np.full(5, 0.2), "alpha": 0.0, "mode": "aligned"}
    waiting = overlay.draw(frame, HudState(**kwargs, waiting=True))
    assisting = overlay.draw(frame, HudState(**kwargs))
    lay = overlay.layout(frame.shape, HudState(**kwargs))
    value = lay.alpha_value
    label_box = (slice(value.y, value.bottom), slice(lay.panel.x, value.x))
    amber = [
        np.all(np.abs(out[label_box].astype(int) - STYLE.leading_color) <= 8, axis=2)
        for out in (waiting, assisting)
    ]
    assert amber[1].sum() == 0  # "assist α" is muted text
    cols = np.flatnonzero(amber[0].any(axis=0))
    # The amber text is as wide as the word, drawn bold at the HUD's text size.
    width = overlay._glyphs.width(WAITING_LABEL, lay.text_px, bold=True)
    assert amber[0].sum() >= 50 and abs((cols[-1] - cols[0] + 1) - width) <= 3
    # Nothing else in the panel differs: the belief rows and the value are the same.
    differ = np.any(waiting != assisting, axis=2)
    differ[label_box] = False
    assert not differ.any()
