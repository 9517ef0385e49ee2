"""Where Meshcat commands go: a loopback server subprocess (live view) or an in-memory scene (HTML export).

The server: `python -m cosmos_lang.viz.windows [--port N]`. meshcat's own
`ZMQWebSocketBridge` binds its ZeroMQ socket to 127.0.0.1 but lets tornado
listen on every interface (`app.listen(port)` with no address); the subclass
here passes `address="127.0.0.1"`, so the page and its websocket are
reachable from this machine only. It prints `zmq_url=...` and `web_url=...`
on its first two lines, as meshcat's server does; the web URL names the port
it really listens on (with `--port 0`, one the system chose).

The server never outlives its parent: `ServerWindow.close()` (called on any
end of a run, a signal included) kills it, and with `--exit-with-stdin` (which
`ServerWindow` passes) it exits by itself when its standard input, a pipe from
the parent, closes: the kernel closes it when the parent dies, even by SIGKILL.

Both stand in for meshcat's `ViewerWindow`, so `meshcat.Visualizer(window=...)`
draws into either. `StaticWindow` keeps the scene tree exactly as meshcat's
server does and writes the same self-contained page as its `get_scene`
(the viewer's JavaScript inlined, every command a base64 `data:` URL), so an
export needs no server.
"""

from __future__ import annotations

import argparse
import atexit
import os
import queue
import subprocess
import sys
import threading
from pathlib import Path

import umsgpack
import zmq

from cosmos_lang.viz.errors import VizError
from cosmos_lang.viz.ports import port_number

HOST = "127.0.0.1"
START_TIMEOUT_S = 10.0
REPLY_TIMEOUT_MS = 5000  # a server that does not answer within this is taken as gone


class ServerWindow:
    """A server subprocess (`python -m cosmos_lang.viz.windows`, 127.0.0.1 only) and a ZeroMQ socket to it."""

    def __init__(self, *, port: int | None = None):
        args = [sys.executable, "-u", "-m", "cosmos_lang.viz.windows", "--exit-with-stdin"]
        args += [] if port is None else ["--port", str(port)]
        try:
            # its own session: a Ctrl-C in the terminal reaches us, not the server; close() ends it. Its stdin is
            # a pipe we never write to: when we die, however, the pipe closes and the server exits.
            self.server_proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                                stdin=subprocess.PIPE, start_new_session=True)
        except OSError as exc:
            raise VizError(f"cannot start the Meshcat server: {exc}") from None
        atexit.register(self._end_server)  # whatever happens, the server goes with us
        lines: queue.Queue = queue.Queue()
        threading.Thread(target=_forward_lines, args=(self.server_proc.stdout, lines), daemon=True).start()
        try:
            self.zmq_url = _value(lines.get(timeout=START_TIMEOUT_S), "zmq_url")
            self.web_url = _value(lines.get(timeout=START_TIMEOUT_S), "web_url")
        except BaseException as exc:  # a signal while waiting, too: the server must not stay
            self._end_server()
            atexit.unregister(self._end_server)
            if not isinstance(exc, (queue.Empty, ValueError)):
                raise
            reason = self.server_proc.stderr.read().decode(errors="replace").strip().splitlines()
            raise VizError(
                "the Meshcat server did not start" + (f": {reason[-1]}" if reason else f" within {START_TIMEOUT_S:g} s"),
                hint="is the port in use (try another) or is there no loopback interface (127.0.0.1)?",
            ) from None
        self.zmq_socket = zmq.Context.instance().socket(zmq.REQ)
        for option, value in ((zmq.RCVTIMEO, REPLY_TIMEOUT_MS), (zmq.SNDTIMEO, REPLY_TIMEOUT_MS), (zmq.LINGER, 0)):
            self.zmq_socket.setsockopt(option, value)
        self.zmq_socket.connect(self.zmq_url)

    def send(self, command) -> None:
        data = command.lower()
        try:
            self.zmq_socket.send_multipart([data["type"].encode(), data["path"].encode(), umsgpack.packb(data)])
            self.zmq_socket.recv()
        except zmq.ZMQError as exc:
            raise VizError(f"the Meshcat server stopped answering ({exc})") from None

    def clients(self) -> int:
        """How many browser pages are connected to the server now."""
        try:
            self.zmq_socket.send(b"clients")
            return int(self.zmq_socket.recv().decode())
        except zmq.ZMQError as exc:
            raise VizError(f"the Meshcat server stopped answering ({exc})") from None

    def get_scene(self) -> str:
        try:
            self.zmq_socket.send(b"get_scene")
            return self.zmq_socket.recv().decode("utf-8")
        except zmq.ZMQError as exc:
            raise VizError(f"the Meshcat server stopped answering ({exc})") from None

    def close(self) -> None:
        self.zmq_socket.close(linger=0)
        self._end_server()
        atexit.unregister(self._end_server)
        for stream in (self.server_proc.stdin, self.server_proc.stdout, self.server_proc.stderr):
            stream.close()

    def _end_server(self) -> None:
        if self.server_proc.poll() is None:
            self.server_proc.kill()
        self.server_proc.wait()


