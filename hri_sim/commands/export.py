"""``hri-sim export``: a session recording's camera frames as an MP4 clip (H.264, yuv420p:
it plays in a browser and in a slide deck) and a contact sheet PNG: one camera or all
three side by side, from image and video recordings alike, with an optional overlay of
the time, the robot's decision, the person's gaze and connection and awkwardness."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from hri_sim.commands import command_parser, flags
from hri_sim.commands.errors import UserError
from hri_sim.infra.progress import tell
from hri_sim.physics.rendering import CAMERAS
from hri_sim.recording.export import (
    Clip,
    cameras_of,
    check_output,
    open_source,
    write_clip,
    write_sheet,
)


def seconds(text: str) -> float:
    """A time in the recording (simulated seconds, 0 or more)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not (value >= 0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"expected 0 or more seconds, got {text!r}")
    return value


def add_parser(sub) -> None:
    p = command_parser(sub, "export", __doc__)
    p.add_argument("file", metavar="FILE.rrd", help="a session recording (session.rrd, or a "
                                                    "study's gathered file with --recording)")
    flags.add(p, "recording")
    p.add_argument("--camera", choices=(*CAMERAS, "all"), default="all",
                   help="one camera, or all three side by side (default: %(default)s)")
    p.add_argument("--overlay", action="store_true",
                   help="the time, the robot's decision, the person's gaze and connection and "
                        "awkwardness under the frames, each camera named")
    p.add_argument("--out", type=Path, default=None, metavar="CLIP.mp4",
                   help="the MP4 clip to write")
    p.add_argument("--sheet", type=Path, default=None, metavar="SHEET.png",
                   help="a contact sheet of evenly spaced frames to write (with --out or "
                        "without)")
    p.add_argument("--sheet-frames", type=flags.int_in(1, 200), default=8, metavar="N",
                   help="frames on the contact sheet (default: %(default)s)")
    p.add_argument("--sheet-columns", type=flags.int_in(1, 50), default=None, metavar="N",
                   help="frames a row on the sheet (default: 4 of one camera, 1 of all)")
    p.add_argument("--from", dest="start", type=seconds, default=None, metavar="S",
                   help="from this simulated time (default: the first frame)")
    p.add_argument("--to", dest="end", type=seconds, default=None, metavar="S",
                   help="to this simulated time (default: the last frame)")
    p.add_argument("--speed", type=flags.positive_float, default=1.0, metavar="X",
                   help="the clip plays X times real time (default: %(default)s; at most "
                        "30 frames a second, frames skipped beyond)")
    flags.add(p, "json")
    p.set_defaults(run=run)


def run(args) -> int:
    if args.out is None and args.sheet is None:
        raise UserError("give --out CLIP.mp4, --sheet SHEET.png, or both")
    if args.sheet is None and (args.sheet_columns is not None or args.sheet_frames != 8):
        raise UserError("--sheet-frames and --sheet-columns: act only with --sheet")
    if args.start is not None and args.end is not None and args.end < args.start:
        raise UserError(f"--to {args.end:g}: before --from {args.start:g}")
    out = check_output(args.out, ".mp4", "--out") if args.out is not None else None
    sheet = check_output(args.sheet, ".png", "--sheet") if args.sheet is not None else None
    if out is not None and sheet is not None and out.resolve() == sheet.resolve():
        raise UserError("--out and --sheet: give two different files")
    source = open_source(args.file, args.recording)
    clip = Clip(cameras=cameras_of(args.camera), overlay=args.overlay, start=args.start,
                end=args.end, speed=args.speed)
    made = {}
    if out is not None:
        made["clip"] = write_clip(source, clip, out)
        tell("export", f"wrote {out}: {made['clip']['frames']} frames, "
                       f"{made['clip']['seconds']:.1f} s at {made['clip']['fps']:g} fps, "
                       f"{made['clip']['width']}x{made['clip']['height']}")
    if sheet is not None:
        made["sheet"] = write_sheet(source, clip, sheet, args.sheet_frames, args.sheet_columns)
        tell("export", f"wrote {sheet}: {made['sheet']['frames']} frames, "
                       f"{made['sheet']['width']}x{made['sheet']['height']}")
    if args.json:
        print(json.dumps(made))
    return 0
