"""MP4 from the animation's frames, by piping them into ``ffmpeg`` (where it is on PATH).

The frames are the ones the GIF writer already rendered (RGB, uint8): nothing is drawn twice.
H.264 (libx264, yuv420p, ``+faststart``) when this ffmpeg has it, else MPEG-4 part 2; odd frame
sizes are padded to even ones (yuv420p needs them).
"""

from __future__ import annotations

import functools
import shutil
import subprocess

import numpy as np

#: what the run says (once, in the log and in summary.json's ``notes``) when ffmpeg is missing
NO_FFMPEG_NOTE = "ffmpeg is not on PATH: animation.mp4 not written (the GIF is)"


def ffmpeg_path() -> str | None:
    """The ``ffmpeg`` executable on PATH, or None."""
    return shutil.which("ffmpeg")


@functools.lru_cache(maxsize=4)
def _encoder(ffmpeg: str) -> str:
    try:
        out = subprocess.run([ffmpeg, "-hide_banner", "-encoders"], capture_output=True, text=True,
                             timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        out = ""
    return "libx264" if " libx264 " in out else "mpeg4"


def write_mp4(frames, path, fps, ffmpeg=None) -> str:
    """Write ``frames`` (a sequence of (H, W, 3) uint8 RGB arrays, all one size) to ``path`` as an
    MP4 at ``fps`` frames per second (duration len(frames) / fps s). Raises RuntimeError with
    ffmpeg's message if it fails, FileNotFoundError if there is no ffmpeg."""
    ffmpeg = ffmpeg or ffmpeg_path()
    if ffmpeg is None:
        raise FileNotFoundError(NO_FFMPEG_NOTE)
    h, w = frames[0].shape[:2]
    codec = _encoder(ffmpeg)
    cmd = [ffmpeg, "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
           "-s", f"{w}x{h}", "-r", str(fps), "-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
           "-c:v", codec, "-pix_fmt", "yuv420p", "-r", str(fps), "-movflags", "+faststart"]
    if codec == "mpeg4":
        cmd += ["-q:v", "3"]
    cmd += ["-f", "mp4", str(path)]
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        try:
            for frame in frames:
                proc.stdin.write(np.ascontiguousarray(frame, dtype=np.uint8).tobytes())
        except BrokenPipeError:  # ffmpeg stopped: its message follows
            pass
        _, err = proc.communicate()
    except BaseException:
        proc.kill()
        proc.wait()
        raise
    if proc.returncode != 0:
        raise RuntimeError(f"ffmpeg failed writing {path} (exit {proc.returncode}): "
                           f"{err.decode(errors='replace').strip()}")
    return str(path)
