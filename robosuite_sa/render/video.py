"""Writing frames to disk: mp4 videos (imageio's ffmpeg plugin) and PNG stills (Pillow)."""

from __future__ import annotations

import logging
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from robosuite_sa.errors import InvalidConfig, InvalidInput, disk_full, is_no_space
from robosuite_sa.render.frames import check_frame

__all__ = ["VideoRecorder", "save_png"]

logger = logging.getLogger(__name__)


def save_png(path: str | Path, frame: NDArray[np.uint8]) -> Path:
    """Save an ``(H, W, 3)`` uint8 RGB frame as a PNG, creating the parent directory.

    Returns:
        The path written.

    Raises:
        InvalidInput: if ``frame`` is not an ``(H, W, 3)`` uint8 array.
        DiskFull: if the disk filled (the partial file is removed).
    """
    check_frame(frame)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        Image.fromarray(np.ascontiguousarray(frame), mode="RGB").save(out, format="PNG")
    except OSError as exc:
        out.unlink(missing_ok=True)
        if is_no_space(exc):
            raise disk_full(out.parent, f"the image {out} could not be written") from None
        raise
    return out


class VideoRecorder:
    """Writes frames to an H.264 mp4 through imageio's ffmpeg plugin.

    Use it as a context manager (the file is complete only once closed)::

        with VideoRecorder("out/episode.mp4", fps=20) as video:
            for frame in frames:
                video.add_frame(frame)

    Every frame must have the size of the first. H.264 in ``yuv420p`` (the pixel format every
    player reads) needs even dimensions: a frame with an odd height or width is padded by
    repeating its last row or column, never resampled, so the HUD's text stays sharp.

    Args:
        path: the output file; its parent directory is created. The container follows the
            suffix (``.mp4`` intended).
        fps: frames per second, positive (the control rate, 20 Hz, by default).
        quality: imageio's quality scale, 1 (worst) to 10 (best); for libx264 it maps to
            ``crf = int((1 - quality / 10) * 51)``, so the default 7 is crf 15: text stays
            crisp at a few hundred kB per minute at 256x256.
        codec: ffmpeg video codec.
        pixel_format: ffmpeg output pixel format.
        ffmpeg_log_level: ffmpeg's own log level (its messages go to stderr).

    Raises:
        InvalidConfig: on a non-positive fps or a quality out of [1, 10].

    A write that fails (ffmpeg ends, the disk fills) removes the partial file and raises
    :class:`~robosuite_sa.errors.DiskFull` (``no space left on DIR``) when the disk is full,
    else an ``OSError`` naming the video: never an error that seems to be about the input.
    """

    def __init__(
        self,
        path: str | Path,
        fps: float = 20.0,
        *,
        quality: float = 7.0,
        codec: str = "libx264",
        pixel_format: str = "yuv420p",
        ffmpeg_log_level: str = "error",
    ) -> None:
        fps = float(fps)
        if not (math.isfinite(fps) and fps > 0.0):
            raise InvalidConfig(f"`fps` must be a positive number, got {fps!r}")
        quality = float(quality)
        if not 1.0 <= quality <= 10.0:
            raise InvalidConfig(f"`quality` must be in [1, 10], got {quality!r}")
        self._path = Path(path)
        self._path.parent.mkdir(parents=True, exist_ok=True)
        self._fps = fps
        self._writer_kwargs: dict[str, Any] = {
            "fps": fps,
            "codec": codec,
            "quality": quality,
            "pixelformat": pixel_format,
            "ffmpeg_log_level": ffmpeg_log_level,
            # 1: imageio must not rescale frames to a multiple of 16; we pad to even sizes.
            "macro_block_size": 1,
        }
        self._writer: Any = None
        self._frame_shape: tuple[int, int] | None = None
        self._frame_count = 0
        self._closed = False

    @property
    def path(self) -> Path:
        """The output file."""
        return self._path

    @property
    def fps(self) -> float:
        """Frames per second."""
        return self._fps

    @property
    def frame_count(self) -> int:
        """Frames added so far."""
        return self._frame_count

    @property
    def frame_shape(self) -> tuple[int, int] | None:
        """``(H, W)`` of the frames, fixed by the first one (``None`` before it)."""
        return self._frame_shape

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has been called."""
        return self._closed

    def add_frame(self, frame: NDArray[np.uint8]) -> None:
        """Append one upright RGB ``(H, W, 3)`` uint8 frame.

        Raises:
            InvalidInput: if ``frame`` is not ``(H, W, 3)`` uint8 or its size differs from the
                first frame's.
            RuntimeError: if the recorder is closed.
        """
        if self._closed:
            raise RuntimeError(f"VideoRecorder for {self._path} is closed")
        check_frame(frame)
        shape = (int(frame.shape[0]), int(frame.shape[1]))
        if self._frame_shape is None:
            self._open(shape)
        elif shape != self._frame_shape:
            raise InvalidInput(
                f"frame {self._frame_count} of {self._path} is {shape[0]}x{shape[1]} (HxW) "
                f"but the video is {self._frame_shape[0]}x{self._frame_shape[1]}: every frame "
                "must have the size of the first"
            )
        pad_rows, pad_cols = shape[0] % 2, shape[1] % 2
        if pad_rows or pad_cols:
            frame = np.pad(frame, ((0, pad_rows), (0, pad_cols), (0, 0)), mode="edge")
        try:
            self._writer.append_data(np.ascontiguousarray(frame))
        except OSError as exc:
            raise self._failed(exc) from None
        self._frame_count += 1

    def close(self) -> None:
        """Finish the file. Idempotent; with no frame added no file is written."""
        if self._closed:
            return
        self._closed = True
        if self._writer is None:
            logger.warning("no frame was added; %s was not written", self._path)
            return
        try:
            self._writer.close()
        except OSError as exc:
            raise self._failed(exc) from None
        # imageio does not look at ffmpeg's exit status: a trailer that did not fit is silent
        if _nearly_full(self._path.parent) and not _mp4_complete(self._path):
            self._path.unlink(missing_ok=True)
            raise disk_full(self._path.parent, f"the video {self._path} could not be finished")
        logger.info(
            "wrote %d frames (%dx%d at %g fps) to %s",
            self._frame_count,
            self._frame_shape[1] if self._frame_shape else 0,
            self._frame_shape[0] if self._frame_shape else 0,
            self._fps,
            self._path,
        )

    def _open(self, shape: tuple[int, int]) -> None:
        import imageio.v2 as imageio  # deferred: spawning ffmpeg is only needed here

        self._frame_shape = shape
        try:
            self._writer = imageio.get_writer(
                str(self._path), format="FFMPEG", mode="I", **self._writer_kwargs
            )
        except OSError as exc:
            raise self._failed(exc) from None

    def _failed(self, exc: OSError) -> OSError:
        """The error of a failed write, after ending ffmpeg and removing the partial file."""
        writer, self._writer = self._writer, None
        self._closed = True
        if writer is not None:
            try:
                writer.close()
            except Exception:  # ffmpeg is gone already; the file is removed below
                logger.debug("closing the failed writer", exc_info=True)
        self._path.unlink(missing_ok=True)
        if is_no_space(exc) or _nearly_full(self._path.parent):
            return disk_full(self._path.parent, f"the video {self._path} could not be written")
        return OSError(f"the video {self._path} could not be written: {str(exc).splitlines()[0]}")

    def __enter__(self) -> VideoRecorder:
        return self

    def __exit__(self, *exc_info: object) -> None:  # closes on an exception too
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._closed else "open"
        return (
            f"VideoRecorder({str(self._path)!r}, fps={self._fps:g}, "
            f"frames={self._frame_count}, {state})"
        )


def _nearly_full(directory: Path, margin: int = 1 << 20) -> bool:
    """Whether the file system of ``directory`` has less than ``margin`` bytes free (ffmpeg
    reports a full disk only on its own stderr: imageio sees a broken pipe)."""
    try:
        stat = os.statvfs(directory)
    except (OSError, AttributeError):  # no statvfs (Windows): cannot tell
        return False
    return stat.f_bavail * stat.f_frsize < margin


def _mp4_complete(path: Path) -> bool:
    """Whether ``path`` is an MP4 whose top-level boxes fill it exactly, ``moov`` among them
    (ffmpeg writes ``moov`` last: a file cut short by a full disk lacks it). Another
    container (not ``.mp4`` or ``.mov``) counts as complete: nothing to check."""
    if path.suffix.lower() not in (".mp4", ".mov", ".m4v"):
        return True
    try:
        size = path.stat().st_size
        found = False
        with path.open("rb") as fh:
            offset = 0
            while offset < size:
                fh.seek(offset)
                header = fh.read(16)
                if len(header) < 8:
                    return False
                box = int.from_bytes(header[:4], "big")
                if box == 1 and len(header) == 16:  # a 64-bit size follows the type
                    box = int.from_bytes(header[8:16], "big")
                if box < 8:
                    return False
                found = found or header[4:8] == b"moov"
                offset += box
        return found and offset == size
    except OSError:
        return False
