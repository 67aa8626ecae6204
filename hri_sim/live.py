"""Live viewing: the Rerun sinks a session streams to while it runs, besides its file.

A session always saves its recording (DIR/session.rrd, or ``--save FILE``); the
viewer flags add a second stream of the same recording (same application and
recording id) that carries every signal, pose and frame as it happens:

- ``--spawn``: start the `rerun` viewer this environment installed and stream to it;
- ``--connect [URL]`` (or ``--connect --url URL``, as Rerun's own scripts take it):
  stream to a viewer or server already running (default: Rerun's, DEFAULT_URL);
- ``--serve`` / ``--serve-web``: host a gRPC server and a web viewer of it (opened in
  a browser unless ``--headless``); the process keeps serving after the session until
  Ctrl-C, as Rerun's scripts do.

Nothing listening at ``--connect``'s address is said in one line before any work,
and the session then runs without that stream (it still saves its file).

A study's sessions run in worker processes: the study starts the viewer or server
once, here (start_viewers, relay_for_workers), and each worker streams its recorded
sessions to those addresses (connect_live), each session its own recording.
"""

from __future__ import annotations

import socket
import time
from dataclasses import dataclass, field
from typing import Callable
from urllib.parse import urlsplit

from hri_sim.errors import UserError, first_line

#: Rerun's default viewer address (rr.GrpcSink() without a URL, `rerun --connect`).
DEFAULT_URL = "rerun+http://127.0.0.1:9876/proxy"
DEFAULT_PORT = 9876
WEB_PORT = 9090                   # rr.serve_web_viewer's default
SCHEMES = {"rerun": 443, "rerun+http": 80, "rerun+https": 443}
#: How long to wait for a TCP answer from the viewer's address before calling it
#: unreachable: a local or LAN viewer answers within milliseconds.
PROBE_TIMEOUT_S = 2.0
#: Wall-clock seconds between sends of the new rows to a live viewer: Rerun's own
#: micro-batching tick for a file sink (RERUN_FLUSH_TICK_SECS=0.2), the latency its
#: viewer is made to take; it bounds the cost of streaming a session run as fast as
#: possible to about one send of every signal five times a second.
SEND_INTERVAL_S = 0.2
#: How long closing the live stream may wait for the viewer to take the rest.
CLOSE_TIMEOUT_S = 30.0


@dataclass(frozen=True)
class ViewerRequest:
    """What the viewer flags asked for (None everywhere: no live viewer)."""

    spawn: bool = False
    connect: str | None = None          # the URL
    serve: bool = False
    headless: bool = False
    realtime: bool | None = None        # None: realtime exactly when a viewer is attached

    @property
    def any(self) -> bool:
        return self.spawn or self.connect is not None or self.serve


def check_url(url: str) -> tuple[str, int]:
    """The host and port of a Rerun gRPC URL; a UserError for one Rerun would refuse."""
    parts = urlsplit(url)
    if parts.scheme not in SCHEMES or not parts.hostname or parts.path.rstrip("/") != "/proxy":
        raise UserError(f"--connect {url}: expected a Rerun URL such as {DEFAULT_URL} "
                        f"(rerun://, rerun+http:// or rerun+https://, path /proxy)")
    try:
        port = parts.port or SCHEMES[parts.scheme]
    except ValueError:
        raise UserError(f"--connect {url}: the port is not a number 0..65535") from None
    return parts.hostname, port


def listening(host: str, port: int, timeout_s: float = PROBE_TIMEOUT_S) -> str | None:
    """None if something accepts TCP connections at host:port, else why not."""
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            return None
    except OSError as exc:
        return exc.strerror or type(exc).__name__.replace("Error", " error").lower()


@dataclass
class LiveStream:
    """The live RecordingStream and when its next batch of new rows is due."""

    rec: object
    where: list[str]                            # what it streams to, for the person
    serving: bool = False                       # keep the process up after the session
    clock: Callable[[], float] = time.monotonic
    interval_s: float = SEND_INTERVAL_S
    _last: float | None = field(default=None, repr=False)

    def due(self) -> bool:
        """True at most once every ``interval_s`` of the clock (and on the first call)."""
        now = self.clock()
        if self._last is not None and now - self._last < self.interval_s:
            return False
        self._last = now
        return True

    def close(self) -> str | None:
        """Hand the rest to the viewer and stop; None, or why the viewer did not take it."""
        try:
            self.rec.flush(timeout_sec=CLOSE_TIMEOUT_S)
        except RuntimeError as exc:
            return first_line(exc, "flush failed")
        finally:
            if not self.serving:
                self.rec.disconnect()
        return None