def _forward_lines(stream, lines: queue.Queue) -> None:
    for raw in iter(stream.readline, b""):
        lines.put(raw.decode(errors="replace").strip())
    lines.put("")  # the server exited: no need to wait for its URLs


def _value(line: str, key: str) -> str:
    if not line.startswith(f"{key}="):
        raise ValueError(line)
    return line[len(key) + 1:]


class StaticWindow:
    """The scene tree in memory, as meshcat's server keeps it; `get_scene()` is the standalone page."""

    def __init__(self):
        from meshcat.servers.tree import SceneTree

        self.tree = SceneTree()

    def send(self, command) -> None:
        from meshcat.servers.tree import SceneTree, find_node

        data = command.lower()
        kind = data["type"]
        path = [p for p in data["path"].split("/") if p]
        blob = umsgpack.packb(data)
        if kind == "set_transform":
            find_node(self.tree, path).transform = blob
        elif kind == "set_object":
            node = find_node(self.tree, path)
            node.object, node.properties = blob, []
        elif kind == "set_property":
            find_node(self.tree, path).properties.append(blob)
        elif kind == "set_animation":
            find_node(self.tree, path).animation = blob
        elif kind == "delete":
            if path:
                find_node(self.tree, path[:-1]).pop(path[-1], None)
            else:
                self.tree = SceneTree()

    def get_scene(self) -> str:
        from meshcat.servers.tree import walk
        from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

        commands = []
        for node in walk(self.tree):
            blobs = [node.object, *node.properties, node.transform, node.animation]
            commands += [create_command(b) for b in blobs if b is not None]
        viewer_js = (Path(VIEWER_ROOT) / "main.min.js").read_text(encoding="utf-8")
        return PAGE.format(viewer_js=viewer_js, commands="".join(commands))

    def close(self) -> None:
        pass


# meshcat's get_scene page (zmqserver.py), with a title; the viewer script is inlined, nothing is fetched.
PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>COSMOS replay (Meshcat)</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{viewer_js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{commands}
</script>
</body>
</html>
"""


# ---------------------------------------------------------------- the server process
def _bridge_class():
    from meshcat.servers.zmqserver import ZMQWebSocketBridge
    from tornado.httpserver import HTTPServer
    from tornado.netutil import bind_sockets

    class LoopbackBridge(ZMQWebSocketBridge):
        def make_app(self):
            app = super().make_app()
            self.bound_web_ports = []

            def listen(port, **kwargs):  # what find_available_port calls as app.listen(port), on 127.0.0.1 only
                sockets = bind_sockets(port, address=HOST)
                server = HTTPServer(app, **kwargs)
                server.add_sockets(sockets)
                self.bound_web_ports.append(sockets[0].getsockname()[1])  # the real one, also for port 0
                return server

            app.listen = listen
            return app

        def handle_zmq(self, frames):
            if frames[0] == b"clients":  # ours: how many pages are open (a run may wait for the first)
                self.zmq_socket.send(str(len(self.websocket_pool)).encode())
                return
            super().handle_zmq(frames)

    return LoopbackBridge


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="The Meshcat server, bound to 127.0.0.1 only.")
    parser.add_argument("--port", type=port_number, default=None,
                        help="web port (default: the first free from 7000; 0: any free one)")
    parser.add_argument("--zmq-port", type=port_number, default=None, help="ZeroMQ port (default: the first free from 6000)")
    parser.add_argument("--exit-with-stdin", action="store_true",
                        help="exit when standard input closes (how a parent process makes sure it does not outlive it)")
    args = parser.parse_args(argv)
    if args.exit_with_stdin:
        threading.Thread(target=_exit_when_stdin_closes, daemon=True).start()
    zmq_url = None if args.zmq_port is None else f"tcp://{HOST}:{args.zmq_port}"
    try:
        bridge = _bridge_class()(zmq_url=zmq_url, host=HOST, port=args.port)
    except Exception as exc:  # noqa: BLE001 - a port in use, no loopback interface, ...: said on stderr, exit 1
        print(f"error: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        return 1
    bridge.web_url = f"http://{HOST}:{bridge.bound_web_ports[-1]}/static/"  # meshcat's names the port asked for
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


def _exit_when_stdin_closes() -> None:
    """Block on stdin until it closes (the parent is gone, whatever killed it), then end the process at once."""
    try:
        while os.read(0, 4096):
            pass
    except OSError:
        pass
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
