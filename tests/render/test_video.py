"""mp4 and PNG writing, decoded back with imageio and Pillow."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pytest
from PIL import Image

from robosuite_sa.errors import InvalidConfig, InvalidInput
from robosuite_sa.render import BeliefOverlay, VideoRecorder, save_png

from .conftest import gradient_frame, make_hud


def decode(path: Path) -> list[np.ndarray]:
    with imageio.get_reader(str(path), format="FFMPEG") as reader:
        return [np.asarray(f) for f in reader]


def hud_frames(n: int, size: int) -> list[np.ndarray]:
    overlay = BeliefOverlay()
    frame = gradient_frame(size)
    out = []
    for i in range(n):
        b = 0.2 + 0.6 * i / max(n - 1, 1)
        rest = (1.0 - b) / 4
        out.append(overlay.draw(frame, make_hud((b, rest, rest, rest, rest), alpha=i / n)))
    return out


@pytest.mark.parametrize(("n", "size"), [(1, 64), (12, 256), (30, 128)])
def test_mp4_decodes_with_the_frame_count_and_size(tmp_path: Path, n: int, size: int) -> None:
    path = tmp_path / "ep.mp4"
    frames = hud_frames(n, size)
    with VideoRecorder(path, fps=20) as video:
        for f in frames:
            video.add_frame(f)
        assert video.frame_count == n and video.frame_shape == (size, size)
    assert video.closed
    decoded = decode(path)
    assert len(decoded) == n
    assert all(d.shape == (size, size, 3) and d.dtype == np.uint8 for d in decoded)
    # Lossy, but close: the HUD survives encoding.
    err = np.abs(decoded[-1].astype(int) - frames[-1].astype(int)).mean()
    assert err < 4.0


def test_fps_is_written_into_the_file(tmp_path: Path) -> None:
    path = tmp_path / "ep.mp4"
    with VideoRecorder(path, fps=10) as video:
        for f in hud_frames(5, 64):
            video.add_frame(f)
    with imageio.get_reader(str(path), format="FFMPEG") as reader:
        assert reader.get_meta_data()["fps"] == pytest.approx(10.0)


def test_odd_sizes_are_padded_not_resampled(tmp_path: Path) -> None:
    path = tmp_path / "odd.mp4"
    frame = gradient_frame(63, 101)
    with VideoRecorder(path) as video:
        video.add_frame(frame)
        video.add_frame(frame)
    decoded = decode(path)
    assert len(decoded) == 2 and decoded[0].shape == (64, 102, 3)
    err = np.abs(decoded[0][:63, :101].astype(int) - frame.astype(int)).mean()
    assert err < 4.0


def test_a_frame_of_another_size_is_rejected(tmp_path: Path) -> None:
    with VideoRecorder(tmp_path / "ep.mp4") as video:
        video.add_frame(gradient_frame(64))
        with pytest.raises(InvalidInput, match=r"frame 1 .* is 32x64 .* video is 64x64"):
            video.add_frame(gradient_frame(32, 64))
        assert video.frame_count == 1


@pytest.mark.parametrize(
    "frame",
    [np.zeros((8, 8, 4), np.uint8), np.zeros((8, 8, 3), np.float64), np.zeros((8, 8), np.uint8)],
    ids=["rgba", "float", "grey"],
)
def test_bad_frames_are_rejected(tmp_path: Path, frame: np.ndarray) -> None:
    with VideoRecorder(tmp_path / "ep.mp4") as video, pytest.raises(InvalidInput):
        video.add_frame(frame)


def test_parent_directories_are_created(tmp_path: Path) -> None:
    path = tmp_path / "a" / "b" / "ep.mp4"
    with VideoRecorder(path) as video:
        video.add_frame(gradient_frame(32))
    assert len(decode(path)) == 1


def test_no_frames_writes_no_file_and_close_is_idempotent(tmp_path: Path) -> None:
    video = VideoRecorder(tmp_path / "empty.mp4")
    video.close()
    video.close()
    assert not (tmp_path / "empty.mp4").exists()
    with pytest.raises(RuntimeError, match="closed"):
        video.add_frame(gradient_frame(32))


def test_the_file_is_finished_when_the_block_raises(tmp_path: Path) -> None:
    path = tmp_path / "ep.mp4"
    with pytest.raises(KeyError), VideoRecorder(path) as video:
        for f in hud_frames(4, 64):
            video.add_frame(f)
        raise KeyError("boom")
    assert len(decode(path)) == 4


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"fps": 0}, "fps"), ({"fps": float("nan")}, "fps"), ({"quality": 0.5}, "quality")],
)
def test_bad_settings_are_rejected(tmp_path: Path, kwargs: dict, match: str) -> None:
    with pytest.raises(InvalidConfig, match=match):
        VideoRecorder(tmp_path / "ep.mp4", **kwargs)


def test_save_png_round_trips_exactly(tmp_path: Path) -> None:
    frame = hud_frames(1, 96)[0]
    path = save_png(tmp_path / "stills" / "last.png", frame[::-1])  # a flipped view too
    assert path.exists()
    np.testing.assert_array_equal(np.asarray(Image.open(path)), frame[::-1])


def test_save_png_rejects_bad_frames(tmp_path: Path) -> None:
    with pytest.raises(InvalidInput):
        save_png(tmp_path / "x.png", np.zeros((4, 4, 3), np.float32))