@dataclass
class Viewers:
    """Where live streams go: the gRPC addresses to connect to (a viewer or server found
    listening, or spawned here), and the server this process hosts (``--serve``)."""

    urls: list[str] = field(default_factory=list)
    where: list[str] = field(default_factory=list)     # what they are, for the person
    server: object | None = None                       # an rr.GrpcServerSink
    headless: bool = False

    def __bool__(self) -> bool:
        return bool(self.urls) or self.server is not None


def reachable(url: str, warn: Callable[[str], None]) -> bool:
    """Something listens at ``url``; else it is said once through ``warn``."""
    host, port = check_url(url)
    why = listening(host, port)
    if why is not None:
        warn(f"nothing listens at {url} ({why}); running without that viewer (the "
             f"recording is still saved)")
    return why is None


def start_viewers(request: ViewerRequest, warn: Callable[[str], None]) -> Viewers:
    """What the request asks for, started here (a viewer, a server) or found listening.
    Call before any work: an unreachable ``--connect`` address is said here, once."""
    import rerun as rr
    viewers = Viewers(headless=request.headless)
    if request.connect is not None and reachable(request.connect, warn):
        viewers.urls.append(request.connect)
        viewers.where.append(request.connect)
    if request.spawn:
        from hri_sim.progress import rerun_command
        try:
            rr.spawn(port=DEFAULT_PORT, connect=False, executable_path=rerun_command())
        except Exception as exc:  # noqa: BLE001 - the bindings' errors are not typed
            raise UserError(f"--spawn: the viewer did not start ({first_line(exc)}); "
                            f"use --connect URL or --serve-web instead") from None
        url = f"rerun+http://127.0.0.1:{DEFAULT_PORT}/proxy"
        if url not in viewers.urls:
            viewers.urls.append(url)
        viewers.where.append(f"the viewer at {url}")
    if request.serve:
        # The spawned viewer holds Rerun's port; the server then takes the next one.
        port = DEFAULT_PORT + 1 if request.spawn else DEFAULT_PORT
        try:
            viewers.server = rr.GrpcServerSink(bind_ip="127.0.0.1", port=port)
        except Exception as exc:  # noqa: BLE001
            raise UserError(f"--serve: cannot serve on port {port} ({first_line(exc)})") from None
    return viewers


def live_stream(viewers: Viewers, application_id: str, recording_id: str) -> LiveStream | None:
    """One recording's stream to ``viewers`` (None if there are none); with a server of
    this process, its web viewer is served too."""
    if not viewers:
        return None
    import rerun as rr
    rec = rr.RecordingStream(application_id, recording_id=recording_id)
    rec.set_sinks(*(rr.GrpcSink(url) for url in viewers.urls),
                  *([viewers.server] if viewers.server is not None else []))
    where = list(viewers.where)
    if viewers.server is not None:
        rr.serve_web_viewer(web_port=WEB_PORT, open_browser=not viewers.headless,
                            connect_to=viewers.server.uri)
        where.append(f"{viewers.server.uri}, in a browser at http://localhost:{WEB_PORT}")
    return LiveStream(rec=rec, where=where, serving=viewers.server is not None)


def open_live(request: ViewerRequest, application_id: str, recording_id: str,
              warn: Callable[[str], None]) -> LiveStream | None:
    """The live stream the request asks for (None if none, or none could be attached).
    Call before any work: an unreachable ``--connect`` address is said here, once."""
    if not request.any:
        return None
    return live_stream(start_viewers(request, warn), application_id, recording_id)


def connect_live(urls: tuple[str, ...], application_id: str, recording_id: str,
                 warn: Callable[[str], None]) -> LiveStream | None:
    """A stream to viewers another process started or found (a study's worker streaming
    to its parent's): each address is looked at again, one that stopped listening is
    said through ``warn`` and left out."""
    found = [url for url in urls if reachable(url, warn)]
    return live_stream(Viewers(urls=found, where=list(found)), application_id, recording_id)


def relay_for_workers(viewers: Viewers, application_id: str, recording_id: str,
                      name: str) -> tuple[tuple[str, ...], LiveStream | None]:
    """For a run whose sessions stream from worker processes (a study): the addresses the
    workers connect to, and the stream that keeps this process's server up (``--serve``;
    None without one). That stream carries no session: it is a recording of its own,
    ``name``d so that a viewer tells it from the sessions."""
    urls = tuple(viewers.urls)
    if viewers.server is None:
        return urls, None
    host = live_stream(Viewers(server=viewers.server, headless=viewers.headless),
                       application_id, recording_id)
    host.rec.send_recording_name(name)
    host.where[:0] = viewers.where
    return urls + (viewers.server.uri,), host


