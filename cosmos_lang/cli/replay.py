"""`cosmos replay`: a recording animated in Meshcat (play, pause, scrub), live or as a standalone HTML page."""

from __future__ import annotations

import argparse
import sys
import threading
from pathlib import Path

from cosmos_lang.recording.files import check_destination
from cosmos_lang.viz.ports import port_number

EXIT_OK, EXIT_USAGE = 0, 2


def add_parser(commands) -> None:
    parser = commands.add_parser(
        "replay",
        help="animate a recorded run in Meshcat (live on 127.0.0.1, or --html FILE)",
        description="Show a recording (.npz written by `cosmos run`) as a Meshcat scene: the arm, the tool, the "
        "obstacles with their influence shells, the fixtures, the goal and compliance frames, the sensed force and "
        "the tool point's path, animated with play/pause/scrub controls (the Animations panel of Open Controls). "
        "Everything comes from the recording; the program's files are not needed. Without --html a Meshcat server "
        "is started on 127.0.0.1 (this machine only), its URL printed, and the command waits until Ctrl-C.",
        epilog="exit codes: 0 done (or stopped by Ctrl-C, SIGTERM or SIGHUP after serving; the server stops with "
        "it), 2 the recording cannot be read (missing, corrupt, another version), the --html file cannot be "
        "written or Meshcat cannot start, 130 interrupted before serving. See docs/visualisation.md.",
    )
    parser.add_argument("recording", metavar="RECORDING", help="a recording (.npz)")
    parser.add_argument("--html", metavar="FILE",
                        help="write one self-contained HTML page (no server, no network needed to open it) and exit")
    parser.add_argument("--fps", metavar="N", type=float, default=30.0,
                        help="animation frames per second of simulated time (default: 30)")
    parser.add_argument("--port", metavar="N", type=port_number, default=None,
                        help="web port of the live view, 1-65535 (default: the first free port from 7000; "
                        "0: any free port); the URL printed names the port it listens on")
    parser.add_argument("--no-wait", action="store_true", help="serve the view, print its URL and exit at once")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from cosmos_lang.recording.recording import load_recording

    if not args.fps > 0:
        print(f"cosmos replay: error: --fps must be > 0, got {args.fps}", file=sys.stderr)
        return EXIT_USAGE
    if args.html:
        check_destination(args.html, "--html")  # a CosmosError: printed by main, exit 2
    recording = load_recording(args.recording)  # a RecordingError is printed by main, exit 2
    if args.html:
        from cosmos_lang.viz.replay import export_html

        try:
            path = export_html(recording, args.html, args.fps)
        except OSError as exc:  # it could be written a moment ago (checked above): the disk filled, a folder went
            print(f"cosmos replay: error: --html {args.html}: cannot write it ({exc.strerror})", file=sys.stderr)
            return EXIT_USAGE
        print(f"replay: {path} ({path.stat().st_size / 1e6:.1f} MB; open it in a browser, no server needed)")
        return EXIT_OK
    return _serve(recording, args)


def _serve(recording, args) -> int:
    from cosmos_lang.viz.live import LiveView
    from cosmos_lang.viz.replay import replay_into

    view = LiveView.start(port=args.port)  # a VizError is printed by main, exit 2
    try:
        replay_into(view.visualizer, recording, args.fps)
        print(f"Meshcat replay of {Path(args.recording)}: {view.url}", flush=True)
        if args.no_wait:
            return EXIT_OK
        try:
            # the line first inside the block: a signal that comes as soon as it is read (before this thread runs
            # on, on a busy machine) still ends serving the way it should
            print("serving on 127.0.0.1 only; Ctrl-C to stop", flush=True)
            stop = threading.Event()  # never set: serving ends with a signal (Ctrl-C, SIGTERM, SIGHUP; cli/interrupts.py)
            while not stop.wait(1.0):
                pass
        except KeyboardInterrupt:
            pass  # the way to end serving, so exit 0
        return EXIT_OK
    finally:
        view.close()
